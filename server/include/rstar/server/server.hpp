#pragma once
// The planning service: takes PlanRequests over DDS, validates each one, queues it, plans it on a
// pool of workers (one core::Engine each) and answers every request received with exactly one
// PlanReply (a request that arrives again while the first copy is queued or running is that same
// request: it is not planned or answered twice), unless a client that does not take its replies
// holds every reply back while others keep sending, past ServerOptions::max_held_replies waiting
// replies (then requests are shed: ServerCounters::shed). Publishes its ServerStatus (health, load
// and limits) every status period.
//
// Plain C++: nothing here names a DDS type, so tests and the binary's main() need no Cyclone
// header.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace rstar::server {

/// How a server is configured. Zero values ask for the defaults where noted.
struct ServerOptions {
  /// DDS domain id. kConfigDomain = whatever CYCLONEDDS_URI says (0 unless it says otherwise).
  static constexpr std::uint32_t kConfigDomain = 0xFFFF'FFFFu;
  std::uint32_t domain = kConfigDomain;
  /// DDS partitions of all the server's endpoints; empty = the default partition.
  std::vector<std::string> partitions;
  /// DDS Security: a directory with the server's identity, the CAs, the governance and its
  /// permissions (server/README.md, "Secure mode"); empty = no security. The plugins are looked for
  /// in RSTAR_SECURITY_PLUGINS, else Debian's libddsc0debian folder.
  std::filesystem::path security_dir;
  /// Planning threads; 0 = usable_cores().
  std::size_t workers = 0;
  /// Requests accepted but not yet running; beyond it a request is answered BUSY at once. ≥ 1.
  std::size_t queue_capacity = 64;
  /// Largest width × height accepted (GRID_TOO_LARGE beyond); at most the wire's 4096².
  std::uint64_t max_cells = 16'777'216;
  /// Longest path sent back (GRID_TOO_LARGE beyond); at most the wire's bound.
  std::uint32_t max_path_cells = 1'048'576;
  /// A request's timeout_ms of 0 means this; a larger one is clamped to max_timeout_ms. The
  /// timeout runs from the moment the request is taken, so queue wait counts.
  std::uint32_t default_timeout_ms = 5000;
  std::uint32_t max_timeout_ms = 60000;
  /// The ServerStatus key and PlanReply::server_id; empty = "<host>-<pid>".
  std::string server_id;
  /// How often ServerStatus is published (the info-level summary is logged every 10 s).
  std::chrono::milliseconds status_period{1000};
  /// On request_stop(): how long running requests may still finish before they are stopped.
  std::chrono::milliseconds shutdown_grace{5000};
  /// How long a worker that finds the queue empty keeps polling it before it sleeps. A request
  /// that arrives meanwhile starts without a thread wake-up (tens of µs on a VM), at the price of
  /// up to this much CPU per idle moment; 0 = sleep at once. Never spent while work is queued.
  std::chrono::microseconds idle_spin{0};
  /// Replies the server may hold while its reply writer waits for a client that does not take
  /// its replies (DDS reliability waits for every reader): requests that arrive meanwhile are
  /// taken and answered into this store, so that Cyclone's receive thread never stops. Beyond it
  /// requests are taken and dropped unanswered (ServerCounters::shed, ServerStatus.shed). A held
  /// reply is a few hundred bytes; the default bounds them to ~16 MB. ≥ 1.
  std::size_t max_held_replies = 65'536;
  /// Grids one client participant may have held here at once (of the server's 64): a map with a
  /// new id beyond it is refused by name and counted (ServerStatus.maps_refused). ≥ 1.
  std::size_t max_maps_per_client = 16;
  /// Bytes the server commits at most to held maps, the grids of requests it holds and its
  /// workers' workspaces together (see memory_budget_default()); a request that would pass it is
  /// answered BUSY, or GRID_TOO_LARGE when it could not fit even on an idle server. 0 = the
  /// default.
  std::uint64_t max_memory = 0;
  /// Where requests are taken. intake_listener (the default): on Cyclone's receive thread, as each
  /// arrives, so an accepted request reaches the queue without waking the server's DDS thread;
  /// the replies intake gives without planning (busy, invalid, ...) are still written by the DDS
  /// thread, never by the receive thread (a reliable write can wait for acknowledgements that only
  /// that thread takes). false: the DDS thread takes them when its waitset wakes it (one thread
  /// hand-off more per request; kept to measure against).
  bool intake_listener = true;
};

/// Totals since start(); the gauges (queue_depth, in_flight, clients) are as of the call. Every
/// request received is, in the end, exactly one of: served, rejected, dropped from the queue
/// (cancelled, expired or shutting down while queued), each with one reply; or a duplicate of one
/// held (same client and request id queued or running), or shed, with none.
struct ServerCounters {
  std::uint64_t received = 0;  ///< requests taken from DDS (including malformed ones)
  std::uint64_t replied = 0;   ///< replies handed to DDS (including failed writes)
  /// Planned by a worker, whatever the outcome (ok, no_path, timeout, cancelled, internal, ...).
  std::uint64_t served = 0;
  std::uint64_t ok = 0;  ///< of served: a path was found
  /// Answered at intake, never queued: invalid, busy, shutting down, duplicate id, or a Cancel
  /// that arrived before its request.
  std::uint64_t rejected = 0;
  std::uint64_t busy = 0;            ///< of rejected: queue full
  std::uint64_t cancelled = 0;       ///< by a Cancel, queued or running
  std::uint64_t timed_out = 0;       ///< deadline passed, queued or running
  std::uint64_t internal = 0;        ///< INTERNAL replies (an exception while planning)
  std::uint64_t reply_failures = 0;  ///< replies DDS did not accept (client gone, timeout)
  /// Replies whose first write timed out (a reader did not keep up) and that were tried again:
  /// each counted once, as soon as its first write times out (delivered or not in the end).
  std::uint64_t reply_waits = 0;
  std::uint64_t cancels = 0;  ///< Cancel messages taken (whether or not they matched)
  /// Requests ignored, neither planned nor answered: the same client and request id was already
  /// queued or running here (the held one answers).
  std::uint64_t duplicates = 0;
  std::size_t clients = 0;  ///< clients with work queued or running
  /// Clients the server holds state for: those whose request writers are matched. A client that
  /// goes away (its writers deleted, or a killed process's lease expired) is forgotten within a
  /// status period: its queued requests are dropped unanswered (counted in abandoned), its
  /// running ones finish and their replies go nowhere. PlanReply is keyless, so no reply
  /// instance is left to dispose.
  std::size_t known_clients = 0;
  std::uint64_t abandoned = 0;  ///< queued requests dropped because their client went away
  /// Requests taken and dropped unanswered because max_held_replies replies were already waiting
  /// to be written: only while a client that does not take its replies holds the reply writer back
  /// (DDS reliability waits for every reader) and others keep sending.
  std::uint64_t shed = 0;
  std::uint64_t maps = 0;  ///< maps currently held
  /// Footprints (a robot radius, an inflation) of held maps built, and reused from the cache
  /// by later requests by reference with the same parameters (inline grids build their own,
  /// counted in neither).
  std::uint64_t footprints_built = 0;
  std::uint64_t footprints_reused = 0;
  /// Requests and cancels refused because their client id was not their sender's participant
  /// (each answered forbidden to the writer that sent it, when it is still there).
  std::uint64_t forbidden = 0;
  /// Map samples refused: an id another live participant published first, a quota, a limit.
  std::uint64_t maps_refused = 0;
  /// Bytes committed now (held maps, held request grids, workspaces), and the budget.
  std::uint64_t memory_in_use = 0;
  std::uint64_t memory_budget = 0;
  std::size_t queue_depth = 0;
  std::size_t in_flight = 0;
};

/// The default of ServerOptions::max_memory: the cgroup's memory limit (memory.max, v2; or
/// memory.limit_in_bytes, v1) when one is set, else half the physical memory; 85 % of either.
std::uint64_t memory_budget_default();

/// One server. start() once, request_stop() from any thread (or a signal thread), wait() for the
/// graceful shutdown to complete. The destructor stops and waits if the caller did not.
class Server {
 public:
  /// Validates the options (throws std::invalid_argument for a zero queue, a default timeout over
  /// the maximum, limits beyond the wire's bounds); resolves workers and server_id. No DDS yet.
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Creates the DDS entities and threads. On return every endpoint exists and the first
  /// ServerStatus is published, so a client that waits for a match can send at once (maps
  /// published before may still be arriving: counters().maps says when they are held). Throws
  /// wire::dds::Error (a std::runtime_error) when DDS cannot be set up, wire::SecurityError (also
  /// a std::runtime_error) when DDS Security refuses security_dir; throws std::logic_error when
  /// called twice.
  void start();
  /// Graceful stop, from any thread, idempotent, non-blocking: answer every queued request
  /// SHUTTING_DOWN at once, and every request that arrives while stopping; let running ones
  /// finish within shutdown_grace, then stop them (their reply says SHUTTING_DOWN, retryable, not
  /// CANCELLED: the client did not ask); then dispose the ServerStatus. wait() for the end.
  void request_stop();
  /// Blocks until the stop request_stop() began is complete (returns at once if never started).
  void wait();
  /// request_stop() has been called.
  bool stop_requested() const;

  ServerCounters counters() const;
  /// Blocks until `condition` holds for counters() or `timeout` passes; returns whether it held.
  /// Re-evaluated whenever a counter, the queue, the running set or the map store changes, so
  /// tests and embedders need not poll.
  bool wait_until(const std::function<bool(const ServerCounters&)>& condition,
                  std::chrono::milliseconds timeout) const;
  const std::string& id() const;
  /// The resolved worker count.
  std::size_t workers() const;
  const ServerOptions& options() const;

  /// For tests (and maintenance): while paused, workers take nothing from the queue (running
  /// requests continue), so a queue can be filled deterministically. Cancels, deadlines and a
  /// stop still apply to queued requests.
  void pause_workers(bool paused);
  /// For tests: while paused, requests are left in DDS (the request reader fills, then the
  /// clients' writers, whose writes then time out); resuming takes them all.
  void pause_intake(bool paused);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// Where usable_cores() looks for the CPU quota (tests point it at a temporary folder).
struct CpuLimitSources {
  /// The cgroup mount. cgroup v2: cpu.max ("<quota> <period>" or "max <period>"); cgroup v1:
  /// cpu.cfs_quota_us and cpu.cfs_period_us (quota -1 = none), in <root>/cpu/, <root>/cpu,cpuacct/
  /// or <root> itself. Each is read in the process's own cgroup (from proc_self_cgroup) and every
  /// ancestor up to the root; the smallest quota wins.
  std::filesystem::path cgroup_root = "/sys/fs/cgroup";
  /// The process's cgroup membership; a missing file means "the root cgroup".
  std::filesystem::path proc_self_cgroup = "/proc/self/cgroup";
  /// Use this CPU count instead of sched_getaffinity's (0 = ask the kernel).
  std::size_t affinity_override = 0;
};

/// CPUs this process may use: the CPUs in its affinity mask, capped by the cgroup CPU quota
/// rounded up (quota 150000 / period 100000 → 2), at least 1. Missing or unreadable files mean
/// no quota.
std::size_t usable_cores(const CpuLimitSources& sources = {});

/// The cgroup CPU quota alone, in CPUs rounded up; 0 when there is none.
std::size_t cgroup_cpu_limit(const CpuLimitSources& sources = {});

/// The default server id: "<hostname>-<pid>".
std::string default_server_id();

/// The server's own request partition, "rstar.server.<id>" (published in its ServerStatus): a
/// request written there reaches this server alone. The server also reads requests on its
/// configured partitions, where every server of the fleet receives them.
std::string server_partition(const std::string& server_id);

/// The version string a server advertises (the project version).
const char* version();

}  // namespace rstar::server
