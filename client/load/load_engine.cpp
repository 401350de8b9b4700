#include "load/load_engine.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <future>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <variant>

#include "common/context.hpp"
#include "common/input.hpp"
#include "common/service.hpp"

namespace rstar::cli {
namespace {

using Clock = std::chrono::steady_clock;

/// The longest pause between two sends of a refused request (LoadOptions::retry_refused).
constexpr auto kMaxRetryPause = std::chrono::milliseconds(100);

/// The service refused the request without planning it, and another send may succeed: busy or
/// shutting down; or, for a map reference, unknown_map — the workload's maps were published and
/// held by a server before the run, so a server without it has not received it yet (with several
/// servers, the one chosen need not be the one that confirmed it).
bool refused(client::Status status, const client::Request& request) {
  return status == client::Status::busy || status == client::Status::shutting_down ||
         (status == client::Status::unknown_map &&
          std::holds_alternative<client::MapRef>(request.grid));
}

std::int64_t micros(Clock::duration d) {
  return std::chrono::duration_cast<std::chrono::microseconds>(d).count();
}

/// The shared state of one run: the clock origin, the observer's lock, the first error.
class Run {
 public:
  Run(client::Client& service, const Workload& workload, const LoadOptions& options,
      const LoadObserver& observer, std::stop_token stop)
      : service_(service),
        workload_(workload),
        options_(options),
        observer_(observer),
        stop_(std::move(stop)),
        start_(Clock::now()),
        measure_start_(start_ + options.warmup),
        measure_end_(options.duration.count() > 0 ? measure_start_ + options.duration
                                                  : Clock::time_point::max()) {}

  bool stopping() const { return stop_.stop_requested() || failed_.load(); }
  Clock::time_point start() const { return start_; }
  Clock::time_point measure_start() const { return measure_start_; }
  Clock::time_point measure_end() const { return measure_end_; }
  std::stop_token stop_token() const { return stop_; }

  /// The next measured sequence number, or nullopt when --requests are all claimed.
  std::optional<std::uint64_t> claim_measured() {
    const std::uint64_t seq = measured_.fetch_add(1);
    if (options_.requests > 0 && seq >= options_.requests) return std::nullopt;
    return seq;
  }
  void count_warmup() { warmup_.fetch_add(1); }
  void count_retry() { retried_.fetch_add(1); }
  std::uint32_t next_problem() {
    return static_cast<std::uint32_t>(next_problem_.fetch_add(1) % workload_.problems.size());
  }

  core::Query query_for(const LoadProblem& p) const {
    return p.query ? *p.query : make_query(options_.planner, p.start, p.goal);
  }

  client::Request request_for(std::uint32_t problem) const {
    const LoadProblem& p = workload_.problems[problem];
    return make_request(query_for(p), workload_.grids[p.grid].source, options_.planner);
  }

  /// Builds the sample of a finished measured request and hands it to the observer.
  void finish(std::uint64_t sequence, std::uint32_t problem, Clock::time_point scheduled,
              Clock::time_point sent, client::Result&& result) {
    const LoadProblem& p = workload_.problems[problem];
    const LoadGrid& grid = workload_.grids[p.grid];
    LoadSample s;
    s.sequence = sequence;
    s.problem = problem;
    s.map_id = grid.id;
    s.query = query_for(p);
    s.planning_timeout_ms = options_.planner.timeout_ms;
    s.status = result.status;
    s.message = std::move(result.message);
    s.server_id = std::move(result.server_id);
    s.telemetry = result.telemetry;
    const Clock::time_point finished = sent + result.latency;
    s.scheduled_us = micros(scheduled - measure_start_);
    s.sent_us = micros(sent - measure_start_);
    s.finished_us = micros(finished - measure_start_);
    s.queue_wait_us = result.queue_wait.count();
    s.failovers = result.failovers;
    s.path_valid = result.ok() && core::check_path(grid.grid, result.path, s.query.start,
                                                   s.query.goal, s.query.diagonal)
                                      .empty();
    std::lock_guard lock(observer_mutex_);
    last_finish_ = std::max(last_finish_, finished);
    ++finished_;
    if (observer_) observer_(s);
  }

  /// Records the first exception of any thread and stops the others.
  void fail(std::exception_ptr error) {
    std::lock_guard lock(error_mutex_);
    if (!error_) error_ = error;
    failed_ = true;
  }
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

  LoadRunInfo info() const {
    LoadRunInfo i;
    i.warmup_requests = warmup_.load();
    i.retried_requests = retried_.load();
    std::lock_guard lock(observer_mutex_);
    i.measured_requests = finished_;
    i.measured_time = std::chrono::duration_cast<std::chrono::microseconds>(
        std::max(last_finish_, measure_start_) - measure_start_);
    return i;
  }

  client::Client& service() { return service_; }
  const LoadOptions& options() const { return options_; }

 private:
  client::Client& service_;
  const Workload& workload_;
  const LoadOptions& options_;
  const LoadObserver& observer_;
  std::stop_token stop_;
  const Clock::time_point start_;
  const Clock::time_point measure_start_;
  const Clock::time_point measure_end_;
  std::atomic<std::uint64_t> measured_{0};
  std::atomic<std::uint64_t> warmup_{0};
  std::atomic<std::uint64_t> retried_{0};
  std::atomic<std::uint64_t> next_problem_{0};
  std::atomic<bool> failed_{false};
  mutable std::mutex observer_mutex_;
  Clock::time_point last_finish_{};
  std::uint64_t finished_ = 0;
  mutable std::mutex error_mutex_;
  std::exception_ptr error_;
};

/// One closed-loop slot: sends a request, waits for its reply, sends the next.
void closed_loop_slot(Run& run) {
  try {
    while (!run.stopping()) {
      // The request is built before the clock is read: a run's end is checked at the moment the
      // request is handed over (building one with a large grid takes a while in a sanitizer build).
      const std::uint32_t problem = run.next_problem();
      const client::Request request = run.request_for(problem);
      const Clock::time_point first_sent = Clock::now();
      std::optional<std::uint64_t> sequence;
      if (first_sent >= run.measure_start()) {
        if (first_sent >= run.measure_end()) break;
        sequence = run.claim_measured();
        if (!sequence) break;
      }
      Clock::time_point sent = first_sent;
      client::Result result = run.service().plan(request, run.options().reply_wait);
      auto pause = std::chrono::milliseconds(1);
      while (run.options().retry_refused && refused(result.status, request) && !run.stopping() &&
             Clock::now() - first_sent < run.options().reply_wait) {
        std::this_thread::sleep_for(pause);
        pause = std::min(pause * 2, kMaxRetryPause);
        run.count_retry();
        sent = Clock::now();
        result = run.service().plan(request, run.options().reply_wait);
      }
      if (!sequence) {
        run.count_warmup();
        continue;
      }
      run.finish(*sequence, problem, first_sent, sent, std::move(result));
    }
  } catch (...) {
    run.fail(std::current_exception());
  }
}

/// A request sent by the open loop, waiting for the collector.
struct InFlight {
  std::future<client::Result> reply;
  std::optional<std::uint64_t> sequence;  ///< nullopt during the warm-up
  std::uint32_t problem = 0;
  Clock::time_point scheduled;
  Clock::time_point sent;
};

/// The open loop: one thread sends at the Poisson arrival times, another takes the replies in
/// order of sending (each reply's time is taken by the client when it arrives, so the order of
/// collection does not change any latency).
class OpenLoop {
 public:
  explicit OpenLoop(Run& run) : run_(run) {}

  void send_all() {
    try {
      PoissonSchedule schedule(run_.options().rate, run_.options().schedule_seed);
      std::mutex sleep_mutex;
      std::condition_variable_any sleep;
      while (!run_.stopping()) {
        const Clock::time_point due = run_.start() + schedule.next();
        std::optional<std::uint64_t> sequence;
        if (due >= run_.measure_start()) {
          if (due >= run_.measure_end()) break;
          sequence = run_.claim_measured();
          if (!sequence) break;
        }
        {
          // Nothing notifies this: it wakes at `due`, or at once when the run is stopped.
          std::unique_lock lock(sleep_mutex);
          sleep.wait_until(lock, run_.stop_token(), due, [] { return false; });
        }
        if (run_.stopping()) break;
        {
          std::unique_lock lock(mutex_);
          room_.wait(lock, [&] { return in_flight_ < run_.options().max_in_flight; });
          ++in_flight_;
        }
        InFlight f;
        f.sequence = sequence;
        f.problem = run_.next_problem();
        f.scheduled = due;
        client::Request request = run_.request_for(f.problem);
        f.sent = Clock::now();
        f.reply = run_.service().plan_async(std::move(request), run_.options().reply_wait);
        {
          std::lock_guard lock(mutex_);
          queue_.push_back(std::move(f));
        }
        ready_.notify_one();
      }
    } catch (...) {
      run_.fail(std::current_exception());
    }
    {
      std::lock_guard lock(mutex_);
      sending_done_ = true;
    }
    ready_.notify_one();
  }

  void collect_all() {
    for (;;) {
      InFlight f;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return !queue_.empty() || sending_done_; });
        if (queue_.empty()) return;
        f = std::move(queue_.front());
        queue_.pop_front();
      }
      // The wait ends with a result or an exception; either way the request is no longer in
      // flight, so the sender may go on.
      std::optional<client::Result> result;
      try {
        result = f.reply.get();
      } catch (...) {
        run_.fail(std::current_exception());
      }
      {
        std::lock_guard lock(mutex_);
        --in_flight_;
      }
      room_.notify_one();
      if (!result) continue;
      if (!f.sequence) {
        run_.count_warmup();
        continue;
      }
      try {
        run_.finish(*f.sequence, f.problem, f.scheduled, f.sent, std::move(*result));
      } catch (...) {
        // Keep collecting: every request sent is still waited for.
        run_.fail(std::current_exception());
      }
    }
  }

 private:
  Run& run_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::condition_variable room_;
  std::deque<InFlight> queue_;
  /// Sent and not yet answered (queued here or being waited for).
  std::size_t in_flight_ = 0;
  bool sending_done_ = false;
};

}  // namespace

Workload scenario_workload(const std::filesystem::path& map, const std::filesystem::path& scen,
                           std::size_t limit) {
  Workload w;
  LoadGrid grid;
  grid.id = map.stem().string();
  grid.grid = load_grid(map);
  std::vector<core::ScenarioProblem> problems = load_scenario(scen);
  if (limit > 0 && problems.size() > limit) problems.resize(limit);
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const core::ScenarioProblem& p = problems[i];
    if (p.map_width != grid.grid.width() || p.map_height != grid.grid.height()) {
      throw InputError("scenario '" + scen.string() + "' problem " + std::to_string(i) +
                       " is for a " + std::to_string(p.map_width) + "x" +
                       std::to_string(p.map_height) + " map, the map is " + size_text(grid.grid));
    }
    if (!grid.grid.in_bounds(p.start) || !grid.grid.in_bounds(p.goal)) {
      throw InputError("scenario '" + scen.string() + "' problem " + std::to_string(i) +
                       ": start or goal outside the " + size_text(grid.grid) + " map");
    }
    w.problems.push_back({0, p.start, p.goal, std::nullopt});
  }
  if (w.problems.empty()) throw InputError("scenario '" + scen.string() + "' has no problems");
  w.description = "scenario " + scen.filename().string() + " on " + grid.id + " (" +
                  std::to_string(w.problems.size()) + " problems)";
  w.grids.push_back(std::move(grid));
  return w;
}

Workload testbed_workload(core::TestbedType type, std::uint64_t first_seed, std::size_t count,
                          const core::TestbedOptions& options) {
  if (count == 0) throw InputError("the testbed needs at least one grid");
  Workload w;
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint64_t seed = first_seed + i;
    core::TestbedTask task;
    try {
      task = core::generate_testbed(type, seed, options);
    } catch (const std::exception& e) {
      throw InputError("cannot generate the " + std::string(core::to_string(type)) +
                       " testbed grid of seed " + std::to_string(seed) + ": " + e.what());
    }
    LoadGrid grid;
    grid.id = std::string(core::to_string(type)) + "/" + std::to_string(seed);
    grid.grid = std::move(task.grid);
    w.problems.push_back({static_cast<std::uint32_t>(i), task.start, task.goal, std::nullopt});
    w.grids.push_back(std::move(grid));
  }
  w.description = "testbed " + std::string(core::to_string(type)) + " seeds " +
                  std::to_string(first_seed) + ".." + std::to_string(first_seed + count - 1) +
                  " (" + std::to_string(options.size) + "x" + std::to_string(options.size) + ")";
  return w;
}

void prepare_grids(client::Client& service, Workload& workload, bool map_ref,
                   const PlannerOptions& planner, std::chrono::milliseconds wait) {
  if (!map_ref) {
    for (LoadGrid& g : workload.grids)
      g.source = client::to_occupancy(g.grid);
    return;
  }
  // A version that grows from run to run, so that a server keeping an older map of the same id
  // takes this one (the newest version wins).
  const auto version =
      static_cast<std::uint32_t>(std::chrono::duration_cast<std::chrono::seconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count());
  for (LoadGrid& g : workload.grids) {
    service.publish_map(g.id, version, g.grid);
    g.source = client::MapRef{g.id, version};
  }
  // The map and the requests travel on different topics, which DDS does not order: wait until
  // every matched server has received the maps (half the budget at most: one that stopped never
  // acknowledges), then probe each with the time left (a server may refuse a map, too large for
  // it, say, and the probe's answer says so).
  const auto deadline = Clock::now() + wait;
  (void)service.wait_for_maps(wait / 2);
  for (std::uint32_t gi = 0; gi < workload.grids.size(); ++gi) {
    const auto it = std::find_if(workload.problems.begin(), workload.problems.end(),
                                 [&](const LoadProblem& p) { return p.grid == gi; });
    if (it == workload.problems.end()) continue;
    const core::Query query = it->query ? *it->query : make_query(planner, it->start, it->goal);
    client::Request probe = make_request(query, workload.grids[gi].source, planner);
    for (;;) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      const client::Result r = service.plan(probe, std::max(left, std::chrono::milliseconds(1)));
      if (r.status != client::Status::unknown_map && r.status != client::Status::no_server &&
          r.status != client::Status::lost)
        break;
      if (Clock::now() >= deadline) {
        throw std::runtime_error("no server had map '" + workload.grids[gi].id + "' within " +
                                 std::to_string(wait.count()) + " ms of publishing it (last: " +
                                 std::string(client::to_string(r.status)) + ")");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
}

PoissonSchedule::PoissonSchedule(double rate, std::uint64_t seed)
    : mean_gap_ns_(1e9 / rate), rng_(seed) {
  if (!(rate > 0) || !std::isfinite(rate)) {
    throw std::invalid_argument("the arrival rate must be a positive number");
  }
}

std::chrono::nanoseconds PoissonSchedule::next() {
  // Inverse transform: −ln(1 − U) is exponential with mean 1 for U uniform in [0, 1).
  const double gap = -std::log1p(-rng_.uniform()) * mean_gap_ns_;
  const double previous = at_ns_;
  at_ns_ += gap;
  if (static_cast<std::int64_t>(at_ns_) <= static_cast<std::int64_t>(previous)) {
    at_ns_ = std::floor(previous) + 1;  // strictly increasing even for a zero draw
  }
  return std::chrono::nanoseconds(static_cast<std::int64_t>(at_ns_));
}

LoadRunInfo run_load(client::Client& service, const Workload& workload, const LoadOptions& options,
                     const LoadObserver& observer, std::stop_token stop) {
  if (workload.problems.empty()) throw std::invalid_argument("the workload has no problems");
  if (options.duration.count() <= 0 && options.requests == 0) {
    throw std::invalid_argument("a load run needs a duration or a number of requests");
  }
  if (options.mode == LoadMode::closed && options.concurrency == 0) {
    throw std::invalid_argument("the concurrency must be at least 1");
  }
  if (options.mode == LoadMode::open && !(options.rate > 0)) {
    throw std::invalid_argument("the arrival rate must be a positive number");
  }
  if (options.max_in_flight == 0) throw std::invalid_argument("max_in_flight must be at least 1");

  Run run(service, workload, options, observer, std::move(stop));
  if (options.mode == LoadMode::closed) {
    std::vector<std::jthread> slots;
    slots.reserve(options.concurrency);
    for (std::size_t i = 0; i < options.concurrency; ++i)
      slots.emplace_back([&run] { closed_loop_slot(run); });
  } else {
    OpenLoop loop(run);
    std::jthread collector([&loop] { loop.collect_all(); });
    loop.send_all();
  }
  run.rethrow();
  return run.info();
}

}  // namespace rstar::cli
