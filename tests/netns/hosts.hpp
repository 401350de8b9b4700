#pragma once
// Test hosts made of Linux network namespaces: N hosts, each a namespace with `lo` and one `eth0`
// at 10.77.0.(10 + i)/24, plugged into one bridge that lives in a "switch" namespace of its own
// (nothing touches the root namespace's interfaces). A host's leg is a veth pair, or, for the
// hosts named in `faulty`, a link with loss and delay: `tc netem` on the veth where the kernel has
// it, else a LinkEmulator (a TAP in the host, a TAP in the switch enslaved to the bridge, frames
// forwarded in user space). Multicast works across the bridge (a 224.0.0.0/4 route on each eth0),
// so Cyclone discovers peers on its own; each host has a Cyclone configuration for its eth0.
//
// Names are unique to the process (`rstar-<pid>-<n>-<host>`); the destructor kills what runs in
// the hosts and removes everything, and so do SIGINT and SIGTERM of the test process. Leftovers of
// a process that died without cleaning up are removed when the next Hosts is made.

#include <sys/types.h>

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "link_emulator.hpp"

namespace rstar::netns {

/// Why this process cannot make hosts (not root, no `ip`, namespaces refused...), or "" when it
/// can: checked by making and removing a namespace.
std::string missing_capability();

/// True when the kernel has the netem qdisc (checked once, on a veth in a scratch namespace).
bool kernel_has_netem();

/// A process started in a host; SIGKILLed and reaped if still running when destroyed.
class HostProcess {
 public:
  HostProcess(pid_t pid, std::string out_path, std::string err_path);
  ~HostProcess();
  HostProcess(const HostProcess&) = delete;
  HostProcess& operator=(const HostProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0; }
  void signal(int sig) const;
  /// Waits at most `patience` for the exit; the exit code, or nullopt (killed by a signal, or
  /// still running: then it is SIGKILLed).
  std::optional<int> wait_exit(std::chrono::milliseconds patience);
  /// What it wrote so far.
  std::string out() const;
  std::string err() const;

 private:
  pid_t pid_;
  std::string out_path_;
  std::string err_path_;
};

/// What a finished command in a host printed, and how it exited (nullopt: it did not exit in time
/// or died of a signal).
struct RunResult {
  std::optional<int> exit_code;
  std::string out;
  std::string err;
};

struct HostsOptions {
  std::vector<std::string> names;   // e.g. {"a", "b", "c"}
  std::vector<std::string> faulty;  // hosts whose leg gets loss and delay (set_faults)
  LinkFaults faults;                // the faulty legs' faults at the start
  std::uint64_t seed = 1;           // of the emulator's loss
  std::string cyclone_general;      // XML put inside <General> of every host's configuration
  std::string cyclone_internal;     // XML put inside <Internal>
  std::string cyclone_extra;        // XML put inside <Domain>
  bool force_emulator = false;      // use the emulator even where netem exists
};

class Hosts {
 public:
  /// Makes the hosts; throws std::runtime_error with the failing command and its output.
  explicit Hosts(HostsOptions options);
  ~Hosts();
  Hosts(const Hosts&) = delete;
  Hosts& operator=(const Hosts&) = delete;

  const std::string& netns(const std::string& host) const;  // the namespace's name
  std::string address(const std::string& host) const;       // its eth0 address
  std::string switch_netns() const { return switch_ns_; }
  /// file://... of the host's Cyclone configuration (for CYCLONEDDS_URI).
  std::string cyclone_uri(const std::string& host) const;

  /// Starts argv in the host (via `ip netns exec`) with this process's environment and
  /// CYCLONEDDS_URI set to the host's configuration (plus `env`, NAME=VALUE each); its stdout and
  /// stderr go to files read by out() and err().
  std::unique_ptr<HostProcess> spawn(const std::string& host, const std::vector<std::string>& argv,
                                     const std::vector<std::string>& env = {});
  /// Runs argv in the host to its end (at most `patience`).
  RunResult run(const std::string& host, const std::vector<std::string>& argv,
                std::chrono::milliseconds patience, const std::vector<std::string>& env = {});

  /// Changes the faults of every faulty leg. With the emulator both directions change; with netem
  /// both ends' qdiscs.
  void set_faults(const LinkFaults& faults);
  /// The emulator of a faulty host's leg (nullptr where netem serves, or the host is not faulty).
  LinkEmulator* emulator(const std::string& host);
  bool using_netem() const { return netem_; }

 private:
  struct Host {
    std::string ns;
    std::string address;
    std::string config_path;
    std::unique_ptr<LinkEmulator> link;
    bool faulty = false;
  };
  const Host& host(const std::string& name) const;
  void teardown() noexcept;

  HostsOptions options_;
  std::string prefix_;
  std::string switch_ns_;
  std::map<std::string, Host> hosts_;
  std::vector<std::string> made_;  // namespaces made so far, for teardown
  bool netem_ = false;
  int serial_ = 0;
};

/// Runs `ip ARGS...` to its end; throws std::runtime_error with its output when it fails.
void ip(const std::vector<std::string>& args);
/// Runs a command (PATH searched) to its end: its exit code (-1 if it could not run) and output.
int run_command(const std::vector<std::string>& argv, std::string* output = nullptr);

}  // namespace rstar::netns
