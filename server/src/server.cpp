// The server's composition root: it makes the parts, wires them together and owns start and
// stop. Each part has a file of its own, named for its place in a request's way:
//
//   intake     takes requests, cancels and maps from DDS (the request listener on Cyclone's
//              receive thread, or the DDS thread), learns who sent each and authorises it;
//   admission  validates a request against the shutdown, the queue, earlier cancels, the maps
//              and the memory budget, and pushes it onto
//   job_board  the bounded queue, fair across clients, and the set of running jobs, from which
//   workers    take jobs, plan each with an Engine of their own and answer through
//   replies    the reply writer: waits for the client's reader (or parks), retries a slow
//              write, and leaves what is made under the intake lock to the DDS thread.
//   Beside the way: clients (who speaks for whom, departed clients, cancels that came first),
//   status and counters (ServerCounters, ServerStatus, the log summary), map_store,
//   memory_ledger, senders, latency.
//
// The DDS thread (run_dds, here) takes maps, cancels and what the listener left, writes deferred
// and parked replies, expires queued work, publishes the status and runs the shutdown. See
// server.hpp for what the server promises.

#include "rstar/server/server.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "admission.hpp"
#include "clients.hpp"
#include "counters.hpp"
#include "intake.hpp"
#include "job_board.hpp"
#include "latency.hpp"
#include "map_store.hpp"
#include "memory_ledger.hpp"
#include "replies.hpp"
#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"
#include "rstar/wire/messages.hpp"
#include "rstar/wire/security.hpp"
#include "status.hpp"
#include "workers.hpp"

namespace rstar::server {
namespace {

using namespace std::chrono_literals;
using wire::StatusCode;

std::string host_name() {
  std::array<char, 256> buf{};
  if (::gethostname(buf.data(), buf.size() - 1) != 0) return "localhost";
  return buf.data();
}

void check_options(const ServerOptions& o) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("ServerOptions: " + what);
  };
  if (o.queue_capacity == 0) fail("queue_capacity must be at least 1");
  if (o.max_held_replies == 0) fail("max_held_replies must be at least 1");
  if (o.workers > 4096) fail("workers " + std::to_string(o.workers) + " is over 4096");
  if (o.max_cells == 0 || o.max_cells > wire::kMaxOccupancyCells) {
    fail("max_cells must be 1.." + std::to_string(wire::kMaxOccupancyCells));
  }
  if (o.max_path_cells == 0 || o.max_path_cells > wire::kMaxPathCells) {
    fail("max_path_cells must be 1.." + std::to_string(wire::kMaxPathCells));
  }
  if (o.default_timeout_ms == 0) fail("default_timeout_ms must be at least 1");
  if (o.default_timeout_ms > o.max_timeout_ms) {
    fail("default_timeout_ms " + std::to_string(o.default_timeout_ms) + " is over max_timeout_ms " +
         std::to_string(o.max_timeout_ms));
  }
  if (o.server_id.size() > wire::kMaxNameLength) {
    fail("server_id may have at most " + std::to_string(wire::kMaxNameLength) + " characters");
  }
  if (o.status_period <= 0ms) fail("status_period must be positive");
  if (o.shutdown_grace < 0ms) fail("shutdown_grace must not be negative");
}

std::size_t resolved_workers(const ServerOptions& o) {
  return o.workers == 0 ? usable_cores() : o.workers;
}
std::uint64_t resolved_budget(const ServerOptions& o) {
  return o.max_memory == 0 ? memory_budget_default() : o.max_memory;
}

}  // namespace

std::string default_server_id() {
  const std::string pid = "-" + std::to_string(::getpid());
  return host_name().substr(0, wire::kMaxNameLength - pid.size()) + pid;
}

std::string server_partition(const std::string& server_id) {
  return "rstar.server." + server_id;
}

const char* version() {
  return RSTAR_VERSION;
}

// ---- Impl -----------------------------------------------------------------------------------

class Server::Impl {
 public:
  explicit Impl(ServerOptions options)
      : options_(std::move(options)),
        limits_{options_.max_cells, options_.max_path_cells},
        memory_(resolved_budget(options_), resolved_workers(options_), kWorkspaceKept),
        board_(options_.queue_capacity, options_.idle_spin),
        maps_(limits_, options_.max_maps_per_client),
        replies_(options_, counters_, changes_, stop_requested_, [this] { relieve_intake(); }),
        status_({options_, board_, maps_, memory_, clients_, counters_, latency_}),
        admission_({options_, board_, memory_, maps_, clients_, replies_, counters_, changes_},
                   limits_),
        intake_({options_, board_, maps_, clients_, admission_, replies_, counters_, changes_},
                [this] { wake_->trigger(); }),
        workers_(
            {options_, limits_, board_, replies_, counters_, changes_, latency_, stop_requested_},
            [this] { wake_->trigger(); }) {
    check_options(options_);
    options_.workers = resolved_workers(options_);
    options_.max_memory = memory_.budget();
    if (options_.server_id.empty()) options_.server_id = default_server_id();
  }

  ~Impl() {
    request_stop();
    wait();
    // Normally gone already (the DDS thread's last act); if not, the listener must not outlive
    // what it uses: Intake's own state goes before its request reader, the other parts after.
    try {
      if (options_.intake_listener) intake_.unlisten();
    } catch (...) {
    }
    intake_.close_requests();
  }

  void start();
  void request_stop();
  void wait();

  ServerCounters counters() const { return status_.snapshot(); }
  bool wait_until(const std::function<bool(const ServerCounters&)>& condition,
                  std::chrono::milliseconds timeout) const {
    return changes_.wait_until([&] { return condition(counters()); }, timeout);
  }
  const ServerOptions& options() const { return options_; }
  bool stop_requested() const { return stop_requested_.load(); }
  void pause_workers(bool paused) { board_.pause(paused); }
  void pause_intake(bool paused) {
    intake_.pause(paused);
    if (!paused && running_.load()) wake_->trigger();  // the DDS thread takes what waits
  }

 private:
  // The DDS thread.
  void run_dds();
  /// While a reply of the DDS thread waits for acknowledgements: the status goes on, and intake
  /// takes what waits in its readers (Intake::relieve).
  void relieve_intake() noexcept;
  void begin_shutdown();
  void stop_running_for_shutdown();

  ServerOptions options_;
  wire::Limits limits_;

  // The participant first, so that it is deleted after every entity of the parts below.
  std::optional<wire::dds::Participant> participant_;
  std::optional<wire::dds::GuardCondition> wake_;

  std::atomic<bool> started_{false};
  std::atomic<bool> running_{false};  ///< the threads exist and wake_ may be triggered
  std::atomic<bool> stop_requested_{false};
  Counters counters_;
  Changes changes_;
  LatencyWindow latency_;
  /// Declared before the board: queued jobs release their charge into it.
  MemoryLedger memory_;
  JobBoard board_;
  MapStore maps_;
  Clients clients_;
  Replies replies_;
  StatusReport status_;
  Admission admission_;
  Intake intake_;
  Workers workers_;

  std::thread dds_thread_;
  std::mutex wait_mutex_;
};

void Server::Impl::start() {
  // spdlog's registry exists before any of this server's threads logs: its lazy creation is
  // thread-safe, but inside libspdlog, where ThreadSanitizer cannot see the guard.
  (void)spdlog::default_logger_raw();
  if (started_.exchange(true)) throw std::logic_error("Server::start called twice");
  wire::EndpointOptions where;
  where.partitions = options_.partitions;
  participant_.emplace(wire::make_participant(options_.domain, {options_.security_dir, {}}));
  if (!options_.security_dir.empty()) {
    spdlog::info("DDS Security: identity, governance and permissions from {}",
                 options_.security_dir.string());
  }
  // The reply writer before the request reader, so a client that matched our reader can be
  // answered.
  replies_.open(*participant_, where);
  status_.open(*participant_, where, host_name().substr(0, wire::kMaxHostLength),
               server_partition(options_.server_id));
  intake_.open(*participant_, where, server_partition(options_.server_id));
  wake_.emplace(*participant_);

  // Maps already published (transient-local) are held before the first request is looked at.
  intake_.take_maps();
  status_.publish();

  try {
    workers_.start();
    // From here request_stop() may trigger wake_; before, the DDS thread's first round sees the
    // stop flag.
    running_ = true;
    if (options_.intake_listener) {
      intake_.listen();
      // Requests that arrived before the listener called none: the DDS thread's first round,
      // at once, takes them.
      wake_->trigger();
    }
    dds_thread_ = std::thread([this] { run_dds(); });
  } catch (...) {
    if (options_.intake_listener) intake_.unlisten();
    running_ = false;
    board_.close();
    workers_.join();
    throw;
  }
  spdlog::info(
      "rstar-server {} '{}' on domain {}{}: {} workers, queue {}, max {} cells, max path {} "
      "cells, timeout {} ms default / {} ms max, memory budget {} MiB",
      version(), options_.server_id, participant_->domain_id(),
      options_.partitions.empty() ? std::string()
                                  : " partition " + options_.partitions.front() +
                                        (options_.partitions.size() > 1 ? ",..." : ""),
      options_.workers, options_.queue_capacity, options_.max_cells, options_.max_path_cells,
      options_.default_timeout_ms, options_.max_timeout_ms, options_.max_memory >> 20);
}

void Server::Impl::request_stop() {
  if (stop_requested_.exchange(true)) return;
  if (!running_.load()) return;
  spdlog::info("stopping: answering queued requests shutting_down, {} ms grace for running ones",
               options_.shutdown_grace.count());
  try {
    wake_->trigger();
  } catch (const std::exception& e) {
    spdlog::error("could not wake the DDS thread: {}", e.what());
  }
}

void Server::Impl::wait() {
  std::lock_guard lock(wait_mutex_);
  if (dds_thread_.joinable()) dds_thread_.join();
}

// ---- The DDS thread -------------------------------------------------------------------------

void Server::Impl::run_dds() {
  Replies::on_dds_thread();
  constexpr std::intptr_t kWake = 4;
  std::optional<wire::dds::WaitSet> waitset;
  try {
    waitset.emplace(*participant_);
    intake_.attach(*waitset);
    waitset->attach(*wake_, kWake);
  } catch (const std::exception& e) {
    // Without a waitset the server cannot serve: stop, still answering whatever can be answered.
    spdlog::critical("DDS waitset: {}; stopping", e.what());
    stop_requested_ = true;
  }

  Phase phase = Phase::serving;
  Clock::time_point grace_end{};
  bool grace_over = false;
  status_.schedule_from(Clock::now());
  std::array<std::intptr_t, 8> fired{};
  int consecutive_errors = 0;
  bool requests_left = false;  // the last round stopped with requests still to take

  while (phase != Phase::stopping) {
    try {
      auto wake_at = status_.next_due();
      if (requests_left) wake_at = Clock::now();
      // Parked replies: their readers' discovery is looked at every few ms.
      if (replies_.parked()) wake_at = std::min(wake_at, Clock::now() + 2ms);
      if (const auto d = board_.next_deadline()) wake_at = std::min(wake_at, *d);
      if (phase == Phase::draining && !grace_over) wake_at = std::min(wake_at, grace_end);
      if (phase == Phase::serving && stop_requested_.load()) wake_at = Clock::now();
      const auto timeout = std::max<Clock::duration>(wake_at - Clock::now(), Clock::duration{0});
      if (waitset) {
        waitset->wait(fired, timeout);
      } else {
        std::this_thread::sleep_for(std::min<Clock::duration>(timeout, 100ms));
      }
      // Cleared before the state is read: a trigger after this point wakes the next wait.
      wake_->clear();

      if (phase == Phase::serving && stop_requested_.load()) {
        intake_.set_phase(Phase::draining);
        begin_shutdown();
        phase = Phase::draining;
        grace_end = Clock::now() + options_.shutdown_grace;
      }
      intake_.take_maps();
      replies_.flush_deferred();  // the request listener's
      // Requests before cancels: a cancel taken in the same round finds its request queued.
      // Bounded, so that cancels, expiry and the status keep their turn under a flood. With the
      // listener, this takes only what it left.
      requests_left = false;
      for (int rounds = 0; intake_.take_and_answer_requests(phase); ++rounds) {
        if (rounds == 31) {
          requests_left = true;
          break;
        }
      }
      intake_.take_cancels();
      replies_.write_parked(false);
      const auto now = Clock::now();
      for (const JobPtr& job : board_.take_expired(now))
        replies_.expired(*job);
      if (status_.due(now)) {
        intake_.sweep_departed_clients();
        status_.publish();
        status_.log_summary(now, replies_.deferred_count());
        status_.schedule_next(now);
      }
      // Replies relieve_intake held while the last writes waited: written next round, at once.
      if (replies_.deferred_count() > 0) requests_left = true;
      if (phase == Phase::draining) {
        if (!grace_over && now >= grace_end) {
          grace_over = true;
          stop_running_for_shutdown();
        }
        if (board_.in_flight() == 0) phase = Phase::stopping;
      }
      consecutive_errors = 0;
    } catch (const std::exception& e) {
      spdlog::error("DDS loop: {}", e.what());
      if (++consecutive_errors > 3) std::this_thread::sleep_for(10ms * consecutive_errors);
    } catch (...) {
      spdlog::error("DDS loop: unknown exception");
      if (++consecutive_errors > 3) std::this_thread::sleep_for(10ms * consecutive_errors);
    }
    if (consecutive_errors > 100 && phase == Phase::serving) {
      spdlog::critical("DDS loop keeps failing; stopping");
      stop_requested_ = true;
    }
  }

  // Every worker is idle and the board is closed: they return from pop() and exit.
  workers_.join();
  waitset.reset();
  try {
    // The last requests that arrived while stopping; then the reader goes, so that clients see
    // no server rather than one that never answers.
    if (options_.intake_listener) intake_.unlisten();  // waits for a call in progress
    replies_.flush_deferred();
    intake_.set_phase(Phase::stopping);  // nothing else takes requests now
    while (intake_.take_and_answer_requests(Phase::stopping)) {
    }
    intake_.close_requests();
    intake_.take_cancels();
    replies_.write_parked(true);
    status_.withdraw();
  } catch (const std::exception& e) {
    spdlog::error("while stopping: {}", e.what());
    replies_.flush_deferred();  // what was deferred before the failure is still answered
    replies_.write_parked(true);
  }
  const ServerCounters c = counters();
  spdlog::info(
      "stopped: {} received, {} replied, {} served, {} rejected ({} busy), {} cancelled, "
      "{} timed out, {} reply failures, {} shed",
      c.received, c.replied, c.served, c.rejected, c.busy, c.cancelled, c.timed_out,
      c.reply_failures, c.shed);
}

void Server::Impl::relieve_intake() noexcept {
  try {
    // The status goes on while replies wait (its writer keeps the last status only, so its write
    // does not wait for a reader): shedding shows in it as it happens.
    if (const auto now = Clock::now(); status_.due(now)) {
      status_.publish();
      status_.schedule_next(now);
    }
  } catch (const std::exception& e) {
    spdlog::error("taking requests while a reply waits: {}", e.what());
    return;
  } catch (...) {
    spdlog::error("taking requests while a reply waits: unknown exception");
    return;
  }
  intake_.relieve();
}

void Server::Impl::begin_shutdown() {
  const std::vector<JobPtr> queued = board_.close();
  for (const JobPtr& job : queued) {
    replies_.drop(*job, StatusCode::shutting_down,
                  "server '" + options_.server_id +
                      "' is shutting down; the request was queued and not planned: send it to "
                      "another server");
  }
  spdlog::info("stopping: {} queued requests answered shutting_down, {} running", queued.size(),
               board_.in_flight());
}

void Server::Impl::stop_running_for_shutdown() {
  const std::vector<JobPtr> running = board_.running();
  for (const JobPtr& job : running) {
    job->stopped_for_shutdown = true;
    job->stop.request_stop();
  }
  if (!running.empty()) {
    spdlog::warn("stopping: grace of {} ms over, stopping {} running requests",
                 options_.shutdown_grace.count(), running.size());
  }
}

// ---- Server ---------------------------------------------------------------------------------

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Server::~Server() = default;
void Server::start() {
  impl_->start();
}
void Server::request_stop() {
  impl_->request_stop();
}
void Server::wait() {
  impl_->wait();
}
bool Server::stop_requested() const {
  return impl_->stop_requested();
}
ServerCounters Server::counters() const {
  return impl_->counters();
}
bool Server::wait_until(const std::function<bool(const ServerCounters&)>& condition,
                        std::chrono::milliseconds timeout) const {
  return impl_->wait_until(condition, timeout);
}
const std::string& Server::id() const {
  return impl_->options().server_id;
}
std::size_t Server::workers() const {
  return impl_->options().workers;
}
const ServerOptions& Server::options() const {
  return impl_->options();
}
void Server::pause_workers(bool paused) {
  impl_->pause_workers(paused);
}
void Server::pause_intake(bool paused) {
  impl_->pause_intake(paused);
}

}  // namespace rstar::server
