#include "hosts.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace rstar::netns {
namespace {

using namespace std::chrono_literals;

// What a signal handler needs to clean up, in fixed storage: async-signal-safe code can only read
// it. Slots are claimed and released under g_registry_mutex; the handler reads them without it.
constexpr std::size_t kSlots = 64;
constexpr std::size_t kNameMax = 64;
std::mutex g_registry_mutex;
std::array<std::atomic<pid_t>, kSlots> g_children{};
std::array<std::array<char, kNameMax>, kSlots> g_ns_names{};
std::array<std::atomic<bool>, kSlots> g_ns_used{};
char g_ip_path[256] = "/usr/sbin/ip";
std::atomic<int> g_serial{0};

void on_fatal_signal(int sig) {
  for (auto& c : g_children) {
    const pid_t pid = c.load();
    if (pid > 0) ::kill(pid, SIGKILL);
  }
  for (std::size_t i = 0; i < kSlots; ++i) {
    if (!g_ns_used[i].load()) continue;
    char netns_word[] = "netns";
    char del_word[] = "del";
    char ip_word[] = "ip";
    char* argv[] = {ip_word, netns_word, del_word, g_ns_names[i].data(), nullptr};
    char* envp[] = {nullptr};
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execve(g_ip_path, argv, envp);
      ::_exit(127);
    }
    if (pid > 0) ::waitpid(pid, nullptr, 0);
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const char* dir : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
      if (::access(dir, X_OK) == 0) {
        std::snprintf(g_ip_path, sizeof g_ip_path, "%s", dir);
        break;
      }
    }
    for (int sig : {SIGINT, SIGTERM}) {
      struct sigaction old {};
      ::sigaction(sig, nullptr, &old);
      if (old.sa_handler != SIG_DFL) continue;  // someone else handles it
      struct sigaction sa {};
      sa.sa_handler = on_fatal_signal;
      sigemptyset(&sa.sa_mask);
      ::sigaction(sig, &sa, nullptr);
    }
  });
}

void unregister_child(pid_t pid) {
  std::lock_guard lock(g_registry_mutex);
  for (auto& c : g_children) {
    if (c.load() == pid) c = 0;
  }
}
void register_netns(const std::string& name) {
  std::lock_guard lock(g_registry_mutex);
  for (std::size_t i = 0; i < kSlots; ++i) {
    if (!g_ns_used[i].load() && name.size() < kNameMax) {
      std::snprintf(g_ns_names[i].data(), kNameMax, "%s", name.c_str());
      g_ns_used[i] = true;
      return;
    }
  }
}
void unregister_netns(const std::string& name) {
  std::lock_guard lock(g_registry_mutex);
  for (std::size_t i = 0; i < kSlots; ++i) {
    if (g_ns_used[i].load() && name == g_ns_names[i].data()) g_ns_used[i] = false;
  }
}

std::vector<char*> c_argv(std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (auto& a : args)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  return argv;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string joined(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args)
    s += (s.empty() ? "" : " ") + a;
  return s;
}

/// Kills whatever runs in the namespace (our children are reaped by their HostProcess).
void kill_inside(const std::string& ns) {
  std::string pids;
  if (run_command({g_ip_path, "netns", "pids", ns}, &pids) != 0) return;
  std::istringstream in(pids);
  for (pid_t pid = 0; in >> pid;)
    if (pid > 1 && pid != ::getpid()) ::kill(pid, SIGKILL);
}

/// The pid in a name "rstar-<pid>-...", or 0.
pid_t pid_in_name(const std::string& name) {
  if (name.rfind("rstar-", 0) != 0) return 0;
  const std::string rest = name.substr(6);
  const auto dash = rest.find('-');
  if (dash == std::string::npos || dash == 0) return 0;
  try {
    return static_cast<pid_t>(std::stol(rest.substr(0, dash)));
  } catch (...) {
    return 0;
  }
}
bool is_dead(pid_t pid) {
  return pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH;
}

/// Removes namespaces and files left by rstar test processes that no longer exist.
void remove_stale() {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/tmp", ec)) {
    const std::string name = entry.path().filename().string();
    const bool ours =
        name.ends_with(".cyclonedds.xml") || name.ends_with(".out") || name.ends_with(".err");
    if (ours && is_dead(pid_in_name(name))) std::filesystem::remove(entry.path(), ec);
  }
  std::string list;
  if (run_command({g_ip_path, "netns", "list"}, &list) != 0) return;
  std::istringstream in(list);
  for (std::string line; std::getline(in, line);) {
    const std::string name = line.substr(0, line.find(' '));
    if (!is_dead(pid_in_name(name))) continue;
    kill_inside(name);
    run_command({g_ip_path, "netns", "del", name});
  }
}

}  // namespace

int run_command(const std::vector<std::string>& argv_in, std::string* output) {
  std::vector<std::string> args = argv_in;
  std::vector<char*> argv = c_argv(args);
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 2);
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buf, sizeof buf)) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(pipe_fds[0]);
  if (output) *output = text;
  if (rc != 0) {
    if (output) *output = "cannot run " + args[0] + ": " + std::strerror(rc);
    return -1;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void ip(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {g_ip_path};
  argv.insert(argv.end(), args.begin(), args.end());
  std::string out;
  if (run_command(argv, &out) != 0)
    throw std::runtime_error("`ip " + joined(args) + "` failed: " + out);
}

std::string missing_capability() {
  install_handlers();
  if (::geteuid() != 0) return "not root (network namespaces need CAP_SYS_ADMIN and CAP_NET_ADMIN)";
  if (::access(g_ip_path, X_OK) != 0) return std::string("no `ip` (iproute2) at ") + g_ip_path;
  const std::string probe =
      "rstar-" + std::to_string(::getpid()) + "-probe" + std::to_string(g_serial.fetch_add(1));
  std::string out;
  if (run_command({g_ip_path, "netns", "add", probe}, &out) != 0)
    return "`ip netns add` failed: " + out;
  std::string reason;
  if (run_command({g_ip_path, "-n", probe, "link", "add", "br0", "type", "bridge"}, &out) != 0)
    reason = "cannot make a bridge in a namespace: " + out;
  else if (::access("/dev/net/tun", R_OK | W_OK) != 0)
    reason = "no /dev/net/tun";
  run_command({g_ip_path, "netns", "del", probe});
  return reason;
}

bool kernel_has_netem() {
  static const bool has = [] {
    const std::string probe =
        "rstar-" + std::to_string(::getpid()) + "-netem" + std::to_string(g_serial.fetch_add(1));
    if (run_command({g_ip_path, "netns", "add", probe}) != 0) return false;
    bool ok = run_command({g_ip_path, "-n", probe, "link", "add", "v0", "type", "veth", "peer",
                           "name", "v1"}) == 0 &&
              run_command({g_ip_path, "netns", "exec", probe, "tc", "qdisc", "add", "dev", "v0",
                           "root", "netem", "delay", "1ms"}) == 0;
    run_command({g_ip_path, "netns", "del", probe});
    return ok;
  }();
  return has;
}

HostProcess::HostProcess(pid_t pid, std::string out_path, std::string err_path)
    : pid_(pid), out_path_(std::move(out_path)), err_path_(std::move(err_path)) {}

HostProcess::~HostProcess() {
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    while (::waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
    }
    unregister_child(pid_);
  }
  ::unlink(out_path_.c_str());
  ::unlink(err_path_.c_str());
}

void HostProcess::signal(int sig) const {
  if (pid_ > 0) ::kill(pid_, sig);
}

std::optional<int> HostProcess::wait_exit(std::chrono::milliseconds patience) {
  if (pid_ <= 0) return std::nullopt;
  const auto deadline = std::chrono::steady_clock::now() + patience;
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) break;
    if (r < 0 && errno != EINTR) return std::nullopt;
    if (std::chrono::steady_clock::now() >= deadline) {
      // Hung: its threads' stacks go to its stderr file, for the test's failure message.
      if (::access("/usr/bin/gdb", X_OK) == 0) {
        std::string stacks;
        run_command(
            {"/usr/bin/gdb", "-p", std::to_string(pid_), "-batch", "-ex", "thread apply all bt"},
            &stacks);
        std::ofstream(err_path_, std::ios::app) << "\n== still running after the patience; its "
                                                   "stacks:\n"
                                                << stacks;
      }
      ::kill(pid_, SIGKILL);
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
      unregister_child(pid_);
      pid_ = -1;
      return std::nullopt;
    }
    std::this_thread::sleep_for(5ms);
  }
  unregister_child(pid_);
  pid_ = -1;
  if (!WIFEXITED(status)) return std::nullopt;
  return WEXITSTATUS(status);
}

std::string HostProcess::out() const {
  return read_file(out_path_);
}
std::string HostProcess::err() const {
  return read_file(err_path_);
}

Hosts::Hosts(HostsOptions options) : options_(std::move(options)) {
  install_handlers();
  remove_stale();
  prefix_ = "rstar-" + std::to_string(::getpid()) + "-" + std::to_string(g_serial.fetch_add(1));
  switch_ns_ = prefix_ + "-sw";
  netem_ = !options_.force_emulator && !options_.faulty.empty() && kernel_has_netem();
  const LinkFaults& f = options_.faults;
  try {
    auto add_ns = [&](const std::string& ns) {
      register_netns(ns);  // before it exists: a signal in between just fails to delete it
      made_.push_back(ns);
      ip({"netns", "add", ns});
      ip({"-n", ns, "link", "set", "lo", "up"});
    };
    add_ns(switch_ns_);
    // No IGMP snooping: with no querier on the segment the bridge would otherwise learn and
    // forget group members as it pleases; flooding multicast is what a dumb switch does.
    ip({"-n", switch_ns_, "link", "add", "br0", "type", "bridge", "mcast_snooping", "0"});
    ip({"-n", switch_ns_, "link", "set", "br0", "up"});
    int index = 0;
    for (const auto& name : options_.names) {
      if (name.empty() || name.size() > 12) throw std::runtime_error("bad host name: " + name);
      Host h;
      h.ns = prefix_ + "-" + name;
      h.address = "10.77.0." + std::to_string(10 + index++);
      h.faulty =
          std::find(options_.faulty.begin(), options_.faulty.end(), name) != options_.faulty.end();
      add_ns(h.ns);
      const std::string port = (h.faulty && !netem_ ? "t-" : "p-") + name;
      if (h.faulty && !netem_) {
        h.link = std::make_unique<LinkEmulator>(h.ns, "eth0", switch_ns_, port, f,
                                                options_.seed + static_cast<std::uint64_t>(index));
      } else {
        ip({"-n", switch_ns_, "link", "add", port, "type", "veth", "peer", "name", "eth0", "netns",
            h.ns});
      }
      ip({"-n", switch_ns_, "link", "set", port, "master", "br0"});
      ip({"-n", switch_ns_, "link", "set", port, "up"});
      ip({"-n", h.ns, "addr", "add", h.address + "/24", "dev", "eth0"});
      ip({"-n", h.ns, "link", "set", "eth0", "up"});
      ip({"-n", h.ns, "route", "add", "224.0.0.0/4", "dev", "eth0"});
      h.config_path = "/tmp/" + h.ns + ".cyclonedds.xml";
      std::ofstream config(h.config_path);
      config << "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
                "<!-- host "
             << name << " of a test: its eth0 only, multicast discovery on the bridge -->\n"
             << "<CycloneDDS xmlns=\"https://cdds.io/config\">\n"
                "  <Domain Id=\"any\">\n"
                "    <General>\n"
                "      <Interfaces><NetworkInterface name=\"eth0\" /></Interfaces>\n"
                "      <AllowMulticast>true</AllowMulticast>\n"
             << options_.cyclone_general
             << "\n    </General>\n"
                "    <Internal>\n"
                "      <SocketReceiveBufferSize min=\"default\" max=\"4MB\" />\n"
             << options_.cyclone_internal << "\n    </Internal>\n"
             << options_.cyclone_extra << "\n  </Domain>\n</CycloneDDS>\n";
      if (!config) throw std::runtime_error("cannot write " + h.config_path);
      hosts_.emplace(name, std::move(h));
    }
    if (netem_) set_faults(f);
  } catch (...) {
    teardown();
    throw;
  }
}

Hosts::~Hosts() {
  teardown();
}

void Hosts::teardown() noexcept {
  for (auto& [name, h] : hosts_) {
    h.link.reset();
    ::unlink(h.config_path.c_str());
  }
  for (auto it = made_.rbegin(); it != made_.rend(); ++it) {
    kill_inside(*it);
    run_command({g_ip_path, "netns", "del", *it});
    unregister_netns(*it);
  }
  made_.clear();
}

const Hosts::Host& Hosts::host(const std::string& name) const {
  const auto it = hosts_.find(name);
  if (it == hosts_.end()) throw std::invalid_argument("no host " + name);
  return it->second;
}

const std::string& Hosts::netns(const std::string& name) const {
  return host(name).ns;
}
std::string Hosts::address(const std::string& name) const {
  return host(name).address;
}
std::string Hosts::cyclone_uri(const std::string& name) const {
  return "file://" + host(name).config_path;
}

LinkEmulator* Hosts::emulator(const std::string& name) {
  const auto it = hosts_.find(name);
  return it == hosts_.end() ? nullptr : it->second.link.get();
}

void Hosts::set_faults(const LinkFaults& f) {
  for (auto& [name, h] : hosts_) {
    if (!h.faulty) continue;
    if (h.link) {
      h.link->set_faults(f);
      continue;
    }
    // netem on both ends of the veth: each delays and drops what it sends.
    const auto ms = [](std::chrono::microseconds us) {
      return std::to_string(static_cast<double>(us.count()) / 1000.0) + "ms";
    };
    for (const auto& [ns, dev] :
         {std::pair{h.ns, std::string("eth0")}, std::pair{switch_ns_, "p-" + name}}) {
      std::vector<std::string> tc = {g_ip_path,    "netns", "exec",
                                     ns,           "tc",    "qdisc",
                                     "replace",    "dev",   dev,
                                     "root",       "netem", "limit",
                                     "10000",      "delay", ms(f.delay),
                                     ms(f.jitter), "loss",  std::to_string(f.loss * 100) + "%"};
      if (f.rate_bits_per_s > 0) {
        tc.push_back("rate");
        tc.push_back(std::to_string(f.rate_bits_per_s) + "bit");
      }
      std::string out;
      if (run_command(tc, &out) != 0)
        throw std::runtime_error("`" + joined(tc) + "` failed: " + out);
    }
  }
}

std::unique_ptr<HostProcess> Hosts::spawn(const std::string& name,
                                          const std::vector<std::string>& argv_in,
                                          const std::vector<std::string>& env_in) {
  const Host& h = host(name);
  std::vector<std::string> args = {g_ip_path, "netns", "exec", h.ns};
  args.insert(args.end(), argv_in.begin(), argv_in.end());
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "CYCLONEDDS_URI=", 15) != 0) env.emplace_back(*e);
  }
  env.push_back("CYCLONEDDS_URI=" + cyclone_uri(name));
  env.insert(env.end(), env_in.begin(), env_in.end());
  std::vector<char*> argv = c_argv(args);
  std::vector<char*> envp = c_argv(env);
  const std::string base = "/tmp/" + h.ns + "-" + std::to_string(serial_++);
  std::string out_path = base + ".out", err_path = base + ".err";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  pid_t pid = -1;
  std::lock_guard lock(g_registry_mutex);  // so a signal sees the child once it exists
  const int rc = ::posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    throw std::runtime_error("cannot start " + joined(argv_in) + ": " + std::strerror(rc));
  for (auto& c : g_children) {
    if (c.load() == 0) {
      c = pid;
      break;
    }
  }
  return std::make_unique<HostProcess>(pid, std::move(out_path), std::move(err_path));
}

RunResult Hosts::run(const std::string& name, const std::vector<std::string>& argv,
                     std::chrono::milliseconds patience, const std::vector<std::string>& env) {
  auto p = spawn(name, argv, env);
  RunResult r;
  r.exit_code = p->wait_exit(patience);
  r.out = p->out();
  r.err = p->err();
  return r;
}

}  // namespace rstar::netns
