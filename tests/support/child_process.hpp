#pragma once
// A program the tests start as a child process (rstar-server, rstar-client, a script): spawned
// from the calling thread (so it inherits that thread's CPU affinity and namespaces), with its
// environment, standard streams and the signal that ends it chosen by the test, and always reaped.

#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace rstar::test {

/// How to start a child. (The `{}` initializers keep GCC 12's -Wmissing-field-initializers quiet
/// about the fields a designated initializer leaves out.)
struct ChildOptions {
  /// The program and its arguments; argv[0] is looked up on PATH when it has no '/'.
  std::vector<std::string> argv{};
  /// "NAME=value" entries added to this process's environment, each replacing a variable of the
  /// same name.
  std::vector<std::string> env{};
  /// Where the standard streams go: a file (output files truncated; the same file for stdout and
  /// stderr is opened once and shared), or, when empty, this process's stream.
  std::optional<std::filesystem::path> stdin_from{}, stdout_to{}, stderr_to{};
  /// Sent on destruction when the child still runs; the destructor then waits for it to end.
  int destroy_signal = SIGKILL;
};

/// How a child ended.
struct ExitStatus {
  int code = -1;   ///< its exit code; -1 when a signal ended it
  int signal = 0;  ///< the signal that ended it; 0 when it exited

  bool exited() const { return signal == 0; }
  /// The shell's `$?`: the exit code, or 128 + the signal.
  int shell_code() const { return exited() ? code : 128 + signal; }
};

/// One child process. A child that cannot be started is not an exception: started() is false
/// and error() says why, for the test to assert on.
class ChildProcess {
 public:
  explicit ChildProcess(ChildOptions options);
  ~ChildProcess();
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool started() const { return started_; }
  /// Why it could not be started ("cannot start PROGRAM: reason"); empty when it was.
  const std::string& error() const { return error_; }
  /// Its process id while it runs and has not been reaped, else -1.
  pid_t pid() const { return pid_; }

  /// Sends `sig` if it still runs.
  void signal(int sig) const;
  /// SIGKILL, then waits for it.
  void kill();
  /// How it ended, if it has, without waiting; nullopt while it runs (or if it never started).
  std::optional<ExitStatus> poll();
  /// Waits for it to end, however long that takes.
  ExitStatus wait();
  /// Waits at most `timeout`; a child still running then is killed (SIGKILL) and reaped, and the
  /// answer is nullopt.
  std::optional<ExitStatus> wait_for(std::chrono::milliseconds timeout);
  /// Sends `sig`, then waits for it to end.
  ExitStatus stop(int sig = SIGTERM);

  /// What it wrote to its stdout_to / stderr_to file so far; empty for an inherited stream.
  std::string out() const;
  std::string err() const;

 private:
  void finish();

  ChildOptions options_;
  bool started_ = false;
  std::string error_;
  pid_t pid_ = -1;
  std::optional<ExitStatus> status_;
};

/// VmRSS of a process in kB; -1 when it cannot be read.
long rss_kb(pid_t pid);

/// Whether a child's RSS means what the release build's does, so that a bound on it can be
/// judged: true in release and ASan builds (ASan with rss_growth_bound_kb), false under TSan, whose
/// shadow memory and access history grow with every byte touched and are not given back. Under ASan
/// it holds only for children started after children_keep_no_quarantine().
bool rss_is_judged();
/// Under ASan: children started from now on keep no quarantine (ASAN_OPTIONS gains
/// quarantine_size_mb=0:thread_local_quarantine_size_kb=0), so memory they free goes back to
/// their allocator at once as in a release build, instead of up to 256 MB of it staying resident
/// to catch uses after free (the tests' own process keeps its quarantine). Nothing elsewhere.
/// It sets this process's environment (setenv): call it before the test starts threads.
void children_keep_no_quarantine();
/// A bound on a child's RSS growth set for a release build, in this build's terms: twice it under
/// ASan, where the same work grows a server 1.3-1.9 times as much (medians, measured:
/// tests/README.md, "RSS bounds"): ASan's allocator puts a redzone of 16 B to 2 kB, by the chunk's
/// size, in front of every chunk and rounds chunks up to its size classes, and its shadow adds an
/// eighth of what is touched. The bound itself, unchanged elsewhere. Meaningful only where
/// rss_is_judged().
long rss_growth_bound_kb(long release_kb);

}  // namespace rstar::test
