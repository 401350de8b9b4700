#pragma once
// Helpers of the DDS Security tests: a scratch folder, the development PKI made by
// docker/security/make-dev-pki.sh into it, a Moving AI map file, and the rstar binaries run as
// child processes with their output captured.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace rstar::test {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// How long anything may take on a loaded 2-core machine under a sanitizer.
inline constexpr auto kPatience = 60s;

/// A fresh folder under TMPDIR (else /tmp), removed with everything in it on destruction.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern =
        std::string(base != nullptr && *base != '\0' ? base : "/tmp") + "/rstar-security-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("mkdtemp " + pattern + ": " + std::strerror(errno));
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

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

/// A child process with stdout and stderr going to files; killed (SIGKILL) if still running on
/// destruction. Started from the calling thread, so it inherits that thread's namespaces.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const fs::path& out, const fs::path& err)
      : out_(out), err_(err) {
    std::vector<std::string> args = argv;
    std::vector<char*> cargv;
    for (auto& a : args)
      cargv.push_back(a.data());
    cargv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawn(&pid_, cargv[0], &actions, nullptr, cargv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      pid_ = -1;
      throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
    }
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  void signal(int sig) const {
    if (pid_ > 0) ::kill(pid_, sig);
  }
  /// The exit status if it has ended, without waiting.
  std::optional<int> poll() {
    if (pid_ <= 0) return status_;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    return status_;
  }
  /// The exit code (128 + signal when killed), waiting at most `timeout`; nullopt (and the child
  /// killed) when it does not end in time.
  std::optional<int> wait(std::chrono::milliseconds timeout = kPatience) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!poll()) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
        pid_ = -1;
        return std::nullopt;
      }
      std::this_thread::sleep_for(10ms);  // waitpid has no timeout; this only bounds the wait
    }
    return status_;
  }
  std::string out() const { return read_text(out_); }
  std::string err() const { return read_text(err_); }

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
  fs::path out_, err_;
};

/// What a finished command said.
struct Ran {
  int exit_code = -1;
  std::string out, err;
};

/// Runs argv to its end in `scratch` (its output files go there).
inline Ran run(const std::vector<std::string>& argv, const fs::path& scratch) {
  static int counter = 0;
  const std::string tag = std::to_string(++counter);
  Child child(argv, scratch / ("run" + tag + ".out"), scratch / ("run" + tag + ".err"));
  Ran r;
  const auto code = child.wait();
  if (!code) {
    ADD_FAILURE() << argv[0] << " did not finish within the patience";
    return r;
  }
  r.exit_code = *code;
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
