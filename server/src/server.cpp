// The server: a request listener on Cyclone's receive thread (takes, validates and enqueues each
// request as it arrives), one DDS thread (writes the replies intake gives without planning; takes
// maps, cancels and whatever the listener left; expires queued work; publishes the status) and a
// pool of workers (plan with their own Engine, answer). See server.hpp for what it promises.

#include "rstar/server/server.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "job_board.hpp"
#include "latency.hpp"
#include "map_store.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/wire/convert.hpp"
#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"
#include "rstar/wire/messages.hpp"
#include "rstar/wire/security.hpp"
#include "senders.hpp"

namespace rstar::server {
namespace {

using namespace std::chrono_literals;
using wire::StatusCode;
using wire::Validation;

std::int64_t micros(Clock::duration d) {
  return std::chrono::duration_cast<std::chrono::microseconds>(d).count();
}

std::string host_name() {
  std::array<char, 256> buf{};
  if (::gethostname(buf.data(), buf.size() - 1) != 0) return "localhost";
  return buf.data();
}

/// The first 8 hex digits of a client id: enough to tell clients apart in a log.
std::string short_id(const wire::Guid& id) {
  return wire::to_hex(id).substr(0, 8);
}

/// A request stub with just the ids, for wire::to_reply.
wire::PlanRequestMsg ids_of(const JobKey& key) {
  wire::PlanRequestMsg msg;
  msg.client_id = key.client_id;
  msg.request_id = key.request_id;
  return msg;
}

/// Cancels for requests the server has not seen (yet): the Cancel topic and the request topic are
/// not ordered with each other, so a cancel can overtake its request. Remembered for a while,
/// bounded.
class Tombstones {
 public:
  static constexpr std::size_t kMax = 4096;

  void add(const JobKey& key, Clock::time_point expiry) {
    if (expiry_.contains(key)) return;
    while (order_.size() >= kMax)
      pop_oldest();
    expiry_.emplace(key, expiry);
    order_.push_back(key);
  }
  /// True (and forgets it) when a cancel for this request arrived before it.
  bool consume(const JobKey& key, Clock::time_point now) {
    while (!order_.empty()) {
      const auto it = expiry_.find(order_.front());
      if (it != expiry_.end() && it->second > now) break;
      pop_oldest();
    }
    return expiry_.erase(key) != 0;  // its order_ entry goes when it reaches the front
  }
  /// Forgets every cancel of a client that went away.
  void forget_client(const wire::Guid& client) {
    std::erase_if(expiry_, [&](const auto& entry) { return entry.first.client_id == client; });
    std::erase_if(order_, [&](const JobKey& key) { return key.client_id == client; });
  }

 private:
  void pop_oldest() {
    expiry_.erase(order_.front());
    order_.pop_front();
  }
  std::map<JobKey, Clock::time_point> expiry_;
  std::deque<JobKey> order_;
};

constexpr std::size_t kRequestBatch = 8;
/// Intake replies (busy, invalid, ...) that may wait for the DDS thread to write them: beyond
/// it the request listener leaves further requests in the reader for the DDS thread, so that a
/// flood is taken no faster than it is answered (unless those writes wait: see relieve_intake).
constexpr std::size_t kMaxDeferredReplies = 256;

/// Set while a thread holds the server's intake lock: a reply made then is handed to the DDS
/// thread instead of written (see Server::Impl::send).
thread_local bool t_replies_deferred = false;
/// How long a reply may wait for a slow client before it is given up (see send()); while the
/// server stops, kStopReplyPatience.
constexpr auto kReplyPatience = 30s;
constexpr auto kStopReplyPatience = 1s;
/// How long one attempt to write a reply blocks (the reply writer's max_blocking_time): between
/// attempts the DDS thread takes what waits in the readers (see relieve_intake).
constexpr auto kReplyWriteSlice = 20ms;
/// Request batches relieve_intake takes at most before the reply it interrupted is tried again.
constexpr int kReliefBatches = 32;
/// How long a reply waits for the reply writer to match a reader of its client's participant
/// (see await_client_reader), once per participant.
constexpr auto kReaderPatience = 500ms;
/// Set on the DDS thread, which relieves intake while one of its replies waits.
thread_local bool t_dds_thread = false;

/// The GUID prefix (participant_of) that a client's reply reader shares with its request writer.
using ReaderPrefix = ParticipantId;

bool has_reader(const std::vector<wire::Guid>& readers, const ReaderPrefix& prefix) {
  return std::any_of(readers.begin(), readers.end(), [&](const wire::Guid& g) {
    return std::equal(prefix.begin(), prefix.end(), g.begin());
  });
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

/// What a worker's workspace keeps between requests: the rest is returned after each reply.
constexpr std::uint64_t kWorkspaceKept = std::uint64_t{64} << 20;

std::size_t resolved_workers(const ServerOptions& o) {
  return o.workers == 0 ? usable_cores() : o.workers;
}
std::uint64_t resolved_budget(const ServerOptions& o) {
  return o.max_memory == 0 ? memory_budget_default() : o.max_memory;
}

/// The request's source timestamp to now, by the system clock; -1 without a timestamp.
std::int64_t transit_us(std::int64_t source_time_ns) {
  if (source_time_ns <= 0) return -1;
  const std::int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                  std::chrono::system_clock::now().time_since_epoch())
                                  .count();
  return (now_ns - source_time_ns) / 1000;
}

std::string hex_prefix(const wire::Guid& id) {
  return wire::to_hex(id).substr(0, 24);
}

class Server::Impl {
 public:
  explicit Impl(ServerOptions options)
      : options_(std::move(options)),
        limits_{options_.max_cells, options_.max_path_cells},
        memory_(resolved_budget(options_), resolved_workers(options_), kWorkspaceKept),
        board_(options_.queue_capacity, options_.idle_spin),
        maps_(limits_, options_.max_maps_per_client) {
    check_options(options_);
    options_.workers = resolved_workers(options_);
    options_.max_memory = memory_.budget();
    if (options_.server_id.empty()) options_.server_id = default_server_id();
    host_ = host_name().substr(0, wire::kMaxHostLength);
    own_partition_ = server_partition(options_.server_id);
  }

  ~Impl() {
    request_stop();
    wait();
    // Normally gone already (the DDS thread's last act); if not, the listener must not outlive
    // the members it uses, which are destroyed before requests_.
    try {
      if (requests_ && options_.intake_listener) requests_->clear_listener();
    } catch (...) {
    }
    requests_.reset();
  }

  void start();
  void request_stop();
  void wait();

  ServerCounters counters() const;
  bool wait_until(const std::function<bool(const ServerCounters&)>& condition,
                  std::chrono::milliseconds timeout) const;
  const ServerOptions& options() const { return options_; }
  bool stop_requested() const { return stop_requested_.load(); }
  void pause_workers(bool paused) { board_.pause(paused); }
  void pause_intake(bool paused) {
    intake_paused_ = paused;
    if (!paused && running_.load()) wake_->trigger();  // the DDS thread takes what waits
  }

 private:
  enum class Phase { serving, draining, stopping };

  /// Holds intake_mutex_; replies made meanwhile are deferred (send() queues them for the DDS
  /// thread), so nobody writes to DDS while holding it: the receive thread, which waits for it
  /// in the request listener, also takes the acknowledgements a blocked write waits for. For the
  /// same reason the only DDS calls made under it are a take of requests and the question which
  /// matched writer sent one (dds_get_matched_publication_data: the reader's entity and DDSI
  /// locks, as a take, none of a proxy writer's): Cyclone calls the listener holding its proxy
  /// writer's delivery lock, so a thread that held intake_mutex_ and then asked DDS for anything
  /// that lock guards (other readers' samples, a write) could deadlock with it.
  class IntakeLock {
   public:
    explicit IntakeLock(Impl& server) : lock_(server.intake_mutex_), before_(t_replies_deferred) {
      t_replies_deferred = true;
    }
    ~IntakeLock() { t_replies_deferred = before_; }
    IntakeLock(const IntakeLock&) = delete;
    IntakeLock& operator=(const IntakeLock&) = delete;

   private:
    std::unique_lock<std::mutex> lock_;
    bool before_;
  };

  // DDS thread.
  void run_dds();
  void take_maps();
  /// False when there was nothing to take. Under IntakeLock.
  bool take_requests(Phase phase);
  /// The DDS thread's take of requests: one batch under IntakeLock, then the replies it deferred
  /// written. False when there was nothing to take.
  bool take_and_answer_requests(Phase phase);
  /// The request listener, on Cyclone's receive thread (ServerOptions::intake_listener).
  void on_requests() noexcept;
  /// Writes the replies intake deferred (DDS thread, not under IntakeLock).
  void flush_deferred();
  /// While a reply of the DDS thread waits for acknowledgements: takes what waits in the request,
  /// cancel and map readers, holding the replies that makes (see write_reply). Logs a failure.
  void relieve_intake() noexcept;
  /// Takes cancels and handles them; their replies are held for flush_deferred.
  void take_cancels_held();
  std::size_t deferred_count() const;
  /// deferred_count() and what is left of the batch flush_deferred is writing: the replies held.
  std::size_t held_count() const;
  void take_cancels();
  void handle_request(const wire::Received<wire::PlanRequestMsg>& sample, Phase phase);
  /// The GUID of the writer that sent a sample to `reader`, from DDS discovery; nullopt when the
  /// writer has left since.
  template <class Reader>
  std::optional<wire::Guid> sender_of(const Reader& reader, std::uint64_t publication);
  /// False (and answered forbidden to the sender, counted and logged) unless `client_id`
  /// belongs to the participant that wrote the sample.
  /// A request that is malformed as well (`problem`) is answered malformed, to the sender too.
  bool authorised(std::optional<wire::Guid> sender, const wire::Guid& client_id,
                  std::uint64_t request_id, std::string_view what,
                  const Validation* problem = nullptr);
  void handle_cancel(const wire::CancelMsg& msg);
  void expire_queued(Clock::time_point now);
  void begin_shutdown();
  void stop_running_for_shutdown();
  void publish_status();
  void log_summary(Clock::time_point now);
  /// Remembers which request writer speaks for which client.
  void track_client(std::uint64_t publication, const wire::Guid& client);
  /// Forgets the clients whose request writers all left (a killed client: when its lease ran
  /// out), dropping their queued work unanswered; their running work finishes.
  void sweep_departed_clients();

  // Workers.
  void run_worker(std::size_t index);
  wire::PlanReplyMsg plan(core::Engine& engine, Job& job, Clock::time_point started);
  /// Takes a job off the board; while stopping, wakes the DDS thread to see it.
  void finished(const Job& job);

  /// Answers without planning (validation failures, busy, shutting down) and counts it.
  void reject(const JobKey& key, const Validation& problem, std::string_view algorithm = "-");
  /// Answers a queued job that never ran (cancelled, expired, shutting down).
  void drop(const Job& job, StatusCode code, std::string message);
  /// Writes a reply; a failed write (client gone, writes timing out) is logged and counted. Under
  /// IntakeLock the reply is queued for the DDS thread instead (flush_deferred()).
  void send(wire::PlanReplyMsg& reply);
  /// Writes a reply once the reply writer has matched a reader of its client's participant (see
  /// await_client_reader): a worker waits for that; the DDS thread parks the reply instead
  /// (write_parked), since it serves every client.
  void write_reply(wire::PlanReplyMsg& reply);
  void write_now(wire::PlanReplyMsg& reply);
  /// Waits (kReaderPatience at most, once per client participant) until the reply writer has
  /// matched a reader of `client`'s participant: a reply written before is delivered to no one.
  /// Worker threads only.
  void await_client_reader(const wire::Guid& client);
  /// Whether a reader of this participant was matched, or looked for until kReaderPatience.
  bool reader_settled(const ReaderPrefix& prefix);
  void remember_reader(const wire::Guid& client, bool found);
  /// Writes the parked replies whose client's reader is now matched or whose patience is over;
  /// all of them with `all`. DDS thread only.
  void write_parked(bool all);

  ServerOptions options_;
  wire::Limits limits_;
  std::string host_;
  std::string own_partition_;

  // DDS entities; the participant first so it is deleted last.
  std::optional<wire::dds::Participant> participant_;
  std::optional<wire::RequestReader> requests_;
  std::optional<wire::CancelReader> cancels_;
  std::optional<wire::MapReader> map_reader_;
  std::optional<wire::ReplyWriter> replies_;
  std::optional<wire::StatusWriter> status_;
  std::optional<wire::dds::GuardCondition> wake_;

  /// Declared before the board: queued jobs release their charge into it.
  MemoryLedger memory_;
  JobBoard board_;
  // The intake state, under intake_mutex_ (IntakeLock): the request listener and the DDS thread
  // both take requests.
  std::mutex intake_mutex_;
  std::atomic<Phase> intake_phase_{Phase::serving};
  std::atomic<bool> intake_paused_{false};  ///< pause_intake()
  /// Held while maps are taken and applied (the DDS thread and the request listener both do);
  /// taken before, never under, intake_mutex_.
  std::mutex map_take_mutex_;
  MapStore maps_;
  Tombstones tombstones_;
  /// Who wrote each sample (publication handle → writer GUID), from DDS discovery.
  SenderDirectory senders_;
  PerSenderLogLimit forbidden_log_, map_log_;
  std::vector<wire::Received<wire::PlanRequestMsg>> request_batch_;
  /// The transit of the request being handled, for the replies intake gives (under the lock).
  std::int64_t intake_transit_us_ = 0;
  // Replies made under IntakeLock, for the DDS thread to write.
  mutable std::mutex deferred_mutex_;
  std::vector<wire::PlanReplyMsg> deferred_;
  std::size_t flushing_ = 0;  // replies of flush_deferred's batch not yet written
  // When the DDS thread publishes the next status (DDS thread only; relieve_intake too, so that
  // the status goes on while a reply waits).
  Clock::time_point next_status_{};
  LatencyWindow latency_;
  // Which request writers speak for which clients (under intake_mutex_).
  std::map<std::uint64_t, std::set<wire::Guid>> writer_clients_;
  std::map<wire::Guid, std::set<std::uint64_t>> client_writers_;
  std::atomic<std::size_t> known_clients_{0};

  std::thread dds_thread_;
  std::vector<std::thread> workers_;
  std::atomic<bool> started_{false};
  std::atomic<bool> running_{false};  ///< the threads exist and wake_ may be triggered
  std::atomic<bool> stop_requested_{false};
  std::mutex wait_mutex_;
  /// Bumped and broadcast on every observable change, for wait_until().
  mutable std::mutex changes_mutex_;
  mutable std::condition_variable changes_;
  std::uint64_t change_count_ = 0;
  void changed() {
    {
      std::lock_guard lock(changes_mutex_);
      ++change_count_;
    }
    changes_.notify_all();
  }

  struct Counters {
    std::atomic<std::uint64_t> received{0}, replied{0}, served{0}, ok{0}, rejected{0}, busy{0},
        cancelled{0}, timed_out{0}, internal{0}, reply_failures{0}, cancels{0}, duplicates{0},
        abandoned{0}, shed{0}, forbidden{0}, maps_refused{0};
  } counters_;
  // Client participants (the first 12 bytes of their GUIDs) whose reply reader the reply writer
  // has matched, and those waited for in vain (their replies are written without waiting again).
  std::mutex readers_mutex_;
  std::set<std::array<std::uint8_t, 12>> readers_matched_, readers_missing_;
  // The DDS thread's replies to clients whose reader is not matched yet (DDS thread only).
  struct Parked {
    wire::PlanReplyMsg reply;
    Clock::time_point until;
  };
  std::vector<Parked> parked_;

  // For the periodic summary and the shedding log (DDS thread only).
  Clock::time_point last_summary_{};
  Clock::time_point last_shed_log_{};
  std::uint64_t served_at_last_summary_ = 0;
  std::uint64_t busy_at_last_summary_ = 0;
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
  // The ReplyWriter before the RequestReader, so a client that matched our reader can be
  // answered. Its writes block kReplyWriteSlice at a time (write_reply says why).
  wire::EndpointOptions reply_where = where;
  reply_where.qos = wire::qos::plan_reply();
  reply_where.qos->reliable(kReplyWriteSlice);
  replies_.emplace(*participant_, reply_where);
  status_.emplace(*participant_, where);
  // The map reader takes any number of map ids (MapStore holds 64 grids and refuses the rest):
  // with the topic's 64-instance limit, a 65th map id from clients that keep theirs registered
  // is a sample the reader cannot store, which Cyclone retries on its receive thread for as long
  // as the reader is full, and the server stops hearing anything (80 maps from two clients did
  // it). 64 samples at a time still wait for the taking.
  wire::EndpointOptions map_where = where;
  map_where.qos = wire::qos::map();
  map_where.qos->resource_limits(64, -1, 1);
  map_reader_.emplace(*participant_, map_where);
  cancels_.emplace(*participant_, where);
  // Requests are read on the configured partitions (a client that chose no server reaches every
  // server there) and on this server's own, where a client that chose it reaches it alone.
  wire::EndpointOptions intake = where;
  if (intake.partitions.empty()) intake.partitions.emplace_back();  // the default partition ""
  intake.partitions.push_back(own_partition_);
  requests_.emplace(*participant_, intake);
  wake_.emplace(*participant_);

  // Maps already published (transient-local) are held before the first request is looked at.
  take_maps();
  publish_status();
  last_summary_ = Clock::now();

  try {
    workers_.reserve(options_.workers);
    for (std::size_t i = 0; i < options_.workers; ++i) {
      workers_.emplace_back([this, i] { run_worker(i); });
    }
    // From here request_stop() may trigger wake_; before, the DDS thread's first round sees the
    // stop flag.
    running_ = true;
    if (options_.intake_listener) {
      requests_->set_listener([this] { on_requests(); });
      // Requests that arrived before the listener called none: the DDS thread's first round,
      // at once, takes them.
      wake_->trigger();
    }
    dds_thread_ = std::thread([this] { run_dds(); });
  } catch (...) {
    if (options_.intake_listener) requests_->clear_listener();
    running_ = false;
    board_.close();
    for (std::thread& w : workers_)
      w.join();
    workers_.clear();
    throw;
  }
  spdlog::info(
      "rstar-server {} '{}' on domain {}{}: {} workers, queue {}, max {} cells, max path {} "
      "cells, timeout {} ms default / {} ms max",
      version(), options_.server_id, participant_->domain_id(),
      options_.partitions.empty() ? std::string()
                                  : " partition " + options_.partitions.front() +
                                        (options_.partitions.size() > 1 ? ",..." : ""),
      options_.workers, options_.queue_capacity, options_.max_cells, options_.max_path_cells,
      options_.default_timeout_ms, options_.max_timeout_ms);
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

ServerCounters Server::Impl::counters() const {
  ServerCounters c;
  c.received = counters_.received.load();
  c.replied = counters_.replied.load();
  c.served = counters_.served.load();
  c.ok = counters_.ok.load();
  c.rejected = counters_.rejected.load();
  c.busy = counters_.busy.load();
  c.cancelled = counters_.cancelled.load();
  c.timed_out = counters_.timed_out.load();
  c.internal = counters_.internal.load();
  c.reply_failures = counters_.reply_failures.load();
  c.shed = counters_.shed.load();
  c.cancels = counters_.cancels.load();
  c.duplicates = counters_.duplicates.load();
  c.clients = board_.clients();
  c.known_clients = known_clients_.load();
  c.abandoned = counters_.abandoned.load();
  c.maps = maps_.size();
  c.forbidden = counters_.forbidden.load();
  c.maps_refused = counters_.maps_refused.load();
  c.memory_in_use = memory_.committed(maps_.bytes());
  c.memory_budget = memory_.budget();
  c.queue_depth = board_.depth();
  c.in_flight = board_.in_flight();
  return c;
}

bool Server::Impl::wait_until(const std::function<bool(const ServerCounters&)>& condition,
                              std::chrono::milliseconds timeout) const {
  const auto deadline = Clock::now() + timeout;
  std::unique_lock lock(changes_mutex_);
  for (;;) {
    const std::uint64_t seen = change_count_;
    lock.unlock();  // counters() takes the board's lock: never both at once
    if (condition(counters())) return true;
    lock.lock();
    if (!changes_.wait_until(lock, deadline, [&] { return change_count_ != seen; })) {
      lock.unlock();
      return condition(counters());
    }
  }
}

// ---- The DDS thread -------------------------------------------------------------------------

void Server::Impl::run_dds() {
  t_dds_thread = true;
  constexpr std::intptr_t kRequests = 1, kCancels = 2, kMaps = 3, kWake = 4;
  std::optional<wire::dds::WaitSet> waitset;
  try {
    waitset.emplace(*participant_);
    // With the listener taking requests, their condition would wake this thread for each one.
    if (!options_.intake_listener) waitset->attach(requests_->condition(), kRequests);
    waitset->attach(cancels_->condition(), kCancels);
    waitset->attach(map_reader_->condition(), kMaps);
    waitset->attach(*wake_, kWake);
  } catch (const std::exception& e) {
    // Without a waitset the server cannot serve: stop, still answering whatever can be answered.
    spdlog::critical("DDS waitset: {}; stopping", e.what());
    stop_requested_ = true;
  }

  Phase phase = Phase::serving;
  Clock::time_point grace_end{};
  bool grace_over = false;
  next_status_ = Clock::now() + options_.status_period;
  std::array<std::intptr_t, 8> fired{};
  int consecutive_errors = 0;
  bool requests_left = false;  // the last round stopped with requests still to take

  while (phase != Phase::stopping) {
    try {
      auto wake_at = next_status_;
      if (requests_left) wake_at = Clock::now();
      // Parked replies: their readers' discovery is looked at every few ms.
      if (!parked_.empty()) wake_at = std::min(wake_at, Clock::now() + 2ms);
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
        {
          IntakeLock intake(*this);
          intake_phase_ = Phase::draining;
        }
        begin_shutdown();
        phase = Phase::draining;
        grace_end = Clock::now() + options_.shutdown_grace;
      }
      take_maps();
      flush_deferred();  // the request listener's
      // Requests before cancels: a cancel taken in the same round finds its request queued.
      // Bounded, so that cancels, expiry and the status keep their turn under a flood. With the
      // listener, this takes only what it left (see on_requests).
      requests_left = false;
      for (int rounds = 0; take_and_answer_requests(phase); ++rounds) {
        if (rounds == 31) {
          requests_left = true;
          break;
        }
      }
      take_cancels();
      write_parked(false);
      const auto now = Clock::now();
      expire_queued(now);
      if (now >= next_status_) {
        sweep_departed_clients();
        publish_status();
        log_summary(now);
        next_status_ = std::max(next_status_ + options_.status_period, now);
      }
      // Replies relieve_intake held while the last writes waited: written next round, at once.
      if (deferred_count() > 0) requests_left = true;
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
  for (std::thread& w : workers_)
    w.join();
  waitset.reset();
  try {
    // The last requests that arrived while stopping; then the reader goes, so that clients see
    // no server rather than one that never answers.
    if (options_.intake_listener) requests_->clear_listener();  // waits for a call in progress
    flush_deferred();
    intake_phase_ = Phase::stopping;  // nothing else takes requests now
    while (take_and_answer_requests(Phase::stopping)) {
    }
    requests_.reset();
    take_cancels();
    write_parked(true);
    wire::ServerStatusMsg key;
    key.server_id = options_.server_id;
    status_->dispose(key);
  } catch (const std::exception& e) {
    spdlog::error("while stopping: {}", e.what());
    flush_deferred();  // what was deferred before the failure is still answered
    write_parked(true);
  }
  const ServerCounters c = counters();
  spdlog::info(
      "stopped: {} received, {} replied, {} served, {} rejected ({} busy), {} cancelled, "
      "{} timed out, {} reply failures, {} shed",
      c.received, c.replied, c.served, c.rejected, c.busy, c.cancelled, c.timed_out,
      c.reply_failures, c.shed);
}

void Server::Impl::take_maps() {
  // One thread at a time takes and applies, so that a map's updates are applied in order; the
  // take itself is not under the intake lock (see IntakeLock).
  std::lock_guard in_order(map_take_mutex_);
  std::vector<wire::Received<wire::MapMsg>> got;
  while (map_reader_->take(got, 8) > 0) {
    // Who wrote each sample, and which participants have a map writer now (an id's owner holds
    // it while it is one of them); not under the intake lock, though it would be safe there.
    const std::set<ParticipantId> live = participants_of(map_reader_->matched_writer_guids());
    std::vector<std::optional<ParticipantId>> senders;
    for (const auto& sample : got) {
      const auto sender = sender_of(*map_reader_, sample.publication);
      senders.push_back(sender ? std::optional(participant_of(*sender)) : std::nullopt);
    }
    IntakeLock intake(*this);  // after the take: see IntakeLock
    for (std::size_t i = 0; i < got.size(); ++i) {
      const MapStore::Update u = maps_.apply(got[i], senders[i], live);
      if (u.kind == MapStore::Update::Kind::refused) counters_.maps_refused.fetch_add(1);
      changed();
      switch (u.kind) {
        case MapStore::Update::Kind::stored:
        case MapStore::Update::Kind::replaced:
        case MapStore::Update::Kind::removed:
          spdlog::info("{}", u.message);
          break;
        case MapStore::Update::Kind::refused:
          // One line a second per sender: a participant publishing hundreds of maps does not
          // flood the log.
          if (const auto held =
                  map_log_.allow(senders[i].value_or(ParticipantId{}), Clock::now())) {
            spdlog::warn("{}{}", u.message,
                         *held == 0 ? std::string()
                                    : " (" + std::to_string(*held) +
                                          " more refused from this sender in the last second)");
          }
          break;
        case MapStore::Update::Kind::ignored:
          break;
      }
    }
    got.clear();
  }
}

void Server::Impl::on_requests() noexcept {
  bool wake = true;  // after a failure too: the DDS thread takes what is left
  try {
    // A map published just before the request that names it is held first (it arrived first):
    // the DDS thread, woken by it, may not have taken it yet.
    take_maps();
    bool left = false;
    {
      IntakeLock intake(*this);
      for (;;) {
        if (held_count() >= std::min(kMaxDeferredReplies, options_.max_held_replies)) {
          left = true;  // the DDS thread takes the rest as it writes these
          break;
        }
        if (!take_requests(intake_phase_.load())) break;
      }
    }
    wake = left || deferred_count() > 0;
  } catch (const std::exception& e) {
    spdlog::error("request listener: {}", e.what());
  } catch (...) {
    spdlog::error("request listener: unknown exception");
  }
  if (!wake) return;
  try {
    wake_->trigger();
  } catch (const std::exception& e) {
    spdlog::error("request listener: waking the DDS thread: {}", e.what());
  } catch (...) {
  }
}

std::size_t Server::Impl::deferred_count() const {
  std::lock_guard lock(deferred_mutex_);
  return deferred_.size();
}

std::size_t Server::Impl::held_count() const {
  std::lock_guard lock(deferred_mutex_);
  return deferred_.size() + flushing_;
}

void Server::Impl::flush_deferred() {
  std::vector<wire::PlanReplyMsg> replies;
  {
    std::lock_guard lock(deferred_mutex_);
    replies.swap(deferred_);
    flushing_ = replies.size();
  }
  struct Done {  // on every path out
    Impl* self;
    ~Done() {
      std::lock_guard lock(self->deferred_mutex_);
      self->flushing_ = 0;
    }
  } done{this};
  for (wire::PlanReplyMsg& reply : replies) {
    write_reply(reply);
    std::lock_guard lock(deferred_mutex_);
    --flushing_;
  }
}

bool Server::Impl::take_and_answer_requests(Phase phase) {
  bool took = false;
  {
    IntakeLock intake(*this);
    took = take_requests(phase);
  }
  flush_deferred();
  return took;
}

bool Server::Impl::take_requests(Phase phase) {
  request_batch_.clear();
  if (intake_paused_.load() && phase != Phase::stopping) return false;
  // A few at a time: each may hold a grid of up to 16 MiB.
  if (requests_->take(request_batch_, kRequestBatch) == 0) return false;
  for (const auto& sample : request_batch_) {
    counters_.received.fetch_add(1);
    try {
      // Before anything else: a request acts only for the participant that wrote it.
      if (!authorised(sender_of(*requests_, sample.publication), sample.msg.client_id,
                      sample.msg.request_id, "request", &sample.problem)) {
        continue;
      }
      track_client(sample.publication, sample.msg.client_id);
      intake_transit_us_ = transit_us(sample.source_time_ns);
      handle_request(sample, phase);
    } catch (const std::exception& e) {
      // handle_request answers every failure it knows; this is for the ones it does not.
      spdlog::error("request {}:{}: {}", short_id(sample.msg.client_id), sample.msg.request_id,
                    e.what());
      try {
        reject({sample.msg.client_id, sample.msg.request_id},
               Validation::fail(StatusCode::internal, std::string("server error: ") + e.what()));
      } catch (...) {
      }
    }
  }
  request_batch_.clear();
  return true;
}

void Server::Impl::handle_request(const wire::Received<wire::PlanRequestMsg>& sample, Phase phase) {
  const wire::PlanRequestMsg& msg = sample.msg;
  const JobKey key{msg.client_id, msg.request_id};
  const std::string_view algorithm = core::to_string(msg.algorithm);
  if (!sample.problem.ok()) return reject(key, sample.problem, algorithm);
  if (phase != Phase::serving) {
    return reject(key,
                  Validation::fail(StatusCode::shutting_down,
                                   "server '" + options_.server_id +
                                       "' is shutting down; send the request to another server"),
                  algorithm);
  }
  const auto now = Clock::now();
  if (board_.contains(key)) {
    // Idempotence: the same request again (a client's re-send, a failover that raced its
    // server's reply) is neither planned again nor answered twice; the one held answers it.
    counters_.duplicates.fetch_add(1);
    changed();
    spdlog::debug("request {}:{} {} -> ignored: already queued or running", short_id(key.client_id),
                  key.request_id, algorithm);
    return;
  }
  if (tombstones_.consume(key, now)) {
    wire::PlanReplyMsg reply = wire::to_reply(
        key.client_id, key.request_id,
        Validation::fail(StatusCode::cancelled, "cancelled before the server received it"));
    counters_.cancelled.fetch_add(1);
    counters_.rejected.fetch_add(1);
    spdlog::debug("request {}:{} {} -> cancelled (cancel arrived first)", short_id(key.client_id),
                  key.request_id, algorithm);
    return send(reply);
  }
  // Full is checked before the (possibly large) grid is converted: a busy server should say so
  // cheaply. Jobs are added only under the intake lock, so the queue cannot fill up in between.
  if (board_.full()) {
    counters_.busy.fetch_add(1);
    return reject(key,
                  Validation::fail(StatusCode::busy,
                                   "queue full: " + std::to_string(board_.capacity()) +
                                       " requests wait for " + std::to_string(options_.workers) +
                                       " workers; retry later or on another server"),
                  algorithm);
  }
  auto checked =
      wire::to_job(msg, limits_, [this](const wire::MapRefMsg& ref) { return maps_.find(ref); });
  if (!checked) {
    Validation problem = checked.problem();
    if (problem.code == StatusCode::unknown_map) {
      problem.message = maps_.describe_miss(std::get<wire::MapRefMsg>(msg.grid));
    }
    return reject(key, problem, algorithm);
  }

  // The memory budget: an inline grid is held until the job goes, and the search may grow a
  // workspace up to the engine's bound for this grid.
  const bool inline_grid = std::holds_alternative<wire::OccupancyGridMsg>(msg.grid);
  const MemoryLedger::Need need{
      inline_grid ? checked->grid->padded_size() : 0,
      core::Engine::workspace_bound(static_cast<std::size_t>(checked->grid->width()),
                                    static_cast<std::size_t>(checked->grid->height()))};
  std::unique_ptr<MemoryLedger::Charge> charge;
  switch (memory_.reserve(need, maps_.bytes(), charge)) {
    case MemoryLedger::Verdict::fits:
      break;
    case MemoryLedger::Verdict::busy:
      counters_.busy.fetch_add(1);
      return reject(
          key,
          Validation::fail(StatusCode::busy,
                           "memory budget: the request needs " +
                               std::to_string((need.grid_bytes + need.workspace_bytes) >> 20) +
                               " MiB besides the " +
                               std::to_string(memory_.committed(maps_.bytes()) >> 20) +
                               " MiB committed, of " + std::to_string(memory_.budget() >> 20) +
                               " MiB (--max-memory); retry later or on another server"),
          algorithm);
    case MemoryLedger::Verdict::never:
      return reject(
          key,
          Validation::fail(StatusCode::grid_too_large,
                           "memory budget: a " + std::to_string(checked->grid->width()) + " x " +
                               std::to_string(checked->grid->height()) + " grid needs " +
                               std::to_string((need.grid_bytes + need.workspace_bytes) >> 20) +
                               " MiB to plan, more than this server's budget of " +
                               std::to_string(memory_.budget() >> 20) +
                               " MiB (--max-memory) allows even when idle"),
          algorithm);
  }

  auto job = std::make_shared<Job>();
  job->key = key;
  job->memory = std::move(charge);
  job->transit_us = intake_transit_us_;
  job->grid = std::move(checked->grid);
  job->query = std::move(checked->query);
  job->received = now;
  job->timeout_ms = msg.timeout_ms == 0 ? options_.default_timeout_ms
                                        : std::min(msg.timeout_ms, options_.max_timeout_ms);
  job->deadline = now + std::chrono::milliseconds(job->timeout_ms);
  switch (board_.push(job)) {
    case JobBoard::Push::queued:
      changed();
      break;
    case JobBoard::Push::full:  // not reached (see above), answered all the same
      counters_.busy.fetch_add(1);
      return reject(key, Validation::fail(StatusCode::busy, "queue full; retry later"), algorithm);
    case JobBoard::Push::duplicate:  // not reached (see above), ignored all the same
      counters_.duplicates.fetch_add(1);
      return;
    case JobBoard::Push::closed:
      return reject(key, Validation::fail(StatusCode::shutting_down, "server is shutting down"),
                    algorithm);
  }
}

void Server::Impl::take_cancels() {
  take_cancels_held();
  flush_deferred();  // the cancelled requests' replies, made under the intake lock
}

void Server::Impl::take_cancels_held() {
  std::vector<wire::Received<wire::CancelMsg>> got;
  while (cancels_->take(got, 64) > 0) {
    IntakeLock intake(*this);  // after the take: see IntakeLock
    for (const auto& sample : got) {
      try {
        counters_.cancels.fetch_add(1);
        if (!authorised(sender_of(*cancels_, sample.publication), sample.msg.client_id,
                        sample.msg.request_id, "cancel")) {
          continue;
        }
        if (sample.problem.ok()) handle_cancel(sample.msg);
        changed();
      } catch (const std::exception& e) {
        spdlog::error("cancel {}:{}: {}", short_id(sample.msg.client_id), sample.msg.request_id,
                      e.what());
      }
    }
    got.clear();
  }
}

void Server::Impl::handle_cancel(const wire::CancelMsg& msg) {
  const JobKey key{msg.client_id, msg.request_id};
  const JobBoard::Cancelled c = board_.cancel(key);
  switch (c.where) {
    case JobBoard::Where::queued:
      counters_.cancelled.fetch_add(1);
      drop(*c.job, StatusCode::cancelled, "cancelled by the client while queued");
      break;
    case JobBoard::Where::running:
      spdlog::debug("request {}:{} cancel: stopping the search", short_id(key.client_id),
                    key.request_id);
      break;  // the worker answers cancelled (or with the outcome if it finished first)
    case JobBoard::Where::unknown:
      // Not seen yet, or already answered: remember it long enough for a late request.
      tombstones_.add(key, Clock::now() + std::chrono::milliseconds(options_.max_timeout_ms));
      break;
  }
}

void Server::Impl::expire_queued(Clock::time_point now) {
  for (const JobPtr& job : board_.take_expired(now)) {
    counters_.timed_out.fetch_add(1);
    drop(*job, StatusCode::timeout,
         "deadline of " + std::to_string(job->timeout_ms) +
             " ms passed while queued; not planned (the timeout includes queue wait)");
  }
}

void Server::Impl::begin_shutdown() {
  const std::vector<JobPtr> queued = board_.close();
  for (const JobPtr& job : queued) {
    drop(*job, StatusCode::shutting_down,
         "server '" + options_.server_id +
             "' is shutting down; the request was queued and not planned: send it to another "
             "server");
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

void Server::Impl::publish_status() {
  const LatencyWindow::Summary lat = latency_.summary();
  wire::ServerStatusMsg st;
  st.server_id = options_.server_id;
  st.host = host_;
  st.pid = static_cast<std::uint32_t>(::getpid());
  st.version = version();
  st.workers = static_cast<std::uint32_t>(options_.workers);
  st.queue_depth = static_cast<std::uint32_t>(board_.depth());
  st.queue_capacity = static_cast<std::uint32_t>(options_.queue_capacity);
  st.in_flight = static_cast<std::uint32_t>(board_.in_flight());
  st.served = counters_.served.load();
  st.rejected = counters_.rejected.load();
  st.latency_p50_us = lat.p50_us;
  st.latency_p99_us = lat.p99_us;
  st.max_cells = options_.max_cells;
  st.max_path_cells = options_.max_path_cells;
  st.partition = own_partition_;
  st.clients = static_cast<std::uint32_t>(std::max(known_clients_.load(), board_.clients()));
  st.duplicates = counters_.duplicates.load();
  st.abandoned = counters_.abandoned.load();
  st.shed = counters_.shed.load();
  st.reply_failures = counters_.reply_failures.load();
  st.forbidden = counters_.forbidden.load();
  st.maps_refused = counters_.maps_refused.load();
  st.memory_in_use = memory_.committed(maps_.bytes());
  st.memory_budget = memory_.budget();
  status_->write(st);
}

void Server::Impl::track_client(std::uint64_t publication, const wire::Guid& client) {
  if (publication == 0) return;
  if (writer_clients_[publication].insert(client).second) {
    client_writers_[client].insert(publication);
    known_clients_ = client_writers_.size();
  }
}

void Server::Impl::sweep_departed_clients() {
  // The writers known before DDS is asked which are matched: one that matches (and sends, and is
  // tracked by the listener) after the question is not taken for one that left.
  std::vector<std::uint64_t> known;
  {
    IntakeLock intake(*this);
    if (writer_clients_.empty()) return;
    for (const auto& [writer, clients] : writer_clients_)
      known.push_back(writer);
  }
  const std::vector<std::uint64_t> live = requests_->matched_writers();  // not under the lock
  const std::set<std::uint64_t> matched(live.begin(), live.end());
  IntakeLock intake(*this);
  for (const std::uint64_t writer : known) {
    const auto w = writer_clients_.find(writer);
    if (w == writer_clients_.end() || matched.contains(writer)) continue;
    for (const wire::Guid& client : w->second) {
      auto c = client_writers_.find(client);
      if (c == client_writers_.end()) continue;
      c->second.erase(w->first);
      if (!c->second.empty()) continue;
      client_writers_.erase(c);
      const std::vector<JobPtr> dropped = board_.take_client(client);
      tombstones_.forget_client(client);
      counters_.abandoned.fetch_add(dropped.size());
      spdlog::info("client {} left: {} queued requests dropped unanswered, running ones finish",
                   short_id(client), dropped.size());
    }
    writer_clients_.erase(w);
  }
  known_clients_ = client_writers_.size();
  changed();
}

void Server::Impl::log_summary(Clock::time_point now) {
  constexpr auto kSummaryPeriod = 10s;
  if (now - last_summary_ < kSummaryPeriod) return;
  const double seconds = std::chrono::duration<double>(now - last_summary_).count();
  const std::uint64_t served = counters_.served.load();
  const std::uint64_t busy = counters_.busy.load();
  const LatencyWindow::Summary lat = latency_.summary(now);
  spdlog::info(
      "{:.1f} served/s, {} busy, latency p50 {} us p99 {} us, queue {}/{}, {} running, "
      "{} maps, {} replies waiting, {} shed in all",
      static_cast<double>(served - served_at_last_summary_) / seconds, busy - busy_at_last_summary_,
      lat.p50_us, lat.p99_us, board_.depth(), options_.queue_capacity, board_.in_flight(),
      maps_.size(), deferred_count(), counters_.shed.load());
  last_summary_ = now;
  served_at_last_summary_ = served;
  busy_at_last_summary_ = busy;
}

// ---- Senders --------------------------------------------------------------------------------

template <class Reader>
std::optional<wire::Guid> Server::Impl::sender_of(const Reader& reader, std::uint64_t publication) {
  if (publication == 0) return std::nullopt;
  if (auto known = senders_.find(publication)) return known;
  // A writer seen for the first time: DDS discovery says whose it is (the reader's own locks
  // only, as a take; see wire::ReaderOf::matched_writer_guid).
  auto guid = reader.matched_writer_guid(publication);
  if (guid) senders_.learn({wire::MatchedWriter{publication, *guid}});
  return guid;
}

bool Server::Impl::authorised(std::optional<wire::Guid> sender, const wire::Guid& client_id,
                              std::uint64_t request_id, std::string_view what,
                              const Validation* problem) {
  if (sender && participant_of(*sender) == participant_of(client_id)) return true;
  if (sender && problem != nullptr && !problem->ok()) {
    // Garbage whose client id is garbage too: what is wrong with it is the first thing to say,
    // and it is said to the writer that sent it, never to the id it happens to carry.
    wire::PlanReplyMsg reply = wire::to_reply(*sender, request_id, *problem);
    counters_.rejected.fetch_add(1);
    send(reply);
    return false;
  }
  counters_.forbidden.fetch_add(1);
  changed();
  std::string why;
  if (sender) {
    why = std::string(what) + " " + std::to_string(request_id) + " names client " +
          hex_prefix(client_id) + ", which is not the participant that wrote it (" +
          hex_prefix(*sender) +
          "): this server acts only for a request's sender; set client_id to your request "
          "writer's GUID";
  } else {
    why = std::string(what) + " " + std::to_string(request_id) + " for client " +
          hex_prefix(client_id) +
          " refused: its writer left before the server could tell whose it was";
  }
  if (const auto held =
          forbidden_log_.allow(sender ? participant_of(*sender) : ParticipantId{}, Clock::now())) {
    spdlog::warn("forbidden: {}{}", why,
                 *held == 0 ? std::string()
                            : " (" + std::to_string(*held) +
                                  " more from this sender in the last second, not logged)");
  }
  // Answered to the writer that sent it (its own client id), never to the one it named; a
  // sender that left has nobody to answer.
  if (sender) {
    wire::PlanReplyMsg reply =
        wire::to_reply(*sender, request_id, Validation::fail(StatusCode::forbidden, why));
    if (what == "request") counters_.rejected.fetch_add(1);
    send(reply);
  }
  return false;
}

// ---- Replies --------------------------------------------------------------------------------

void Server::Impl::reject(const JobKey& key, const Validation& problem,
                          std::string_view algorithm) {
  wire::PlanReplyMsg reply = wire::to_reply(key.client_id, key.request_id, problem);
  reply.transit_us = intake_transit_us_;
  counters_.rejected.fetch_add(1);
  spdlog::debug("request {}:{} {} -> {}: {}", short_id(key.client_id), key.request_id, algorithm,
                wire::to_string(problem.code), problem.message);
  send(reply);
}

void Server::Impl::drop(const Job& job, StatusCode code, std::string message) {
  wire::PlanReplyMsg reply =
      wire::to_reply(job.key.client_id, job.key.request_id, Validation::fail(code, message));
  reply.queue_wait_us = micros(Clock::now() - job.received);
  reply.transit_us = job.transit_us;
  spdlog::debug("request {}:{} {} -> {} after {} us queued", short_id(job.key.client_id),
                job.key.request_id, core::to_string(job.query.algorithm), wire::to_string(code),
                reply.queue_wait_us);
  send(reply);
}

void Server::Impl::send(wire::PlanReplyMsg& reply) {
  if (t_replies_deferred) {
    {
      std::lock_guard lock(deferred_mutex_);
      deferred_.push_back(std::move(reply));
    }
    return;  // the listener wakes the DDS thread for them; the DDS thread flushes them itself
  }
  write_reply(reply);
}

bool Server::Impl::reader_settled(const ReaderPrefix& prefix) {
  std::lock_guard lock(readers_mutex_);
  return readers_matched_.contains(prefix) || readers_missing_.contains(prefix);
}

void Server::Impl::remember_reader(const wire::Guid& client, bool found) {
  const ReaderPrefix prefix = participant_of(client);
  std::lock_guard lock(readers_mutex_);
  // Forgotten past 4096, so that departed clients do not pile up (those still here are looked
  // up again at their next reply).
  if (readers_matched_.size() + readers_missing_.size() > 4096) {
    readers_matched_.clear();
    readers_missing_.clear();
  }
  if (found) {
    readers_matched_.insert(prefix);
  } else if (readers_missing_.insert(prefix).second) {
    spdlog::debug("replies to {}: no reader of its participant matched after {} ms; written anyway",
                  short_id(client), kReaderPatience.count());
  }
}

void Server::Impl::await_client_reader(const wire::Guid& client) {
  // Discovery is per endpoint: the server can hold a client's request (its writer is known here)
  // before it has matched that client's reply reader, whose announcement may come later (a lost
  // datagram is sent again a heartbeat later); a reliable volatile reply written meanwhile
  // reaches no one. Seen as a first plan after wait_for_server that never got its reply.
  const ReaderPrefix prefix = participant_of(client);
  if (reader_settled(prefix)) return;
  const auto deadline = Clock::now() + kReaderPatience;
  for (;;) {
    const bool found = has_reader(replies_->matched_reader_guids(), prefix);
    if (found || Clock::now() >= deadline) {
      remember_reader(client, found);
      return;
    }
    std::this_thread::sleep_for(1ms);
  }
}

void Server::Impl::write_parked(bool all) {
  if (parked_.empty()) return;
  std::vector<wire::Guid> readers;
  try {
    readers = replies_->matched_reader_guids();
  } catch (const std::exception& e) {
    spdlog::debug("parked replies: matched readers unknown: {}", e.what());
    all = true;
  }
  const auto now = Clock::now();
  std::vector<Parked> ready, waiting;
  for (Parked& p : parked_) {
    const ReaderPrefix prefix = participant_of(p.reply.client_id);
    const bool found = has_reader(readers, prefix);
    if (found || now >= p.until) remember_reader(p.reply.client_id, found);
    if (all || found || now >= p.until || reader_settled(prefix)) {
      ready.push_back(std::move(p));
    } else {
      waiting.push_back(std::move(p));
    }
  }
  parked_.swap(waiting);
  for (Parked& p : ready)
    write_now(p.reply);
}

void Server::Impl::write_reply(wire::PlanReplyMsg& reply) {
  reply.server_id = options_.server_id;
  // A worker waits for its client's reader; the DDS thread takes every client's requests, and
  // holding it up for one client's discovery (or for a client that left, whose reader never
  // comes) would hold up all of them: it parks the reply and writes it from its loop once the
  // reader is matched or kReaderPatience has passed (write_parked). Intake's replies come at
  // once after the request, so they race discovery most: a flood's first 2,000 refusals under
  // TSan all went before the server knew the flooder's reader, and reached no one.
  try {
    if (!t_dds_thread) {
      await_client_reader(reply.client_id);
    } else if (const ReaderPrefix prefix = participant_of(reply.client_id);
               !reader_settled(prefix)) {
      if (has_reader(replies_->matched_reader_guids(), prefix)) {
        remember_reader(reply.client_id, true);
      } else {
        parked_.push_back({std::move(reply), Clock::now() + kReaderPatience});
        return;
      }
    }
  } catch (const std::exception& e) {
    spdlog::debug("reply to {}:{}: matched readers unknown: {}", short_id(reply.client_id),
                  reply.request_id, e.what());
  }
  write_now(reply);
}

void Server::Impl::write_now(wire::PlanReplyMsg& reply) {
  struct Announce {  // after the write, and on every path out of it
    Impl* self;
    ~Announce() { self->changed(); }
  } announce{this};
  // A reliable write waits while readers have not acknowledged enough of what was written: a
  // client that does not take its replies fast enough, or acknowledgements still on their way.
  // Its reply is not dropped for that: the write is tried again, kReplyWriteSlice at a time,
  // until it goes through or kReplyPatience has passed. A client that is gone stops holding the
  // writer back once its lease expires (its reader is then unmatched), well within that.
  //
  // The acknowledgements arrive on Cyclone's receive thread, which also delivers requests, and
  // it delivers a sample to a full reader by retrying until the reader has room. So while this
  // thread waits with intake paused (the listener leaves requests once kMaxDeferredReplies wait
  // here), the request reader fills, the receive thread stops, and no acknowledgement can
  // arrive: each reply would then wait kReplyPatience, for good. Between attempts the DDS
  // thread therefore takes what waits in the readers itself (relieve_intake): a flood is then
  // taken while its replies wait, and held (up to options_.max_held_replies), rather than left to
  // stop the receive thread.
  const auto first = Clock::now();
  constexpr int kAttemptsPerSecond = static_cast<int>(1'000ms / kReplyWriteSlice);
  for (int attempt = 1;; ++attempt) {
    try {
      replies_->write(reply);
      if (attempt > kAttemptsPerSecond) {
        spdlog::info("reply to {}:{} delivered after {} attempts", short_id(reply.client_id),
                     reply.request_id, attempt);
      }
      break;
    } catch (const wire::dds::Error& e) {
      const auto give_up = first + (stop_requested_.load() ? kStopReplyPatience : kReplyPatience);
      if (e.code() == wire::dds::Error::kTimeout && Clock::now() < give_up) {
        if (attempt == 1) {
          spdlog::debug("reply to {}:{} waits for acknowledgements ({}); trying again",
                        short_id(reply.client_id), reply.request_id, e.what());
        } else if (attempt == kAttemptsPerSecond) {
          spdlog::warn("reply to {}:{} has waited 1 s: a client does not keep up; trying again",
                       short_id(reply.client_id), reply.request_id);
        }
        if (t_dds_thread) relieve_intake();
        continue;
      }
      counters_.reply_failures.fetch_add(1);
      spdlog::error("reply to {}:{} not delivered after {} attempts: {}", short_id(reply.client_id),
                    reply.request_id, attempt, e.what());
      break;
    } catch (const std::exception& e) {
      counters_.reply_failures.fetch_add(1);
      spdlog::error("reply to {}:{} failed: {}", short_id(reply.client_id), reply.request_id,
                    e.what());
      break;
    }
  }
  counters_.replied.fetch_add(1);
}

void Server::Impl::relieve_intake() noexcept {
  try {
    // The status goes on while replies wait (its writer keeps the last status only, so its write
    // does not wait for a reader): shedding shows in it as it happens.
    if (const auto now = Clock::now(); now >= next_status_) {
      publish_status();
      next_status_ = std::max(next_status_ + options_.status_period, now);
    }
    take_maps();
    take_cancels_held();
    if (!requests_) return;  // stopping: the reader is gone
    IntakeLock intake(*this);
    const Phase phase = intake_phase_.load();
    for (int batch = 0; batch < kReliefBatches; ++batch) {
      // Intake replies waiting to be written (the listener's, those made here, and the rest of
      // the batch being written) against the limit. Only a client that keeps the reply writer
      // waiting while others flood gets past it (tens of seconds at thousands of requests a
      // second with the default).
      if (held_count() < options_.max_held_replies) {
        if (!take_requests(phase)) return;
        continue;
      }
      // No room left to hold a reply: take and drop, so that the receive thread stays free.
      request_batch_.clear();
      const std::size_t n = requests_->take(request_batch_, kRequestBatch);
      request_batch_.clear();
      if (n == 0) return;
      counters_.received.fetch_add(n);
      counters_.shed.fetch_add(n);
      const auto now = Clock::now();
      if (now - last_shed_log_ >= 1s) {
        last_shed_log_ = now;
        spdlog::error(
            "{} replies wait for a client that does not take them: requests are dropped "
            "unanswered until they can be written ({} so far)",
            options_.max_held_replies, counters_.shed.load());
      }
    }
  } catch (const std::exception& e) {
    spdlog::error("taking requests while a reply waits: {}", e.what());
  } catch (...) {
    spdlog::error("taking requests while a reply waits: unknown exception");
  }
}

// ---- Workers --------------------------------------------------------------------------------

void Server::Impl::run_worker(std::size_t index) {
  std::optional<core::Engine> engine;
  for (;;) {
    JobPtr job;
    try {
      if (!engine) engine.emplace();
      job = board_.pop();
    } catch (const std::exception& e) {
      spdlog::error("worker {}: {}", index, e.what());
      std::this_thread::sleep_for(100ms);  // back off: this is out of memory or worse
      continue;
    }
    if (!job) break;
    changed();
    const auto started = Clock::now();
    if (started >= job->deadline) {
      // Expired between the DDS thread's sweeps: answered like the queued ones it expires.
      finished(*job);
      counters_.timed_out.fetch_add(1);
      drop(*job, StatusCode::timeout,
           "deadline of " + std::to_string(job->timeout_ms) +
               " ms passed while queued; not planned (the timeout includes queue wait)");
      continue;
    }
    wire::PlanReplyMsg reply;
    try {
      reply = plan(*engine, *job, started);
    } catch (const std::exception& e) {
      // The engine may be half-way through growing its workspace: start from a fresh one.
      engine.reset();
      reply = wire::to_reply(
          job->key.client_id, job->key.request_id,
          Validation::fail(StatusCode::internal, std::string("planning failed: ") + e.what()));
    } catch (...) {
      engine.reset();
      reply = wire::to_reply(
          job->key.client_id, job->key.request_id,
          Validation::fail(StatusCode::internal, "planning failed: unknown exception"));
    }
    reply.queue_wait_us = micros(started - job->received);
    reply.transit_us = job->transit_us;
    switch (reply.status) {
      case StatusCode::ok:
        counters_.ok.fetch_add(1);
        break;
      case StatusCode::cancelled:
        counters_.cancelled.fetch_add(1);
        break;
      case StatusCode::timeout:
        counters_.timed_out.fetch_add(1);
        break;
      case StatusCode::internal:
        counters_.internal.fetch_add(1);
        spdlog::error("request {}:{}: {}", short_id(reply.client_id), reply.request_id,
                      reply.message);
        break;
      default:
        break;
    }
    counters_.served.fetch_add(1);
    // Off the board before the reply goes out: a client that reuses the id after its reply is
    // not refused as a duplicate.
    finished(*job);
    spdlog::debug("request {}:{} {} -> {} queue {} us planning {} us", short_id(reply.client_id),
                  reply.request_id, core::to_string(job->query.algorithm),
                  wire::to_string(reply.status), reply.queue_wait_us, reply.telemetry.time_us);
    send(reply);
    latency_.record(
        std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - job->received));
    // What a large query grew goes back now, not when the worker next sees a small one: the
    // memory budget counts each idle worker at kWorkspaceKept.
    if (engine) engine->trim(kWorkspaceKept);
    job.reset();  // its grid and its memory charge with it
  }
}

void Server::Impl::finished(const Job& job) {
  board_.finish(job);
  if (!stop_requested_.load()) return;
  try {
    wake_->trigger();  // the DDS thread waits for the last running job
  } catch (const std::exception& e) {
    spdlog::error("waking the DDS thread: {}", e.what());
  }
}

wire::PlanReplyMsg Server::Impl::plan(core::Engine& engine, Job& job, Clock::time_point started) {
  const JobKey& key = job.key;
  const std::string waited = std::to_string(micros(started - job.received) / 1000) + " ms";
  const core::Budget budget{job.deadline, UINT64_MAX, job.stop.get_token()};
  core::PlanResult result;
  if (job.stop.stop_requested()) {
    result.status = core::Status::cancelled;  // between pop() and here: the search would not see
  } else {                                    // it on a grid smaller than its check interval
    result = engine.plan(*job.grid, job.query, budget);
  }
  if (result.status == core::Status::timeout) {
    result.message = "deadline of " + std::to_string(job.timeout_ms) + " ms reached after " +
                     std::to_string(result.telemetry.time_us / 1000) + " ms of planning and " +
                     waited + " queued (" + result.message + ")";
  }
  wire::PlanReplyMsg reply = wire::to_reply(ids_of(key), std::move(result), limits_);
  if (reply.status == StatusCode::cancelled && job.stopped_for_shutdown.load()) {
    reply.status = StatusCode::shutting_down;
    reply.message = "server '" + options_.server_id +
                    "' is shutting down; planning stopped after " + "the " +
                    std::to_string(options_.shutdown_grace.count()) +
                    " ms grace period: send the request to another server";
  } else if (reply.status == StatusCode::cancelled) {
    reply.message = "cancelled by the client while planning";
  }
  return reply;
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
