// In a TSan build: a race in an rstar listener callback, which runs on Cyclone's receive thread,
// is reported (tsan_canary.cpp races on purpose). With a suppression that matched any frame of
// either stack (race:libddsc.so, as before), this test failed: the race went unseen.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include "child_process.hpp"

namespace rstar::test {
namespace {

TEST(TsanCanary, ARaceInAListenerCallbackOnCyclonesThreadIsReported) {
  // dds-domains: 117
  const std::string partition = "tsan-canary-" + std::to_string(::getpid());
  const std::string err = ::testing::TempDir() + "tsan-canary-" + std::to_string(::getpid());
  ChildProcess canary({.argv = {RSTAR_TSAN_CANARY, "117", partition},
                       .env = {"TSAN_OPTIONS=halt_on_error=0:exitcode=66"},
                       .stderr_to = err});
  ASSERT_TRUE(canary.started()) << canary.error();
  const auto status = canary.wait_for(std::chrono::minutes(2));
  ASSERT_TRUE(status.has_value()) << "the canary did not finish";
  const std::string report = canary.err();
  EXPECT_EQ(status->shell_code(), 66) << report;
  EXPECT_NE(report.find("WARNING: ThreadSanitizer: data race"), std::string::npos) << report;
  EXPECT_NE(report.find("bump"), std::string::npos) << report;
  ::unlink(err.c_str());
}

}  // namespace
}  // namespace rstar::test
