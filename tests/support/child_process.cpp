#include "child_process.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>
#include <thread>
#include <utility>

extern char** environ;

namespace rstar::test {
namespace {

std::string_view name_of(std::string_view entry) {
  return entry.substr(0, entry.find('='));
}

/// This process's environment with `overrides` in place of the variables they name.
std::vector<std::string> environment_with(const std::vector<std::string>& overrides) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view entry(*e);
    bool replaced = false;
    for (const std::string& o : overrides)
      replaced = replaced || name_of(entry) == name_of(o);
    if (!replaced) env.emplace_back(entry);
  }
  env.insert(env.end(), overrides.begin(), overrides.end());
  return env;
}

std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (std::string& s : strings)
    out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

ExitStatus decode(int status) {
  if (WIFSIGNALED(status)) return {-1, WTERMSIG(status)};
  return {WEXITSTATUS(status), 0};
}

std::string read_file(const std::optional<std::filesystem::path>& file) {
  if (!file) return {};
  std::ifstream in(*file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

ChildProcess::ChildProcess(ChildOptions options) : options_(std::move(options)) {
  if (options_.argv.empty()) {
    error_ = "cannot start a child without a program";
    return;
  }
  std::vector<std::string> args = options_.argv;
  std::vector<std::string> env = environment_with(options_.env);
  std::vector<char*> argv = c_strings(args);
  std::vector<char*> envp = c_strings(env);

  constexpr int kOutputFlags = O_WRONLY | O_CREAT | O_TRUNC;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (options_.stdin_from) {
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, options_.stdin_from->c_str(), O_RDONLY,
                                     0);
  }
  if (options_.stdout_to) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, options_.stdout_to->c_str(),
                                     kOutputFlags, 0644);
  }
  if (options_.stderr_to && options_.stderr_to == options_.stdout_to) {
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  } else if (options_.stderr_to) {
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, options_.stderr_to->c_str(),
                                     kOutputFlags, 0644);
  }
  const int rc = ::posix_spawnp(&pid_, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    pid_ = -1;
    error_ = "cannot start " + options_.argv[0] + ": " + std::strerror(rc);
    return;
  }
  started_ = true;
}

ChildProcess::~ChildProcess() {
  finish();
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : options_(std::move(other.options_)),
      started_(other.started_),
      error_(std::move(other.error_)),
      pid_(std::exchange(other.pid_, -1)),
      status_(other.status_) {}

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    finish();
    options_ = std::move(other.options_);
    started_ = other.started_;
    error_ = std::move(other.error_);
    pid_ = std::exchange(other.pid_, -1);
    status_ = other.status_;
  }
  return *this;
}

void ChildProcess::finish() {
  if (pid_ <= 0) return;
  ::kill(pid_, options_.destroy_signal);
  (void)wait();
}

void ChildProcess::signal(int sig) const {
  if (pid_ > 0) ::kill(pid_, sig);
}

void ChildProcess::kill() {
  signal(SIGKILL);
  (void)wait();
}

std::optional<ExitStatus> ChildProcess::poll() {
  if (pid_ <= 0) return status_;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    status_ = decode(status);
    pid_ = -1;
  } else if (r < 0 && errno != EINTR) {
    status_ = ExitStatus{};  // reaped elsewhere: how it ended is unknown
    pid_ = -1;
  }
  return status_;
}

ExitStatus ChildProcess::wait() {
  if (pid_ > 0) {
    int status = 0;
    pid_t r = 0;
    while ((r = ::waitpid(pid_, &status, 0)) < 0 && errno == EINTR) {
    }
    status_ = r == pid_ ? decode(status) : ExitStatus{};
    pid_ = -1;
  }
  return status_.value_or(ExitStatus{});
}

std::optional<ExitStatus> ChildProcess::wait_for(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!poll()) {
    if (pid_ <= 0) return std::nullopt;  // never started
    if (std::chrono::steady_clock::now() >= deadline) {
      kill();
      return std::nullopt;
    }
    // waitpid has no timeout; this only bounds the wait.
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return status_;
}

ExitStatus ChildProcess::stop(int sig) {
  signal(sig);
  return wait();
}

std::string ChildProcess::out() const {
  return read_file(options_.stdout_to);
}

std::string ChildProcess::err() const {
  return read_file(options_.stderr_to);
}

long rss_kb(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (status >> key) {
    if (key == "VmRSS:") {
      long kb = 0;
      status >> kb;
      return kb;
    }
    status.ignore(1 << 20, '\n');
  }
  return -1;
}

#if defined(__SANITIZE_THREAD__)
#define RSTAR_TEST_TSAN 1
#elif defined(__SANITIZE_ADDRESS__)
#define RSTAR_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define RSTAR_TEST_TSAN 1
#elif __has_feature(address_sanitizer)
#define RSTAR_TEST_ASAN 1
#endif
#endif

bool rss_is_judged() {
#if defined(RSTAR_TEST_TSAN)
  return false;
#else
  return true;
#endif
}

long rss_growth_bound_kb(long release_kb) {
#if defined(RSTAR_TEST_ASAN)
  return 2 * release_kb;
#else
  return release_kb;
#endif
}

void children_keep_no_quarantine() {
#if defined(RSTAR_TEST_ASAN)
  const char* now = std::getenv("ASAN_OPTIONS");
  std::string options = now != nullptr ? now : "";
  if (options.find("quarantine_size_mb=0") != std::string::npos) return;
  if (!options.empty()) options += ':';
  options += "quarantine_size_mb=0:thread_local_quarantine_size_kb=0";
  ::setenv("ASAN_OPTIONS", options.c_str(), 1);
#endif
}

}  // namespace rstar::test
