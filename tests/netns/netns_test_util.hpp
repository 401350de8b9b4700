#pragma once
// What the netns tests share: the capability check (skip without root only outside CI), the
// binaries under test, and small helpers over `rstar-client`'s JSON output.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

#include "hosts.hpp"

namespace rstar::netns::test {

using namespace std::chrono_literals;

/// Inside the namespaces nothing else runs, so every test there uses the same domain.
// dds-domains-netns: 7 (every netns test: the namespaces are the test process's own)
inline constexpr const char* kDomain = "7";
/// Waits that only end this way when a test fails.
inline constexpr auto kPatience = std::chrono::milliseconds(120s);

/// Skips the test (outside CI) or fails it (CI set) when this machine cannot make hosts.
#define RSTAR_REQUIRE_NETNS()                                               \
  do {                                                                      \
    const std::string rstar_missing = ::rstar::netns::missing_capability(); \
    if (!rstar_missing.empty()) {                                           \
      if (std::getenv("CI") != nullptr)                                     \
        FAIL() << "CI must run the netns tests: " << rstar_missing;         \
      GTEST_SKIP() << "network namespaces unavailable: " << rstar_missing   \
                   << " (run as root; CI does)";                            \
    }                                                                       \
  } while (0)

inline std::vector<std::string> server_args(const std::string& id) {
  return {RSTAR_SERVER_BINARY,
          "--domain",
          kDomain,
          "--server-id",
          id,
          "--workers",
          "1",
          "--log-level",
          "warn",
          "--status-period-ms",
          "200"};
}

}  // namespace rstar::netns::test
