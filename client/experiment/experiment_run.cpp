#include "experiment/experiment_run.hpp"

#include <sched.h>
#include <time.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <utility>

#include "common/context.hpp"
#include "common/record_convert.hpp"
#include "rstar/records/records.hpp"

namespace rstar::cli {
namespace {

using Clock = std::chrono::steady_clock;

class LocalPlanner final : public WorkerPlanner {
 public:
  core::PlanResult plan(const core::Grid& grid, std::string_view /*grid_id*/,
                        const core::Query& query, const core::Budget& budget) override {
    return engine_.plan(grid, query, budget);
  }

 private:
  core::Engine engine_;
};

std::int64_t thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

std::int64_t unix_now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

records::RunRecord to_record(const ExperimentPlan& plan, const PlannedRun& run, core::Cell start,
                             core::Cell goal, const RunOutcome& outcome) {
  records::RunRecord rec;
  records::RequestSummary& req = *rec.mutable_request();
  req.set_map_id(run.grid.name());
  req.set_start_x(start.x);
  req.set_start_y(start.y);
  req.set_goal_x(goal.x);
  req.set_goal_y(goal.y);
  req.set_algorithm(std::string(core::to_string(run.algorithm)));
  if (run.algorithm == core::Algorithm::rstar) {
    req.set_variant(std::string(core::to_string(run.variant)));
  }
  req.set_k(run.params.k);
  req.set_delta(run.params.delta);
  req.set_m(run.params.m);
  req.set_weight(run.weight);
  req.set_seed(run.seed);
  req.set_costs(core::CostModel::paper().name());
  req.set_diagonal_rule("no_corner_cutting");
  req.set_timeout_us(plan.design.run_timeout_ms * 1000);

  rec.set_status(std::string(core::to_string(outcome.status)));
  rec.set_message(outcome.message);
  fill_telemetry(*rec.mutable_telemetry(), outcome.telemetry, core::CostModel::paper());

  records::ExperimentRun& e = *rec.mutable_experiment();
  e.set_key(run.key());
  e.set_plan_index(run.index);
  e.set_series(std::string(series_info(run.series).name));
  e.set_value(run.value);
  e.set_grid_type(std::string(core::to_string(run.grid.type)));
  e.set_grid_index(run.grid.index);
  e.set_grid_seed(run.grid.seed());
  e.set_path_valid(outcome.path_valid);
  e.set_worker_cpu_us(outcome.cpu_measured ? outcome.cpu_us : 0);
  // A server id marks a remote run, whose worker CPU was not measured (from_record).
  rec.set_server_id(outcome.server_id);
  if (outcome.queue_wait_us) rec.set_queue_wait_us(*outcome.queue_wait_us);
  rec.set_finished_unix_us(unix_now_us());
  return rec;
}

RunOutcome from_record(const records::RunRecord& rec, std::uint32_t plan_index) {
  RunOutcome o;
  o.plan_index = plan_index;
  const auto status = core::parse_status(rec.status());
  if (!status) {
    throw InputError("record '" + rec.experiment().key() + "' has an unknown status '" +
                     rec.status() + "'");
  }
  o.status = *status;
  o.message = rec.message();
  o.telemetry = read_telemetry(rec.telemetry(), core::CostModel::paper());
  o.telemetry.rstar.weight = o.telemetry.weight;
  o.path_valid = rec.experiment().path_valid();
  o.cpu_us = rec.experiment().worker_cpu_us();
  o.server_id = rec.server_id();
  o.cpu_measured = o.server_id.empty();
  if (rec.has_queue_wait_us()) o.queue_wait_us = rec.queue_wait_us();
  return o;
}

std::unordered_map<std::string, std::uint32_t> index_by_key(const ExperimentPlan& plan) {
  std::unordered_map<std::string, std::uint32_t> keys;
  keys.reserve(plan.runs.size());
  for (const PlannedRun& run : plan.runs)
    keys.emplace(run.key(), run.index);
  return keys;
}

/// Checks the header and maps each record to its run. Records of runs the plan lacks mean the
/// file is someone else's: refused.
std::vector<std::optional<RunOutcome>> outcomes_of(const records::ReadResult& read,
                                                   const std::filesystem::path& file,
                                                   const ExperimentPlan& plan) {
  const records::FileHeader& h = read.header;
  if (h.kind() != "experiment") {
    throw InputError("'" + file.string() + "' holds " +
                     (h.kind().empty() ? std::string("unnamed") : h.kind()) +
                     " records, not an experiment's");
  }
  const auto it = h.attributes().find("plan");
  const std::string fingerprint = plan.design.fingerprint();
  if (it == h.attributes().end() || it->second != fingerprint) {
    throw InputError("'" + file.string() + "' was written for another design (" +
                     (it == h.attributes().end() ? std::string("none recorded") : it->second) +
                     "), this one is " + fingerprint +
                     ": run with the same options, or choose another --out");
  }
  const auto keys = index_by_key(plan);
  std::vector<std::optional<RunOutcome>> outcomes(plan.runs.size());
  for (const records::RunRecord& rec : read.records) {
    const auto found = keys.find(rec.experiment().key());
    if (found == keys.end()) {
      throw InputError("'" + file.string() + "' holds run '" + rec.experiment().key() +
                       "', which is not in this plan");
    }
    outcomes[found->second] = from_record(rec, found->second);
  }
  return outcomes;
}

std::string duration_text(double seconds) {
  std::ostringstream s;
  const auto total = static_cast<std::int64_t>(std::llround(std::max(0.0, seconds)));
  if (total >= 3600) s << total / 3600 << " h ";
  if (total >= 60) s << (total % 3600) / 60 << " min ";
  s << total % 60 << " s";
  return s.str();
}

/// The progress display and the load sampler; every call is made under the pool's mutex.
class Progress {
 public:
  Progress(std::ostream& err, ProgressMode mode, double line_interval_s, std::size_t total,
           std::size_t done_before)
      : err_(err),
        mode_(mode),
        line_interval_s_(line_interval_s),
        total_(total),
        done_before_(done_before),
        start_(Clock::now()),
        last_print_(start_),
        last_sample_(start_) {
    sample();
    load_.at_start = load_.count > 0 ? load_.mean : 0;
  }

  void tick(std::size_t run_now, std::size_t timeouts) {
    const Clock::time_point now = Clock::now();
    if (now - last_sample_ >= std::chrono::seconds(5)) {
      sample();
      last_sample_ = now;
    }
    const double since = std::chrono::duration<double>(now - last_print_).count();
    if (mode_ == ProgressMode::live && since >= 0.1) {
      err_ << "\r\x1b[K" << line(run_now, timeouts, now) << std::flush;
      last_print_ = now;
    } else if (mode_ == ProgressMode::lines && since >= line_interval_s_) {
      err_ << "experiment: " << line(run_now, timeouts, now) << '\n' << std::flush;
      last_print_ = now;
    }
  }

  LoadSamples finish(std::size_t run_now, std::size_t timeouts) {
    const Clock::time_point now = Clock::now();
    sample();
    if (!samples_.empty()) load_.at_end = samples_.back();
    if (mode_ == ProgressMode::live) {
      err_ << "\r\x1b[K" << line(run_now, timeouts, now) << '\n' << std::flush;
    } else if (mode_ == ProgressMode::lines) {
      err_ << "experiment: " << line(run_now, timeouts, now) << '\n' << std::flush;
    }
    return load_;
  }

 private:
  std::string line(std::size_t run_now, std::size_t timeouts, Clock::time_point now) const {
    const std::size_t done = done_before_ + run_now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(run_now) / elapsed : 0;
    const double fraction =
        total_ == 0 ? 1.0 : static_cast<double>(done) / static_cast<double>(total_);
    constexpr int kBar = 24;
    const auto filled = static_cast<int>(fraction * kBar);
    std::ostringstream s;
    s << '[' << std::string(filled, '#') << std::string(kBar - filled, '.') << "] " << done << '/'
      << total_ << " runs " << std::fixed << std::setprecision(1) << 100.0 * fraction << " %, "
      << rate << " runs/s, " << duration_text(elapsed) << " elapsed";
    if (rate > 0 && done < total_) {
      s << ", ETA " << duration_text(static_cast<double>(total_ - done) / rate);
    }
    s << ", " << timeouts << (timeouts == 1 ? " timeout" : " timeouts");
    return s.str();
  }

  void sample() {
    const auto load = read_load_average();
    if (!load) return;
    samples_.push_back((*load)[0]);
    load_.count = samples_.size();
    double sum = 0;
    for (const double v : samples_)
      sum += v;
    load_.mean = sum / static_cast<double>(samples_.size());
    load_.max = std::max(load_.max, (*load)[0]);
  }

  std::ostream& err_;
  ProgressMode mode_;
  double line_interval_s_;
  std::size_t total_;
  std::size_t done_before_;
  Clock::time_point start_;
  Clock::time_point last_print_;
  Clock::time_point last_sample_;
  std::vector<double> samples_;
  LoadSamples load_;
};

}  // namespace

WorkerPlannerFactory local_planners() {
  return [] { return std::make_unique<LocalPlanner>(); };
}

std::size_t usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return static_cast<std::size_t>(n);
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

std::optional<std::array<double, 3>> read_load_average() {
  std::ifstream in("/proc/loadavg");
  std::array<double, 3> load{};
  if (!(in >> load[0] >> load[1] >> load[2])) return std::nullopt;
  return load;
}

core::TestbedTask make_grid(const GridId& grid, const ExperimentDesign& design,
                            const std::filesystem::path& city_maps) {
  core::TestbedOptions options;
  options.size = grid.size != 0 ? grid.size : design.grid_size;
  options.min_blocked = 0.30;
  options.city_maps = city_maps;
  return core::generate_testbed(grid.type, grid.seed(), options);
}

core::Query make_run_query(const PlannedRun& run, const core::TestbedTask& task,
                           const core::RStarBindings& bindings) {
  core::Query q;
  q.start = task.start;
  q.goal = task.goal;
  q.algorithm = run.algorithm;
  q.costs = core::CostModel::paper();
  q.diagonal = core::DiagonalRule::no_corner_cutting;
  q.weight = run.weight;
  q.rstar = run.params;
  q.variant = run.variant;
  q.seed = run.algorithm == core::Algorithm::rstar ? run.seed : 1;
  if (run.algorithm == core::Algorithm::rstar && bindings != core::kPaperBindings) {
    const core::BoundRequest bound = core::bind_rstar_params(
        q.rstar, q.weight, q.costs.dist(q.start, q.goal), q.costs, bindings);
    q.rstar = bound.params;
    q.weight = bound.weight;
  }
  return q;
}

std::vector<std::optional<RunOutcome>> read_outcomes(const std::filesystem::path& records_file,
                                                     const ExperimentPlan& plan,
                                                     std::string* problem) {
  records::ReadResult read;
  try {
    read = records::read_records(records_file);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  if (problem != nullptr) *problem = read.problem;
  return outcomes_of(read, records_file, plan);
}

ExecutionResult execute_plan(const ExperimentPlan& plan, const ExecutionOptions& options,
                             std::ostream& err) {
  const Clock::time_point t0 = Clock::now();
  ExecutionResult result;
  result.outcomes.resize(plan.runs.size());

  std::optional<records::RecordWriter> writer;
  const bool exists = std::filesystem::exists(options.records_file);
  if (exists && !options.resume) {
    throw InputError("'" + options.records_file.string() +
                     "' exists: add --resume to continue that experiment, or choose another --out");
  }
  if (exists) {
    records::ReadResult read;
    try {
      read = records::read_records(options.records_file);
    } catch (const std::runtime_error& e) {
      throw InputError(std::string(e.what()) + " (remove it to start afresh)");
    }
    result.outcomes = outcomes_of(read, options.records_file, plan);
    for (const auto& o : result.outcomes)
      result.from_records += o.has_value() ? 1 : 0;
    result.records_problem = read.problem;
    writer.emplace(records::RecordWriter::append(options.records_file, read.valid_bytes));
  } else {
    records::FileHeader header =
        records::make_header("experiment", options.tool_version, options.description);
    (*header.mutable_attributes())["plan"] = plan.design.fingerprint();
    (*header.mutable_attributes())["runs"] = std::to_string(plan.runs.size());
    writer.emplace(records::RecordWriter::create(options.records_file, header));
  }

  // Work units: one grid with its pending runs (a grid's runs are contiguous in the plan).
  std::vector<WorkUnit> units;
  {
    std::size_t grid = 0;
    std::size_t r = 0;
    for (; grid < plan.grids.size(); ++grid) {
      WorkUnit unit{grid, {}};
      for (; r < plan.runs.size() && plan.runs[r].grid == plan.grids[grid]; ++r) {
        if (!result.outcomes[r]) unit.runs.push_back(static_cast<std::uint32_t>(r));
      }
      if (!unit.runs.empty()) units.push_back(std::move(unit));
    }
  }

  const std::size_t workers =
      options.backend != nullptr
          ? options.backend->parallelism()
          : std::max<std::size_t>(1, std::min(options.workers, units.size()));
  result.workers = units.empty() ? 0 : workers;
  std::mutex mu;
  Progress progress(err, options.progress, options.line_interval_s, plan.runs.size(),
                    result.from_records);
  std::size_t timeouts = 0;
  std::atomic<std::size_t> next_unit{0};
  std::stop_source failed;
  std::exception_ptr first_error;
  const auto timeout = std::chrono::milliseconds(plan.design.run_timeout_ms);
  const core::RStarBindings bindings = core::parse_bindings(plan.design.params);

  auto stopping = [&] { return options.stop.stop_requested() || failed.stop_requested(); };
  auto work = [&] {
    try {
      const std::unique_ptr<WorkerPlanner> planner = options.planners();
      bool warm = false;
      while (!stopping()) {
        const std::size_t u = next_unit.fetch_add(1);
        if (u >= units.size()) break;
        const GridId& grid = plan.grids[units[u].grid];
        const core::TestbedTask task = make_grid(grid, plan.design, options.city_maps);
        const std::string grid_id = grid.name();
        // Untimed warm-up: the first plan call of a worker grows its workspaces, which the core
        // leaves out of telemetry.time_us but not out of the thread's CPU time. One expansion
        // each is enough.
        if (!warm) {
          core::Budget one;
          one.max_expansions = 1;
          for (const core::Algorithm algorithm : {core::Algorithm::astar, core::Algorithm::rstar}) {
            PlannedRun probe;
            probe.grid = grid;
            probe.algorithm = algorithm;
            (void)planner->plan(task.grid, grid_id, make_run_query(probe, task), one);
          }
          warm = true;
        }
        for (const std::uint32_t index : units[u].runs) {
          if (stopping()) break;
          const PlannedRun& run = plan.runs[index];
          if (options.before_run) options.before_run(run);
          const core::Query query = make_run_query(run, task, bindings);
          const std::int64_t cpu0 = thread_cpu_us();
          const core::PlanResult answer =
              planner->plan(task.grid, grid_id, query, core::Budget::with_timeout(timeout));
          const std::int64_t cpu = thread_cpu_us() - cpu0;
          RunOutcome outcome;
          outcome.plan_index = index;
          outcome.status = answer.status;
          outcome.message = answer.message;
          outcome.telemetry = answer.telemetry;
          outcome.cpu_us = cpu;
          outcome.path_valid =
              answer.status == core::Status::ok &&
              core::check_path(task.grid, answer.path, task.start, task.goal, query.diagonal)
                  .empty();
          const records::RunRecord record = to_record(plan, run, task.start, task.goal, outcome);
          const std::lock_guard lock(mu);
          writer->write(record);
          if (outcome.status == core::Status::timeout) ++timeouts;
          result.outcomes[index] = std::move(outcome);
          ++result.run_now;
          progress.tick(result.run_now, timeouts);
        }
      }
    } catch (...) {
      const std::lock_guard lock(mu);
      if (!first_error) first_error = std::current_exception();
      failed.request_stop();
    }
  };
  // A backend's runs are recorded as the pool's are: one record each, flushed at once.
  const RunSink record_run = [&](RunOutcome&& outcome, core::Cell start, core::Cell goal) {
    const PlannedRun& run = plan.runs.at(outcome.plan_index);
    const records::RunRecord record = to_record(plan, run, start, goal, outcome);
    const std::lock_guard lock(mu);
    if (result.outcomes[run.index]) return;  // a run is recorded once
    writer->write(record);
    if (outcome.status == core::Status::timeout) ++timeouts;
    result.outcomes[run.index] = std::move(outcome);
    ++result.run_now;
    progress.tick(result.run_now, timeouts);
  };
  if (options.backend != nullptr) {
    if (!units.empty()) {
      try {
        options.backend->run(plan, units, record_run, options.stop);
      } catch (...) {
        first_error = std::current_exception();
      }
    }
  } else {
    std::vector<std::jthread> pool;
    pool.reserve(workers);
    for (std::size_t i = 0; i < workers && !units.empty(); ++i)
      pool.emplace_back(work);
  }
  result.load = progress.finish(result.run_now, timeouts);
  if (first_error) std::rethrow_exception(first_error);
  for (const auto& o : result.outcomes) {
    if (!o) {
      result.interrupted = true;
      break;
    }
  }
  result.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace rstar::cli
