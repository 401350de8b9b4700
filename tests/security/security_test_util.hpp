#pragma once
// Helpers of the DDS Security tests: the development PKI made by docker/security/make-dev-pki.sh
// into a scratch folder (TempDir), a Moving AI map file, and the rstar binaries run as child
// processes with their output captured.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "temp_dir.hpp"

namespace rstar::test {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// How long anything may take on a loaded 2-core machine under a sanitizer.
inline constexpr auto kPatience = 60s;

inline std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

/// argv as a child process with stdin from /dev/null and stdout and stderr going to files;
/// killed (SIGKILL) if still running on destruction. Started from the calling thread, so it
/// inherits that thread's namespaces. Throws when it cannot be started.
inline ChildProcess start_child(const std::vector<std::string>& argv, const fs::path& out,
                                const fs::path& err) {
  ChildProcess child({.argv = argv, .stdin_from = "/dev/null", .stdout_to = out, .stderr_to = err});
  if (!child.started()) throw std::runtime_error(child.error());
  return child;
}

/// What a finished command said.
struct Ran {
  int exit_code = -1;
  std::string out, err;
};

/// Runs argv to its end in `scratch` (its output files go there).
inline Ran run(const std::vector<std::string>& argv, const fs::path& scratch) {
  static int counter = 0;
  const std::string tag = std::to_string(++counter);
  ChildProcess child =
      start_child(argv, scratch / ("run" + tag + ".out"), scratch / ("run" + tag + ".err"));
  Ran r;
  const auto status = child.wait_for(kPatience);
  if (!status) {
    ADD_FAILURE() << argv[0] << " did not finish within the patience";
    return r;
  }
  r.exit_code = status->shell_code();
  r.out = child.out();
  r.err = child.err();
  return r;
}

/// make-dev-pki.sh OUTDIR; false (with a failure) when it did not succeed.
inline bool make_pki(const fs::path& out, const fs::path& scratch) {
  const Ran r = run({"/bin/bash", RSTAR_PKI_SCRIPT, out.string()}, scratch);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 && fs::exists(out / "client" / "permissions.p7s");
}

/// Changes one byte of the signed XML inside an S/MIME document (a letter of its first
/// <topic>, else of its first element name), so the signature no longer verifies.
inline void tamper(const fs::path& p7s) {
  std::string text = read_text(p7s);
  std::size_t at = text.find("<topic>");
  at = at == std::string::npos ? text.find("<domain") + 1 : at + 7;
  text[at] = text[at] == 'x' ? 'y' : 'x';
  write_text(p7s, text);
}

inline std::string unique_partition() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return "rstar-security-test/" + std::to_string(::getpid()) + "/" + info->test_suite_name() + "." +
         info->name();
}

}  // namespace rstar::test
