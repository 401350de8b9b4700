#include "experiment/experiment_remote.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <future>
#include <optional>
#include <utility>

#include "common/context.hpp"
#include "common/service.hpp"
#include "load/load_engine.hpp"

namespace rstar::cli {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

/// Beyond the planning timeout, how long a reply may take (queueing, transport) before the
/// request counts as lost — and the server as gone.
constexpr std::chrono::milliseconds kReplyMargin{10'000};
/// How long to wait for the servers' statuses after matching them.
constexpr std::chrono::milliseconds kStatusSettle{2'000};
/// In flight without any server status to size it by.
constexpr std::size_t kFallbackInFlight = 2;

std::string plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

/// Withdraws the batch's maps however the batch ended.
class PublishedBatch {
 public:
  PublishedBatch(client::Client& service, const Workload& workload)
      : service_(service), workload_(workload) {}
  ~PublishedBatch() {
    for (const LoadGrid& g : workload_.grids) {
      try {
        service_.withdraw_map(g.id);
      } catch (const std::exception&) {
        // The client is going away with the experiment; its maps go with it.
      }
    }
  }
  PublishedBatch(const PublishedBatch&) = delete;
  PublishedBatch& operator=(const PublishedBatch&) = delete;

 private:
  client::Client& service_;
  const Workload& workload_;
};

/// One batch of grids: the workload (its grids published by reference once prepared, withdrawn
/// when the batch goes) and the plan index of each of its problems.
struct Batch {
  Workload workload;
  std::vector<std::uint32_t> plan_index;
  /// Declared after the workload it names, so that it withdraws the maps before that goes.
  std::optional<PublishedBatch> published;
  double generate_s = 0;
  double publish_s = 0;
};

}  // namespace

RemoteBackend::RemoteBackend(std::unique_ptr<client::Client> service, const RemoteOptions& options)
    : service_(std::move(service)), options_(options) {
  const auto settle =
      std::min(std::chrono::milliseconds(options.connection.server_wait_ms), kStatusSettle);
  const std::vector<client::ServerInfo> servers = service_->servers(settle);
  std::size_t workers = 0;
  for (const client::ServerInfo& s : servers)
    workers += s.workers;
  if (options.in_flight > 0) {
    in_flight_ = options.in_flight;
  } else {
    in_flight_ = workers > 0 ? 2 * workers : kFallbackInFlight;
  }
  description_ = (servers.empty() ? std::string("servers with no status yet")
                                  : plural(servers.size(), "server", "servers") + " (" +
                                        plural(workers, "worker", "workers") + ")") +
                 ", " + plural(in_flight_, "request", "requests") + " in flight, " +
                 where_text(options.connection, service_->domain());
}

RemoteBackend::~RemoteBackend() = default;

void RemoteBackend::run(const ExperimentPlan& plan, const std::vector<WorkUnit>& units,
                        const RunSink& done, std::stop_token stop) {
  const core::RStarBindings bindings = core::parse_bindings(plan.design.params);
  LoadOptions load;
  load.mode = LoadMode::closed;
  // The run's deadline, as the wire carries it: the request's planning timeout.
  load.planner.timeout_ms = plan.design.run_timeout_ms;
  load.reply_wait = std::chrono::milliseconds(plan.design.run_timeout_ms) + kReplyMargin;
  load.retry_refused = true;
  const auto map_wait = std::chrono::milliseconds(options_.connection.server_wait_ms);
  const PlannerOptions planner = load.planner;  // prepare's own copy: it runs beside run_load

  // Batch b + 1 is generated, published and confirmed while batch b plans, so at most two
  // batches (kRemoteMapsHeld maps) are held at once.
  constexpr std::size_t kBatch = kRemoteMapsHeld / 2;
  const auto prepare = [&](std::size_t first) {
    auto batch = std::make_unique<Batch>();
    const auto t0 = Clock::now();
    const std::size_t last = std::min(units.size(), first + kBatch);
    Workload& workload = batch->workload;
    for (std::size_t u = first; u < last; ++u) {
      const GridId& grid = plan.grids[units[u].grid];
      core::TestbedTask task = make_grid(grid, plan.design, options_.city_maps);
      const auto g = static_cast<std::uint32_t>(workload.grids.size());
      for (const std::uint32_t index : units[u].runs) {
        workload.problems.push_back(
            {g, task.start, task.goal, make_run_query(plan.runs[index], task, bindings)});
        batch->plan_index.push_back(index);
      }
      workload.grids.push_back({"experiment:" + grid.name(), std::move(task.grid), {}});
    }
    workload.description = "experiment grids " + std::to_string(first) + ".." +
                           std::to_string(last - 1) + " of " + std::to_string(units.size());
    const auto t1 = Clock::now();
    batch->generate_s = seconds(t1 - t0);
    batch->published.emplace(*service_, workload);
    try {
      prepare_grids(*service_, workload, /*map_ref=*/true, planner, map_wait);
    } catch (const std::runtime_error& e) {
      throw RemoteFailure(e.what(), kExitUnavailable);
    }
    batch->publish_s = seconds(Clock::now() - t1);
    return batch;
  };

  std::future<std::unique_ptr<Batch>> next;
  if (!units.empty()) next = std::async(std::launch::async, prepare, 0);
  for (std::size_t first = 0; first < units.size(); first += kBatch) {
    const std::unique_ptr<Batch> current = next.get();
    if (stop.stop_requested()) break;
    if (first + kBatch < units.size()) {
      next = std::async(std::launch::async, prepare, first + kBatch);
    }
    ++phases_.batches;
    phases_.generate_s += current->generate_s;
    phases_.publish_s += current->publish_s;
    const Workload& workload = current->workload;
    const std::vector<std::uint32_t>& plan_index = current->plan_index;
    const auto t2 = Clock::now();

    std::stop_source halt;
    const std::stop_callback forward(stop, [&halt] { halt.request_stop(); });
    std::optional<LoadSample> failure;
    const LoadObserver observe = [&](const LoadSample& s) {
      const std::optional<core::Status> status = client::to_core(s.status);
      if (!status) {
        // A refusal is retried by the engine; one handed back here was cut short by a stop.
        const bool refused =
            s.status == client::Status::busy || s.status == client::Status::shutting_down;
        if (refused && halt.stop_requested()) return;
        if (!failure) failure = s;
        halt.request_stop();
        return;
      }
      RunOutcome o;
      o.plan_index = plan_index.at(s.problem);
      o.status = *status;
      o.message = s.message;
      o.telemetry = s.telemetry;
      o.path_valid = s.path_valid;
      o.cpu_measured = false;
      o.server_id = s.server_id;
      o.queue_wait_us = s.queue_wait_us;
      done(std::move(o), s.query.start, s.query.goal);
    };
    load.concurrency = std::min(in_flight_, workload.problems.size());
    load.requests = workload.problems.size();
    const LoadRunInfo info = run_load(*service_, workload, load, observe, halt.get_token());
    retried_ += info.retried_requests;
    phases_.plan_s += seconds(Clock::now() - t2);
    if (failure) {
      client::Result r;
      r.status = failure->status;
      r.message = failure->message;
      r.server_id = failure->server_id;
      const std::string what =
          "run '" + plan.runs.at(plan_index.at(failure->problem)).key() + "': " + failure_text(r);
      const int code = exit_code_for(failure->status);
      throw RemoteFailure(
          code == kExitUnavailable ? what + " (the server went away or stopped answering)" : what,
          code);
    }
  }
}

}  // namespace rstar::cli
