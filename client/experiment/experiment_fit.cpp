#include "experiment/experiment_fit.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <mutex>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "common/context.hpp"
#include "common/report.hpp"
#include "experiment/experiment_plots.hpp"
#include "experiment/experiment_run.hpp"
#include "rstar/core/map_io.hpp"
#include "rstar/core/rng.hpp"

namespace rstar::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// Moving AI scenarios shorter than this (cells) are left out: their Δ would be under 5 cells.
constexpr double kMinScenLength = 50;
/// A configuration counts as failing when any of its runs does not find a path.
constexpr double kFailed = std::numeric_limits<double>::infinity();
/// The fit calls a tuned set better than the paper's only when it lowers the objective on the
/// test grids by at least this fraction.
constexpr double kClearMargin = 0.10;

enum class FitSet : std::uint8_t { train, test, movingai };
const char* set_name(FitSet s) {
  return s == FitSet::train ? "train" : s == FitSet::test ? "test" : "movingai";
}

/// One query of the fit.
struct FitQuery {
  FitSet set = FitSet::train;
  std::string group;   ///< grid type, or the Moving AI folder
  std::string name;    ///< "rect/1003@101", or "street/Berlin_0_512#17"
  double dist = 0;     ///< nominal query distance in the paper's units (maps: octile × 10)
  double optimal = 0;  ///< optimal length in cells (generated grids: A*'s, filled after the run)
};

/// One unit of work: a grid and its queries, each run with every listed configuration.
struct FitJob {
  FitSet set = FitSet::train;
  core::TestbedType type = core::TestbedType::rect;
  std::int32_t index = 0;
  std::int32_t size = 0;
  fs::path map;                                 ///< Moving AI map, else a generated grid
  std::vector<core::ScenarioProblem> problems;  ///< Moving AI only
  std::vector<std::size_t> queries;             ///< query ids, one per problem (or one)
  std::vector<std::size_t> configs;             ///< config ids; 0 = A*
};

struct FitRun {
  std::size_t query = 0;
  std::size_t config = 0;
  bool ok = false;
  double expansions = 0;  ///< R*: Γ's and the local searches'
  double cells = 0;
  double length = 0;
  double time_ms = 0;  ///< telemetry (steady clock)
  double cpu_ms = 0;   ///< worker thread CPU
  core::ResolvedRStarParams params;
};

/// Scores of one configuration over a set of queries.
struct Score {
  std::size_t runs = 0;
  std::size_t failed = 0;
  double geo_expansions = 0;
  double geo_ratio = 0;
  double objective = kFailed;  ///< geo_expansions × geo_ratio; kFailed with any failure
  double mean_ratio = 0;
  double max_ratio = 0;
  double geo_cells = 0;
  double geo_cpu_ms = 0;
  double median_cpu_ms = 0;
  double mean_wall_ms = 0;
};

std::int64_t thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

double geo_mean(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (const double x : v)
    s += std::log(std::max(x, 1e-9));
  return std::exp(s / static_cast<double>(v.size()));
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

std::string bindings_text(const core::RStarBindings& b) {
  return "a = " + format_number(b.a) + ", b = " + std::to_string(b.b) +
         ", c = " + format_number(b.c) + ", d = " + format_number(b.d) +
         ", w = " + format_number(b.w);
}

std::string formula_text(const core::RStarBindings& b) {
  return "Δ = dist/" + format_number(b.a) + ", K = max(" + std::to_string(b.b) + ", Δ/" +
         format_number(b.c) + "), m = Δ/" + format_number(b.d) + ", w = " + format_number(b.w);
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

/// A relative change as "+3.5" or "-10.5" (per cent, one decimal).
std::string signed_pct(double change) {
  return (change >= 0 ? "+" : "") + fixed(100 * change, 1);
}

/// Three significant digits, no exponent for the figures these tables hold.
std::string sig3(double v) {
  if (std::isinf(v)) return "failed";
  if (v == 0) return "0";
  const double mag = std::floor(std::log10(std::fabs(v)));
  const int digits = std::max(0, 2 - static_cast<int>(mag));
  return fixed(v, digits);
}

std::string list_text(const std::vector<double>& v) {
  std::string s;
  for (const double x : v)
    s += (s.empty() ? "" : ", ") + format_number(x);
  return "{" + s + "}";
}

std::string list_text(const std::vector<std::int32_t>& v) {
  std::string s;
  for (const std::int32_t x : v)
    s += (s.empty() ? "" : ", ") + std::to_string(x);
  return "{" + s + "}";
}

std::string local_time_text() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::ostringstream s;
  s << std::put_time(&tm, "%Y-%m-%d %H:%M UTC");
  return s.str();
}

/// Everything the fit ran, indexed for scoring.
struct FitData {
  std::vector<FitQuery> queries;
  /// configs[0] is A*; configs[i] for i ≥ 1 is space[i − 1], then the extra sets (none so far).
  std::vector<core::RStarBindings> configs;
  std::vector<FitRun> runs;
  std::unordered_map<std::uint64_t, std::size_t> by_key;

  std::uint64_t key(std::size_t config, std::size_t query) const {
    return static_cast<std::uint64_t>(config) * (queries.size() + 1) + query;
  }
  const FitRun* find(std::size_t config, std::size_t query) const {
    const auto it = by_key.find(key(config, query));
    return it == by_key.end() ? nullptr : &runs[it->second];
  }
  void index() {
    by_key.clear();
    for (std::size_t i = 0; i < runs.size(); ++i)
      by_key[key(runs[i].config, runs[i].query)] = i;
  }
};

Score score(const FitData& data, std::size_t config,
            const std::function<bool(const FitQuery&)>& in) {
  Score s;
  std::vector<double> e, r, cells, cpu, wall;
  for (std::size_t q = 0; q < data.queries.size(); ++q) {
    const FitQuery& query = data.queries[q];
    if (!in(query)) continue;
    const FitRun* run = data.find(config, q);
    if (run == nullptr) continue;
    ++s.runs;
    if (!run->ok || query.optimal <= 0) {
      ++s.failed;
      continue;
    }
    const double ratio = run->length / query.optimal;
    e.push_back(std::max(1.0, run->expansions));
    r.push_back(ratio);
    cells.push_back(std::max(1.0, run->cells));
    cpu.push_back(std::max(1e-3, run->cpu_ms));
    wall.push_back(run->time_ms);
    s.max_ratio = std::max(s.max_ratio, ratio);
  }
  if (e.empty()) return s;
  s.geo_expansions = geo_mean(e);
  s.geo_ratio = geo_mean(r);
  s.objective = s.failed > 0 ? kFailed : s.geo_expansions * s.geo_ratio;
  s.mean_ratio = std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(r.size());
  s.geo_cells = geo_mean(cells);
  s.geo_cpu_ms = geo_mean(cpu);
  s.median_cpu_ms = median_of(cpu);
  s.mean_wall_ms =
      std::accumulate(wall.begin(), wall.end(), 0.0) / static_cast<double>(wall.size());
  return s;
}

/// Indices of the configurations no other one beats on both expansions and length (ties kept
/// once), by increasing expansions.
std::vector<std::size_t> pareto_front(const std::vector<Score>& scores,
                                      const std::vector<std::size_t>& candidates) {
  std::vector<std::size_t> sorted;
  for (const std::size_t c : candidates) {
    if (scores[c].failed == 0 && scores[c].runs > 0) sorted.push_back(c);
  }
  std::sort(sorted.begin(), sorted.end(), [&](std::size_t x, std::size_t y) {
    if (scores[x].geo_expansions != scores[y].geo_expansions)
      return scores[x].geo_expansions < scores[y].geo_expansions;
    if (scores[x].geo_ratio != scores[y].geo_ratio)
      return scores[x].geo_ratio < scores[y].geo_ratio;
    return x < y;
  });
  std::vector<std::size_t> front;
  double best_ratio = std::numeric_limits<double>::infinity();
  for (const std::size_t c : sorted) {
    if (scores[c].geo_ratio < best_ratio) {
      front.push_back(c);
      best_ratio = scores[c].geo_ratio;
    }
  }
  return front;
}

/// Moving AI maps with scenarios under `root` (one folder level), sorted by path.
std::vector<fs::path> movingai_maps(const fs::path& root) {
  std::vector<fs::path> maps;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() == ".map" && fs::exists(it->path().string() + ".scen")) {
      maps.push_back(it->path());
    }
  }
  std::sort(maps.begin(), maps.end());
  return maps;
}

/// `count` scenarios evenly spaced over the file's lines of optimal length ≥ kMinScenLength.
std::vector<core::ScenarioProblem> pick_scenarios(const fs::path& map, std::int32_t count) {
  std::vector<core::ScenarioProblem> all = core::read_movingai_scen(map.string() + ".scen");
  std::erase_if(all,
                [](const core::ScenarioProblem& p) { return p.optimal_length < kMinScenLength; });
  std::vector<core::ScenarioProblem> out;
  const auto n = static_cast<std::size_t>(count);
  for (std::size_t i = 0; i < n && i < all.size(); ++i)
    out.push_back(all[i * all.size() / std::min(n, all.size())]);
  return out;
}

std::int32_t side_for(double dist) {
  return static_cast<std::int32_t>(dist / 10) + 1;
}

/// Runs every job on `workers` threads, each with its own core::Engine.
std::vector<FitRun> execute(std::vector<FitJob>& jobs, FitData& data, const FitDesign& design,
                            const fs::path& city_maps, std::size_t workers, bool progress,
                            std::ostream& err) {
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex mutex;
  std::vector<FitRun> runs;
  std::string failure;
  auto worker = [&] {
    core::Engine engine;
    std::vector<FitRun> mine;
    try {
      for (std::size_t j = next++; j < jobs.size(); j = next++) {
        FitJob& job = jobs[j];
        core::Grid grid;
        std::vector<std::pair<core::Cell, core::Cell>> ends;
        core::CostModel costs = core::CostModel::paper();
        if (job.map.empty()) {
          core::TestbedOptions options;
          options.size = job.size;
          options.city_maps = city_maps;
          core::TestbedTask task =
              core::generate_testbed(job.type, static_cast<std::uint64_t>(job.index) + 1, options);
          grid = std::move(task.grid);
          ends.emplace_back(task.start, task.goal);
        } else {
          grid = core::read_movingai_map(job.map);
          costs = core::CostModel::octile();  // the scenarios' optimal lengths are octile
          for (const core::ScenarioProblem& p : job.problems)
            ends.emplace_back(p.start, p.goal);
        }
        for (std::size_t i = 0; i < ends.size(); ++i) {
          for (const std::size_t config : job.configs) {
            core::Query query;
            query.start = ends[i].first;
            query.goal = ends[i].second;
            query.costs = costs;
            query.diagonal = core::DiagonalRule::no_corner_cutting;
            query.seed = design.seed;
            if (config == 0) {
              query.algorithm = core::Algorithm::astar;
            } else {
              query.algorithm = core::Algorithm::rstar;
              query.variant = design.variant;
              const core::BoundRequest bound = core::bind_rstar_params(
                  {}, 0, costs.dist(query.start, query.goal), costs, data.configs[config]);
              query.rstar = bound.params;
              query.weight = bound.weight;
            }
            const std::int64_t cpu0 = thread_cpu_us();
            const core::PlanResult r = engine.plan(
                grid, query,
                core::Budget::with_timeout(std::chrono::milliseconds(design.run_timeout_ms)));
            const std::int64_t cpu = thread_cpu_us() - cpu0;
            FitRun run;
            run.query = job.queries[i];
            run.config = config;
            run.ok = r.status == core::Status::ok;
            if (run.ok) {
              const std::string bad =
                  core::check_path(grid, r.path, query.start, query.goal, query.diagonal);
              if (!bad.empty())
                throw std::logic_error("invalid path on " + data.queries[run.query].name + ": " +
                                       bad);
            }
            run.expansions =
                static_cast<double>(r.telemetry.expansions + r.telemetry.local_expansions);
            run.cells = static_cast<double>(r.telemetry.cells);
            run.length = r.telemetry.length;
            run.time_ms = static_cast<double>(r.telemetry.time_us) / 1000.0;
            run.cpu_ms = static_cast<double>(cpu) / 1000.0;
            run.params = r.telemetry.rstar;
            mine.push_back(run);
          }
        }
        const std::size_t finished = ++done;
        if (progress && (finished % 25 == 0 || finished == jobs.size())) {
          const std::lock_guard lock(mutex);
          err << "fit: " << finished << "/" << jobs.size() << " grids\n";
        }
      }
    } catch (const std::exception& e) {
      const std::lock_guard lock(mutex);
      failure = e.what();
      next = jobs.size();
    }
    const std::lock_guard lock(mutex);
    runs.insert(runs.end(), mine.begin(), mine.end());
  };
  std::vector<std::jthread> pool;
  for (std::size_t w = 0; w < std::max<std::size_t>(1, workers); ++w)
    pool.emplace_back(worker);
  pool.clear();
  if (!failure.empty()) throw std::runtime_error(failure);
  return runs;
}

/// Fills each generated query's optimal length from A*'s run.
void fill_optimal(FitData& data) {
  for (std::size_t q = 0; q < data.queries.size(); ++q) {
    if (data.queries[q].set == FitSet::movingai) continue;
    const FitRun* astar = data.find(0, q);
    if (astar != nullptr && astar->ok) data.queries[q].optimal = astar->length;
  }
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out.flush()) throw InputError("cannot write '" + file.string() + "'");
}

struct Named {
  std::string label;
  std::size_t config;
};

/// A table row of a scored configuration.
std::string score_row(const std::string& label, const Score& s, double paper_objective) {
  std::ostringstream r;
  r << "| " << label << " | " << s.runs << " (" << s.failed << ") | " << sig3(s.geo_expansions)
    << " | " << fixed(s.geo_ratio, 3) << " (" << fixed(s.max_ratio, 2) << ") | "
    << sig3(s.objective) << " | "
    << (paper_objective > 0 && std::isfinite(s.objective) ? fixed(s.objective / paper_objective, 3)
                                                          : std::string("–"))
    << " | " << sig3(s.geo_cells) << " | " << sig3(s.median_cpu_ms) << " | " << sig3(s.mean_wall_ms)
    << " |\n";
  return r.str();
}

constexpr const char* kScoreHeader =
    "| | runs (failed) | expansions, geo. mean | length / optimal, geo. mean (max) | objective J | "
    "J / paper's | cells (Γ), geo. mean | worker CPU ms, median | wall ms, mean |\n"
    "|---|---|---|---|---|---|---|---|---|\n";

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const auto n = static_cast<double>(x.size());
  if (x.size() < 3) return 0;
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n;
  const double my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0;
}

}  // namespace

std::vector<core::RStarBindings> expand_space(const FitSpace& space) {
  std::vector<core::RStarBindings> out;
  out.reserve(space.size());
  for (const double a : space.a)
    for (const std::int32_t b : space.b)
      for (const double c : space.c)
        for (const double d : space.d)
          for (const double w : space.w)
            out.push_back({a, b, c, d, w});
  return out;
}

FitSplit split_grids(std::int32_t train, std::int32_t test, std::uint64_t seed) {
  if (train < 1 || test < 1) throw std::invalid_argument("the fit needs training and test grids");
  std::vector<std::int32_t> pool(static_cast<std::size_t>(train + test));
  std::iota(pool.begin(), pool.end(), kFitFirstIndex);
  core::Rng rng(seed);
  for (std::size_t i = pool.size() - 1; i > 0; --i) {  // Fisher–Yates with the portable Rng
    std::swap(pool[i], pool[rng.below(static_cast<std::uint32_t>(i + 1))]);
  }
  FitSplit split;
  split.train.assign(pool.begin(), pool.begin() + train);
  split.test.assign(pool.begin() + train, pool.end());
  std::sort(split.train.begin(), split.train.end());
  std::sort(split.test.begin(), split.test.end());
  return split;
}

FitDesign full_fit_design() {
  FitDesign d;
  d.space.a = {4, 6, 8, 10, 13, 16, 20};
  d.space.b = {5, 10, 15, 25};
  d.space.c = {10, 20, 40};
  d.space.d = {2, 3.5, 5, 7, 10};
  d.space.w = {1.5, 2, 3, 5};
  d.train_dists = {1000, 2500, 5000, 8000};
  d.test_dists = {500, 1000, 2000, 3000, 5000, 7500, 10000};
  d.train_grids = 15;
  d.test_grids = 15;
  d.scen_per_map = 100;
  return d;
}

FitDesign quick_fit_design() {
  FitDesign d;
  d.space.a = {10, 20};
  d.space.b = {10};
  d.space.c = {20};
  d.space.d = {5, 10};
  d.space.w = {2, 3};
  d.train_dists = {600};
  d.test_dists = {500, 1000};
  d.train_grids = 1;
  d.test_grids = 1;
  d.scen_per_map = 2;
  return d;
}

int run_fit(const FitCommand& command, Context& context, FitOutcome* outcome) {
  FitDesign design = command.quick ? quick_fit_design() : full_fit_design();
  design.seed = command.seed;
  const std::vector<core::RStarBindings> space = expand_space(design.space);
  if (std::find(space.begin(), space.end(), core::kPaperBindings) == space.end()) {
    throw std::logic_error("the fit's space must hold the paper's bindings");
  }
  const fs::path out = command.out;
  std::error_code ec;
  fs::create_directories(out / "plots" / "data", ec);
  if (ec) throw InputError("cannot create '" + out.string() + "': " + ec.message());
  const std::vector<fs::path> maps = movingai_maps(command.movingai);
  if (maps.empty()) {
    throw InputError("--movingai '" + command.movingai +
                     "' holds no Moving AI maps with scenarios (NAME.map + NAME.map.scen)");
  }

  FitData data;
  data.configs.push_back({});  // A*
  data.configs.insert(data.configs.end(), space.begin(), space.end());
  const std::size_t paper_id =
      1 + static_cast<std::size_t>(std::distance(
              space.begin(), std::find(space.begin(), space.end(), core::kPaperBindings)));
  std::vector<std::size_t> all_configs(data.configs.size());
  std::iota(all_configs.begin(), all_configs.end(), std::size_t{0});

  const FitSplit split = split_grids(design.train_grids, design.test_grids, design.seed);
  auto add_generated = [&](FitSet set, const std::vector<double>& dists,
                           const std::vector<std::int32_t>& indices, std::vector<FitJob>& jobs,
                           const std::vector<std::size_t>& configs) {
    for (const core::TestbedType type : design.types) {
      for (const double dist : dists) {
        for (const std::int32_t index : indices) {
          FitJob job;
          job.set = set;
          job.type = type;
          job.index = index;
          job.size = side_for(dist);
          job.configs = configs;
          FitQuery q;
          q.set = set;
          q.group = std::string(core::to_string(type));
          q.name = q.group + "/" + std::to_string(index) + "@" + std::to_string(job.size);
          q.dist = dist;
          job.queries.push_back(data.queries.size());
          data.queries.push_back(q);
          jobs.push_back(std::move(job));
        }
      }
    }
  };

  const Clock::time_point t0 = Clock::now();
  const std::string started_at = local_time_text();
  const std::size_t workers = command.jobs == 0 ? usable_cores() : command.jobs;
  const bool progress = !command.quiet;
  const std::optional<std::array<double, 3>> load0 = read_load_average();

  // Phase 1: every configuration on the training grids.
  std::vector<FitJob> train_jobs;
  add_generated(FitSet::train, design.train_dists, split.train, train_jobs, all_configs);
  context.log.info("fit: {} configurations on {} training grids", space.size(), train_jobs.size());
  data.runs = execute(train_jobs, data, design, command.city_maps, workers, progress, context.err);
  data.index();
  fill_optimal(data);
  const double train_seconds = std::chrono::duration<double>(Clock::now() - t0).count();

  auto is_train = [](const FitQuery& q) { return q.set == FitSet::train; };
  std::vector<Score> train_scores(data.configs.size());
  for (const std::size_t c : all_configs)
    train_scores[c] = score(data, c, is_train);
  std::vector<std::size_t> ranked(all_configs.begin() + 1, all_configs.end());
  std::stable_sort(ranked.begin(), ranked.end(), [&](std::size_t x, std::size_t y) {
    return train_scores[x].objective < train_scores[y].objective;
  });
  const std::size_t best_id = ranked.front();
  const std::vector<std::size_t> front = pareto_front(train_scores, ranked);

  // Phase 2: A*, the paper's bindings, the best and the front on the test grids; A*, the paper's
  // and the best on the Moving AI maps.
  std::vector<std::size_t> test_configs = {0, paper_id, best_id};
  for (const std::size_t c : front) {
    if (std::find(test_configs.begin(), test_configs.end(), c) == test_configs.end())
      test_configs.push_back(c);
  }
  std::vector<FitJob> test_jobs;
  add_generated(FitSet::test, design.test_dists, split.test, test_jobs, test_configs);
  std::vector<std::size_t> scen_counts;
  for (const fs::path& map : maps) {
    FitJob job;
    job.set = FitSet::movingai;
    job.map = map;
    try {
      job.problems = pick_scenarios(map, design.scen_per_map);
    } catch (const core::MapFormatError& e) {
      throw InputError(e.what());
    }
    job.configs = {0, paper_id, best_id};
    const std::string folder = map.parent_path().filename().string();
    for (std::size_t i = 0; i < job.problems.size(); ++i) {
      const core::ScenarioProblem& p = job.problems[i];
      FitQuery q;
      q.set = FitSet::movingai;
      q.group = folder;
      q.name = folder + "/" + map.stem().string() + "#" + std::to_string(i);
      q.dist = static_cast<double>(core::CostModel::paper().dist(p.start, p.goal));
      q.optimal = p.optimal_length;
      job.queries.push_back(data.queries.size());
      data.queries.push_back(q);
    }
    test_jobs.push_back(std::move(job));
  }
  std::vector<FitRun> more =
      execute(test_jobs, data, design, command.city_maps, workers, progress, context.err);
  data.runs.insert(data.runs.end(), more.begin(), more.end());
  data.index();
  fill_optimal(data);
  const double wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::optional<std::array<double, 3>> load1 = read_load_average();

  auto is_test = [](const FitQuery& q) { return q.set == FitSet::test; };
  auto is_map = [](const FitQuery& q) { return q.set == FitSet::movingai; };
  const Score paper_test = score(data, paper_id, is_test);
  const Score best_test = score(data, best_id, is_test);
  const double test_gain =
      std::isfinite(best_test.objective) ? 1.0 - best_test.objective / paper_test.objective : 0;
  const bool clear = test_gain >= kClearMargin;

  // ---- configs.csv and runs.csv
  {
    std::ostringstream csv;
    csv << "config,a,b,c,d,w,train_runs,train_failed,train_geo_expansions,train_geo_ratio,"
           "train_objective,train_geo_cells,train_geo_cpu_ms,on_front,test_objective\n";
    for (const std::size_t c : all_configs) {
      const core::RStarBindings& b = data.configs[c];
      const Score& s = train_scores[c];
      const bool on_front = std::find(front.begin(), front.end(), c) != front.end();
      const bool tested =
          std::find(test_configs.begin(), test_configs.end(), c) != test_configs.end();
      csv << (c == 0 ? std::string("astar") : std::to_string(c)) << ',' << format_number(b.a) << ','
          << b.b << ',' << format_number(b.c) << ',' << format_number(b.d) << ','
          << format_number(b.w) << ',' << s.runs << ',' << s.failed << ',' << std::setprecision(8)
          << s.geo_expansions << ',' << s.geo_ratio << ','
          << (std::isfinite(s.objective) ? std::to_string(s.objective) : "inf") << ','
          << s.geo_cells << ',' << s.geo_cpu_ms << ',' << (on_front ? 1 : 0) << ',';
      if (tested) {
        const double o = score(data, c, is_test).objective;
        csv << (std::isfinite(o) ? std::to_string(o) : "inf");
      }
      csv << '\n';
    }
    write_text(out / "configs.csv", csv.str());
    std::ostringstream runs;
    runs << std::setprecision(10);
    runs << "set,group,query,dist,optimal,config,ok,expansions,cells,length,time_ms,cpu_ms,K,"
            "delta,m,w\n";
    for (const FitRun& r : data.runs) {
      const FitQuery& q = data.queries[r.query];
      runs << set_name(q.set) << ',' << q.group << ',' << q.name << ',' << q.dist << ','
           << q.optimal << ',' << (r.config == 0 ? std::string("astar") : std::to_string(r.config))
           << ',' << (r.ok ? 1 : 0) << ',' << r.expansions << ',' << r.cells << ',' << r.length
           << ',' << r.time_ms << ',' << r.cpu_ms << ',' << r.params.k << ',' << r.params.delta
           << ',' << r.params.m << ',' << r.params.weight << '\n';
    }
    write_text(out / "runs.csv", runs.str());
  }

  // ---- plots: the Pareto front (training and test) and the distance series
  const fs::path plots = out / "plots";
  {
    std::ostringstream train_dat, front_dat, marks_dat, test_dat;
    train_dat << "# every configuration on the training grids: geo. mean expansions, cells, "
                 "worker CPU ms, length/optimal\n";
    for (const std::size_t c : ranked) {
      const Score& s = train_scores[c];
      if (s.failed > 0) continue;
      train_dat << s.geo_expansions << ' ' << s.geo_cells << ' ' << s.geo_cpu_ms << ' '
                << s.geo_ratio << '\n';
    }
    for (const std::size_t c : front) {
      const Score& s = train_scores[c];
      front_dat << s.geo_expansions << ' ' << s.geo_cells << ' ' << s.geo_cpu_ms << ' '
                << s.geo_ratio << '\n';
    }
    for (const auto& [label, c] :
         std::vector<Named>{{"A*", 0}, {"paper", paper_id}, {"tuned", best_id}}) {
      const Score& s = train_scores[c];
      marks_dat << s.geo_expansions << ' ' << s.geo_cells << ' ' << s.geo_cpu_ms << ' '
                << s.geo_ratio << " \"" << label << "\"\n";
    }
    test_dat << "# A*, paper, tuned, then the training front, on the test grids\n";
    for (const std::size_t c : test_configs) {
      const Score s = score(data, c, is_test);
      if (s.failed > 0) continue;
      test_dat << s.geo_expansions << ' ' << s.geo_cells << ' ' << s.geo_cpu_ms << ' '
               << s.geo_ratio << " \""
               << (c == 0          ? "A*"
                   : c == paper_id ? "paper"
                   : c == best_id  ? "tuned"
                                   : "front")
               << "\"\n";
    }
    write_text(plots / "data" / "train.dat", train_dat.str());
    write_text(plots / "data" / "front.dat", front_dat.str());
    write_text(plots / "data" / "marks.dat", marks_dat.str());
    write_text(plots / "data" / "test.dat", test_dat.str());

    std::ostringstream dist_dat;
    dist_dat << "# dist, then A*, paper, tuned: geo. mean expansions, length/optimal, median "
                "worker CPU ms (test grids)\n";
    for (const double dist : design.test_dists) {
      dist_dat << dist;
      for (const std::size_t c : {std::size_t{0}, paper_id, best_id}) {
        const Score s =
            score(data, c, [&](const FitQuery& q) { return is_test(q) && q.dist == dist; });
        dist_dat << ' ' << s.geo_expansions << ' ' << s.geo_ratio << ' ' << s.median_cpu_ms;
      }
      dist_dat << '\n';
    }
    write_text(plots / "data" / "dist.dat", dist_dat.str());

    std::ostringstream gp;
    gp << "# Generated by rstar-client experiment fit. Run from this folder: gnuplot plots.gp\n"
          "set encoding utf8\n";
    const char* xs[] = {"expansions (local searches included), geometric mean",
                        "cells (R*: states of Γ; A*: generated), geometric mean",
                        "worker CPU ms, geometric mean"};
    auto pareto = [&](const char* title) {
      std::ostringstream g;
      g << "set multiplot layout 1,3 title '" << title
        << "' noenhanced\n"
           "set logscale x\nunset logscale y\nset ylabel 'length / optimal, geometric mean'\n"
           "set key top right noenhanced\nset grid\n";
      for (int p = 0; p < 3; ++p) {
        g << "set xlabel '" << xs[p] << "'\n";
        g << "plot 'data/train.dat' using " << p + 1
          << ":4 with points pt 7 ps 0.35 lc rgb '#b0b0b0' "
             "title 'training: every configuration', 'data/front.dat' using "
          << p + 1 << ":4 with " << (p == 0 ? "linespoints lw 2 " : "points ")
          << "pt 7 ps 0.6 lc rgb '#303030' title 'training: Pareto front (expansions)', "
             "'data/test.dat' using "
          << p + 1
          << ":4 with points pt 6 ps 1 lc rgb '#00a000' title 'test grids: A*, paper, "
             "tuned, front', 'data/marks.dat' using "
          << p + 1
          << ":4:5 with labels point pt 5 ps 1.2 lc rgb '#d00000' offset 1,0.6 "
             "title 'training: A*, paper, tuned'\n";
      }
      g << "unset multiplot\n";
      return g.str();
    };
    auto dist_fig = [&] {
      std::ostringstream g;
      g << "set multiplot layout 1,3 title 'The bindings by query distance (test grids)' "
           "noenhanced\nset logscale x\nset autoscale xfix\nset xlabel 'dist(s,g)'\nset key top "
           "left noenhanced\nset "
           "grid\n";
      const char* ys[] = {"expansions, geometric mean", "length / optimal, geometric mean",
                          "worker CPU ms, median"};
      for (int p = 0; p < 3; ++p) {
        g << "set ylabel '" << ys[p] << "'\n"
          << (p == 1 ? "unset logscale y\n" : "set logscale y\n");
        g << "plot 'data/dist.dat' using 1:" << 2 + p
          << " with linespoints dt 2 lw 2 pt 6 lc rgb '#c000c0' title 'A*', 'data/dist.dat' using "
             "1:"
          << 5 + p
          << " with linespoints lw 2 pt 7 lc rgb '#1450eb' title 'paper', 'data/dist.dat' using 1:"
          << 8 + p << " with linespoints lw 2 pt 5 lc rgb '#ff8c00' title 'tuned'\n";
      }
      g << "unset multiplot\n";
      return g.str();
    };
    for (const auto& [name, commands] :
         {std::pair{std::string("pareto"),
                    pareto("R* tail_safe: cost against length, every configuration of the fit")},
          std::pair{std::string("dist"), dist_fig()}}) {
      gp << "# ---- " << name
         << "\n"
            "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
            "  set terminal pngcairo size 1500,500 font 'Sans,10' noenhanced\n"
            "} else {\n"
            "  set terminal png size 1500,500 noenhanced\n"
            "}\n"
         << "set output '" << name << ".png'\n"
         << commands << "set terminal svg size 1500,500 font 'Sans,10' noenhanced\n"
         << "set output '" << name << ".svg'\n"
         << commands << "set output\n";
    }
    write_text(plots / "plots.gp", gp.str());
  }
  std::string plot_problem;
  if (!command.no_plots) plot_problem = run_gnuplot(plots / "plots.gp", plots / "gnuplot.log");

  // ---- report.md
  std::ostringstream r;
  const core::RStarBindings& best = data.configs[best_id];
  r << "# Fitting the bindings of R* tail_safe\n\n"
       "The seed paper (Yakovlev, Baskin & Hramoin 2014) binds R*'s parameters to the query "
       "distance: Δ = dist/10, K = max(10, Δ/20), m = Δ/5, w = 3. This report fits the "
       "coefficients of Δ = dist/a, K = max(b, Δ/c), m = Δ/d and w on training grids, and "
       "evaluates the paper's bindings and the fitted ones on separate test grids of every type "
       "and "
       "query distance, on the Moving AI benchmark maps, and against A*.\n\n"
       "Produced by `rstar-client experiment --series fit --out OUT"
    << (command.quick ? " --quick" : "")
    << (command.seed != 1 ? " --seed " + std::to_string(command.seed) : "")
    << "`, OUT being the folder of this report. Every choice below is made on expansion counts "
       "and lengths, which do not depend on the machine: the same command picks the same "
       "configuration anywhere.\n\n";
  r << "## Design\n\n";
  r << "- **Search space**: the full cross product a ∈ " << list_text(design.space.a) << ", b ∈ "
    << list_text(design.space.b) << ", c ∈ " << list_text(design.space.c) << ", d ∈ "
    << list_text(design.space.d) << ", w ∈ " << list_text(design.space.w) << ": " << space.size()
    << " configurations, the paper's (" << bindings_text(core::kPaperBindings)
    << ") among them. The resolver's floors apply to all (radius ≥ 1 cell, m ≥ the radius in "
       "cells, K ≤ the cells of the circle), so configurations with d > 10 would equal d = 10; and "
       "R* tail_safe's successor lattice (spacing radius/4) holds about 25 distinct successors, so "
       "K beyond that changes little.\n";
  r << "- **R* variant**: `" << core::to_string(design.variant) << "` (rstar's default); seed "
    << design.seed
    << " for the successor sampling of every run. R* `paper` is not fitted: its tail (seconds "
       "per run on a few grids, see ../report.md) would make a search over "
    << space.size() << " configurations take hours, and the objective would follow the tail.\n";
  r << "- **Split**: generated grids with indices " << kFitFirstIndex << "–"
    << kFitFirstIndex + design.train_grids + design.test_grids - 1
    << " (the reproduction uses 0–69), shuffled with seed " << design.seed << ": training indices "
    << list_text(split.train) << ", test indices " << list_text(split.test)
    << " (disjoint). Grid i is the testbed generator's grid of seed i + 1 at the given side.\n";
  r << "- **Training grids**: " << design.train_grids << " per type (rect, tetris, city) and query "
    << "distance dist ∈ " << list_text(design.train_dists)
    << " (costs 10/14), on grids of side "
       "dist/10 + 1 with start and goal on opposite edges: "
    << train_jobs.size() << " queries. Several distances, so that coefficients that scale win.\n";
  r << "- **Test grids**: " << design.test_grids << " per type and distance, dist ∈ "
    << list_text(design.test_dists) << ", grids of side dist/10 + 1 (up to "
    << side_for(design.test_dists.back()) << "×" << side_for(design.test_dists.back()) << "): "
    << design.test_grids * static_cast<std::int32_t>(design.types.size() * design.test_dists.size())
    << " queries. Run with A*, the paper's bindings, the best configuration and every "
       "configuration of the training front.\n";
  r << "- **Moving AI maps** (N. Sturtevant, \"Benchmarks for Grid-Based Pathfinding\", IEEE "
       "TCIAIG 4(2), 2012; street maps © OpenStreetMap contributors): "
    << maps.size() << " maps (";
  for (std::size_t i = 0; i < maps.size(); ++i)
    r << (i ? ", " : "") << maps[i].parent_path().filename().string() << "/"
      << maps[i].stem().string();
  r << "), " << design.scen_per_map
    << " scenarios per map evenly spaced over the lines of optimal length ≥ 50 cells, octile "
       "costs, lengths against the published optimum; run with A*, the paper's bindings and the "
       "best configuration. The city testbed grids are made from the street maps, so the street "
       "maps are not wholly unseen; maze, random, room and dao are.\n";
  r << "- **Objective** (lower is better): **J = geometric mean over queries of (expansions × "
       "length / optimal length)** = (geometric mean of expansions) × (geometric mean of "
       "length / optimal): the paper's time × length, with time replaced by a deterministic cost "
       "proxy. Expansions count every node R* expands, its local searches included (for A*, its "
       "expansions). The geometric mean weighs every query distance alike. A configuration "
       "with a run that finds no path within "
    << static_cast<double>(design.run_timeout_ms) / 1000.0 << " s is out.\n";
  r << "- **Measured too**: cells (R*: states of Γ; A*: cells generated), worker CPU time (the "
       "thread's CPU clock around each call) and wall time (telemetry, steady clock); these are "
       "noisy on this shared machine and only reported.\n";
  r << "- **Clear margin**: the fitted set is offered as `--params tuned` only if it lowers J on "
       "the test grids by at least "
    << static_cast<int>(kClearMargin * 100) << " % against the paper's bindings.\n\n";
  r << "## The run\n\n- " << data.runs.size() << " runs in " << fixed(wall_seconds, 1)
    << " s wall on " << workers << " workers (training " << fixed(train_seconds, 1)
    << " s), started " << started_at << ". 1-minute load average "
    << (load0 ? fixed((*load0)[0], 2) : std::string("?")) << " at the start, "
    << (load1 ? fixed((*load1)[0], 2) : std::string("?")) << " at the end (2 of it ours).\n\n";

  // Training.
  r << "## Training\n\n";
  const std::size_t paper_rank =
      1 + static_cast<std::size_t>(
              std::distance(ranked.begin(), std::find(ranked.begin(), ranked.end(), paper_id)));
  std::size_t failed_configs = 0;
  for (const std::size_t c : ranked)
    failed_configs += train_scores[c].failed > 0 ? 1 : 0;
  r << "Best by J: **" << bindings_text(best) << "** (" << formula_text(best)
    << "). The paper's bindings rank " << paper_rank << " of " << space.size() << "; "
    << failed_configs << " configurations had a run without a path and are out.\n\n";
  r << "The ten best and the paper's:\n\n" << kScoreHeader;
  r << score_row("A*", train_scores[0], train_scores[paper_id].objective);
  for (std::size_t i = 0; i < ranked.size() && i < 10; ++i)
    r << score_row(std::to_string(i + 1) + ". " + bindings_text(data.configs[ranked[i]]),
                   train_scores[ranked[i]], train_scores[paper_id].objective);
  if (paper_rank > 10)
    r << score_row(std::to_string(paper_rank) + ". paper: " + bindings_text(core::kPaperBindings),
                   train_scores[paper_id], train_scores[paper_id].objective);
  r << "\nThe Pareto front on the training grids (no configuration has both fewer expansions and "
       "shorter paths), by increasing expansions:\n\n"
    << kScoreHeader;
  for (const std::size_t c : front)
    r << score_row(bindings_text(data.configs[c]) + (c == best_id ? " (best J)" : ""),
                   train_scores[c], train_scores[paper_id].objective);
  {
    std::vector<double> le, lc;
    for (const std::size_t c : ranked) {
      if (train_scores[c].failed > 0) continue;
      le.push_back(std::log(train_scores[c].geo_expansions));
      lc.push_back(std::log(train_scores[c].geo_cpu_ms));
    }
    r << "\n**The cost proxy**: over the " << le.size()
      << " configurations, the correlation of log expansions with log worker CPU time (both "
         "geometric means over the training queries) is r = "
      << fixed(pearson(le, lc), 3) << ".\n\n";
  }
  r << "![Pareto plot](plots/pareto.png)\n\n"
       "Grey: every configuration on the training grids; black: its Pareto front on expansions "
       "and length; red: A*, the paper's bindings and the best J on the training grids; green: "
       "the same and the front's configurations on the test grids. Left expansions, middle cells, "
       "right worker CPU time; J is constant along lines of slope −1 in log–log (the x axis is "
       "logarithmic, y is linear). (SVG beside the PNG.)\n\n";

  // Test grids.
  r << "## Test grids\n\nOver all " << paper_test.runs << " test queries:\n\n" << kScoreHeader;
  for (const std::size_t c : test_configs) {
    const std::string label = c == 0          ? "A*"
                              : c == paper_id ? "paper: " + bindings_text(data.configs[c])
                              : c == best_id  ? "tuned: " + bindings_text(data.configs[c])
                                              : "front: " + bindings_text(data.configs[c]);
    r << score_row(label, score(data, c, is_test), paper_test.objective);
  }
  r << "\nBy grid type, the best against the paper's (J and its parts):\n\n"
       "| type | J paper | J tuned | tuned / paper | expansions paper / tuned / A* | "
       "length/opt. paper / tuned | CPU ms median paper / tuned / A* "
       "|\n|---|---|---|---|---|---|---|\n";
  for (const core::TestbedType type : design.types) {
    const std::string g(core::to_string(type));
    auto in = [&](const FitQuery& q) { return is_test(q) && q.group == g; };
    const Score p = score(data, paper_id, in), t = score(data, best_id, in), a = score(data, 0, in);
    r << "| " << g << " | " << sig3(p.objective) << " | " << sig3(t.objective) << " | "
      << fixed(t.objective / p.objective, 3) << " | " << sig3(p.geo_expansions) << " / "
      << sig3(t.geo_expansions) << " / " << sig3(a.geo_expansions) << " | " << fixed(p.geo_ratio, 3)
      << " / " << fixed(t.geo_ratio, 3) << " | " << sig3(p.median_cpu_ms) << " / "
      << sig3(t.median_cpu_ms) << " / " << sig3(a.median_cpu_ms) << " |\n";
  }

  // Distances.
  r << "\n## Query distances\n\nThe bindings are meant to scale with dist(s,g). Test grids of side "
       "dist/10 + 1 for each distance, all types together; Δ, K, m as resolved for the middle-row "
       "query (costs 10/14):\n\n"
       "| dist | side | paper: Δ, K, m | tuned: Δ, K, m | expansions A* / paper / tuned | "
       "length/opt. "
       "paper / tuned (max) | J tuned / paper | CPU ms median A* / paper / tuned | wall ms mean A* "
       "/ "
       "paper / tuned |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const double dist : design.test_dists) {
    auto in = [&](const FitQuery& q) { return is_test(q) && q.dist == dist; };
    const Score a = score(data, 0, in), p = score(data, paper_id, in), t = score(data, best_id, in);
    const auto pp = core::resolve_rstar_params({}, 0, static_cast<core::Cost>(dist),
                                               core::CostModel::paper(), core::kPaperBindings);
    const auto tp = core::resolve_rstar_params({}, 0, static_cast<core::Cost>(dist),
                                               core::CostModel::paper(), best);
    r << "| " << format_number(dist) << " | " << side_for(dist) << " | " << pp.delta << ", " << pp.k
      << ", " << pp.m << " | " << tp.delta << ", " << tp.k << ", " << tp.m << " | "
      << sig3(a.geo_expansions) << " / " << sig3(p.geo_expansions) << " / "
      << sig3(t.geo_expansions) << " | " << fixed(p.geo_ratio, 3) << " (" << fixed(p.max_ratio, 2)
      << ") / " << fixed(t.geo_ratio, 3) << " (" << fixed(t.max_ratio, 2) << ") | "
      << fixed(t.objective / p.objective, 3) << " | " << sig3(a.median_cpu_ms) << " / "
      << sig3(p.median_cpu_ms) << " / " << sig3(t.median_cpu_ms) << " | " << sig3(a.mean_wall_ms)
      << " / " << sig3(p.mean_wall_ms) << " / " << sig3(t.mean_wall_ms) << " |\n";
  }
  r << "\n![By query distance](plots/dist.png)\n\n";

  // Moving AI.
  r << "## Moving AI maps\n\nOctile costs; length / optimal against the scenario files' "
       "optimum.\n\n"
    << kScoreHeader;
  const Score paper_maps = score(data, paper_id, is_map);
  for (const auto& [label, c] :
       std::vector<Named>{{"A*", 0}, {"paper", paper_id}, {"tuned", best_id}})
    r << score_row(label + " (all maps)", score(data, c, is_map), paper_maps.objective);
  r << "\n| folder | J paper | J tuned | tuned / paper | length/opt. A* / paper / tuned | "
       "expansions "
       "A* / paper / tuned | CPU ms median A* / paper / tuned |\n|---|---|---|---|---|---|---|\n";
  std::vector<std::string> folders;
  for (const fs::path& m : maps) {
    const std::string f = m.parent_path().filename().string();
    if (std::find(folders.begin(), folders.end(), f) == folders.end()) folders.push_back(f);
  }
  for (const std::string& f : folders) {
    auto in = [&](const FitQuery& q) { return is_map(q) && q.group == f; };
    const Score a = score(data, 0, in), p = score(data, paper_id, in), t = score(data, best_id, in);
    r << "| " << f << " | " << sig3(p.objective) << " | " << sig3(t.objective) << " | "
      << (std::isfinite(t.objective) && std::isfinite(p.objective)
              ? fixed(t.objective / p.objective, 3)
              : std::string("–"))
      << " | " << fixed(a.geo_ratio, 4) << " / " << fixed(p.geo_ratio, 3) << " / "
      << fixed(t.geo_ratio, 3) << " | " << sig3(a.geo_expansions) << " / " << sig3(p.geo_expansions)
      << " / " << sig3(t.geo_expansions) << " | " << sig3(a.median_cpu_ms) << " / "
      << sig3(p.median_cpu_ms) << " / " << sig3(t.median_cpu_ms) << " |\n";
  }

  // Verdict.
  r << "\n## Verdict\n\nOn the test grids the best training configuration (" << bindings_text(best)
    << ") has J = " << sig3(best_test.objective) << " against the paper's "
    << sig3(paper_test.objective) << ": " << fixed(100 * std::fabs(test_gain), 1)
    << (test_gain >= 0 ? " % lower" : " % higher") << " (expansions "
    << signed_pct(best_test.geo_expansions / paper_test.geo_expansions - 1)
    << " %, length / optimal " << signed_pct(best_test.geo_ratio / paper_test.geo_ratio - 1)
    << " %). ";
  {
    const Score pm = score(data, paper_id, is_map), tm = score(data, best_id, is_map);
    const double gain = 1 - tm.objective / pm.objective;
    r << "On the Moving AI maps J is " << fixed(100 * std::fabs(gain), 1)
      << (gain >= 0 ? " % lower" : " % higher") << " (length / optimal "
      << signed_pct(tm.geo_ratio / pm.geo_ratio - 1) << " %). ";
  }
  r << (best_id == paper_id ? "The fit picks the paper's own bindings: there is nothing to offer."
        : clear             ? "That is at least the clear margin of " +
                      std::to_string(static_cast<int>(kClearMargin * 100)) +
                      " %; the paper's bindings stay the default all the same (see the README of "
                      "the results)."
                : "That is below the clear margin of " +
                      std::to_string(static_cast<int>(kClearMargin * 100)) +
                      " %: the paper's bindings stand, and stay the default.")
    << (best == core::kTunedBindings
            ? " This set is the library's `core::kTunedBindings`, `--params tuned`."
            : " (`--params tuned` holds " + bindings_text(core::kTunedBindings) +
                  ", the committed fit's choice, not this run's.)")
    << "\n";
  if (!plot_problem.empty()) r << "\n(Plots missing: " << plot_problem << ".)\n";
  write_text(out / "report.md", r.str());

  context.out << "fit: " << data.runs.size() << " runs in " << fixed(wall_seconds, 1) << " s on "
              << workers << (workers == 1 ? " worker" : " workers") << "; best "
              << bindings_text(best) << " (train J " << sig3(train_scores[best_id].objective)
              << ", paper's " << sig3(train_scores[paper_id].objective) << "; test J "
              << sig3(best_test.objective) << ", paper's " << sig3(paper_test.objective) << ")\n"
              << "wrote " << (out / "report.md").string() << ", configs.csv, runs.csv, plots/\n";
  if (outcome != nullptr) {
    outcome->best = best;
    outcome->best_train_objective = train_scores[best_id].objective;
    outcome->paper_train_objective = train_scores[paper_id].objective;
    outcome->best_test_objective = best_test.objective;
    outcome->paper_test_objective = paper_test.objective;
    outcome->runs = data.runs.size();
    outcome->wall_seconds = wall_seconds;
  }
  if (!plot_problem.empty()) {
    context.err << "error: " << plot_problem << '\n';
    return kExitUnavailable;
  }
  return kExitOk;
}

}  // namespace rstar::cli
