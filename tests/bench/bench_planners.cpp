// rstar's planner benchmarks. Two parts, both printing figures (never pass/fail):
//  1. a tail table: every query of a workload run individually (R* with several seeds), giving
//     the median, p95 and max time per query, expansions, length against A*'s optimum, and each
//     planner's median as a ratio of A*'s median measured in the same process;
//  2. Google Benchmark: µs per query and expansions per second per (workload, planner).
// Workloads: the seed paper's testbed (rect, tetris, city; 501×501, dist(s,g) = 5000, costs 10/14)
// and Moving AI street maps (Sturtevant 2012) from ../shared/maps.
//
//   rstar_bench [--tails-only | --no-tails] [--seeds N] [--maps DIR] [--only SUBSTRING]
//               [google benchmark flags]
// --only keeps the (workload, planner) pairs whose "workload/planner" name contains SUBSTRING.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rstar/core/map_io.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/testbed.hpp"

namespace {

using namespace rstar::core;

struct Problem {
  const Grid* grid;
  Cell start;
  Cell goal;
};

struct Workload {
  std::string name;
  CostModel costs;
  std::vector<std::unique_ptr<Grid>> grids;
  std::vector<Problem> problems;
};

struct PlannerSpec {
  std::string name;
  Algorithm algorithm;
  RStarVariant variant = RStarVariant::tail_safe;
  double weight = 0;
  RStarParams rstar;  // delta in cells here; scaled to cost units per workload
  bool sbpl = false;
};

const std::vector<PlannerSpec>& planners() {
  const RStarParams bindings{};
  const RStarParams sbpl{10, 100, 1000};
  static const std::vector<PlannerSpec> specs = {
      {"astar", Algorithm::astar, RStarVariant::tail_safe, 0, bindings, false},
      {"wastar3", Algorithm::wastar, RStarVariant::tail_safe, 3.0, bindings, false},
      {"rstar", Algorithm::rstar, RStarVariant::tail_safe, 0, bindings, false},
      {"rstar_paper", Algorithm::rstar, RStarVariant::paper, 0, bindings, false},
      {"rstar_sbpl_params", Algorithm::rstar, RStarVariant::tail_safe, 3.0, sbpl, true},
      {"rstar_sbpl_params_paper", Algorithm::rstar, RStarVariant::paper, 3.0, sbpl, true},
  };
  return specs;
}

Query make_query(const PlannerSpec& p, const Workload& w, const Problem& pr, std::uint64_t seed) {
  Query q;
  q.start = pr.start;
  q.goal = pr.goal;
  q.algorithm = p.algorithm;
  q.variant = p.variant;
  q.weight = p.weight;
  q.costs = w.costs;
  q.seed = seed;
  q.rstar = p.rstar;
  // SBPL's Δ = 100 cells, in cost units.
  if (p.sbpl)
    q.rstar.delta =
        100.0 * static_cast<double>(w.costs.straight) / static_cast<double>(w.costs.scale);
  return q;
}

std::filesystem::path g_maps = RSTAR_DEFAULT_MAPS_DIR;
int g_seeds = 5;
std::vector<std::string> g_only;

bool selected(const std::string& workload, const std::string& planner) {
  if (g_only.empty()) return true;
  const std::string name = workload + "/" + planner;
  for (const auto& o : g_only) {
    if (name.find(o) != std::string::npos) return true;
  }
  return false;
}

std::vector<std::unique_ptr<Workload>> build_workloads() {
  std::vector<std::unique_ptr<Workload>> out;
  TestbedOptions opt;
  opt.city_maps = g_maps / "movingai" / "street";
  const bool have_maps = std::filesystem::is_directory(g_maps / "movingai");
  for (const TestbedType type : {TestbedType::rect, TestbedType::tetris, TestbedType::city}) {
    if (type == TestbedType::city && !have_maps) continue;
    auto w = std::make_unique<Workload>();
    w->name = "testbed_" + std::string(to_string(type));
    w->costs = CostModel::paper();
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      TestbedTask t = generate_testbed(type, seed, opt);
      w->grids.push_back(std::make_unique<Grid>(std::move(t.grid)));
      w->problems.push_back({w->grids.back().get(), t.start, t.goal});
    }
    out.push_back(std::move(w));
  }
  if (!have_maps) {
    std::fprintf(stderr, "rstar_bench: %s not found; Moving AI workloads left out\n",
                 g_maps.c_str());
    return out;
  }
  // Moving AI street maps: the 200 longest problems of each 512² map, costs 10/14 (the paper's).
  for (const char* name : {"Berlin_0_512", "Boston_0_512", "Paris_1_512"}) {
    const auto path = g_maps / "movingai" / "street" / (std::string(name) + ".map");
    auto w = std::make_unique<Workload>();
    w->name = std::string(name) + "_top200";
    w->costs = CostModel::paper();
    w->grids.push_back(std::make_unique<Grid>(read_movingai_map(path)));
    auto scen = read_movingai_scen(path.string() + ".scen");
    std::stable_sort(scen.begin(), scen.end(), [](const auto& a, const auto& b) {
      return a.optimal_length > b.optimal_length;
    });
    scen.resize(std::min<std::size_t>(200, scen.size()));
    for (const auto& p : scen)
      w->problems.push_back({w->grids.back().get(), p.start, p.goal});
    out.push_back(std::move(w));
  }
  // Berlin's whole scenario file with octile costs: the query set Warthog's figures use.
  {
    const auto path = g_maps / "movingai" / "street" / "Berlin_0_512.map";
    auto w = std::make_unique<Workload>();
    w->name = "Berlin_0_512_scen_octile";
    w->costs = CostModel::octile();
    w->grids.push_back(std::make_unique<Grid>(read_movingai_map(path)));
    for (const auto& p : read_movingai_scen(path.string() + ".scen")) {
      if (p.start != p.goal) w->problems.push_back({w->grids.back().get(), p.start, p.goal});
    }
    out.push_back(std::move(w));
  }
  return out;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

void print_tails(const std::vector<std::unique_ptr<Workload>>& workloads) {
  Engine engine;
  std::printf("\n## Per-query figures (each query timed alone; R*: %d seeds per query)\n\n",
              g_seeds);
  std::printf(
      "| workload | planner | runs | median µs | p95 µs | max µs | mean µs | median vs A* | "
      "mean expansions | mean cells | mean cost/optimal | failed |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& w : workloads) {
    // A*'s optimal cost per problem, and its median time: the baseline of this process.
    std::vector<double> optimal(w->problems.size());
    double astar_median = 0;
    for (const PlannerSpec& p : planners()) {
      if (w->costs.is_octile() && p.algorithm == Algorithm::rstar) continue;
      // A* always runs: it gives the optimum and the baseline.
      if (p.algorithm != Algorithm::astar && !selected(w->name, p.name)) continue;
      std::vector<double> times;
      double expansions = 0;
      double cells = 0;
      double ratio = 0;
      int failed = 0;
      int ok = 0;
      const int seeds = p.algorithm == Algorithm::rstar ? g_seeds : 1;
      for (std::size_t i = 0; i < w->problems.size(); ++i) {
        for (int s = 1; s <= seeds; ++s) {
          const Query q = make_query(p, *w, w->problems[i], static_cast<std::uint64_t>(s));
          // A* and WA* are deterministic and fast: best of 3 removes scheduler noise.
          const int repeats = p.algorithm == Algorithm::rstar ? 1 : 3;
          PlanResult r;
          double best = 1e300;
          for (int k = 0; k < repeats; ++k) {
            // SBPL reports 4 % of its R* runs on Berlin unfinished after 10 s: the same limit
            // here, counted in the "failed" column.
            r = engine.plan(*w->problems[i].grid, q,
                            Budget::with_timeout(std::chrono::seconds(10)));
            best = std::min(best, static_cast<double>(r.telemetry.time_us));
          }
          times.push_back(best);
          if (r.status != Status::ok) {
            ++failed;
            continue;
          }
          ++ok;
          expansions += static_cast<double>(r.telemetry.expansions + r.telemetry.local_expansions);
          cells += static_cast<double>(r.telemetry.cells);
          if (p.algorithm == Algorithm::astar) optimal[i] = r.telemetry.cost;
          ratio += optimal[i] > 0 ? r.telemetry.cost / optimal[i] : 1.0;
        }
      }
      double sum = 0;
      for (double t : times)
        sum += t;
      const double median = percentile(times, 0.5);
      if (p.algorithm == Algorithm::astar) astar_median = median;
      std::printf(
          "| %s | %s | %zu | %.0f | %.0f | %.0f | %.0f | %.2f× | %.0f | %.0f | %.4f | %d |\n",
          w->name.c_str(), p.name.c_str(), times.size(), median, percentile(times, 0.95),
          percentile(times, 1.0), sum / static_cast<double>(times.size()),
          astar_median > 0 ? median / astar_median : 0.0, ok ? expansions / ok : 0.0,
          ok ? cells / ok : 0.0, ok ? ratio / ok : 0.0, failed);
      std::fflush(stdout);
    }
  }
  std::printf("\n");
}

void run_planner(benchmark::State& state, const Workload* w, const PlannerSpec* p) {
  Engine engine;
  std::size_t i = 0;
  std::uint64_t seed = 1;
  double expansions = 0;
  for (auto _ : state) {
    const Problem& pr = w->problems[i];
    const auto r = engine.plan(*pr.grid, make_query(*p, *w, pr, seed));
    benchmark::DoNotOptimize(r.path.data());
    expansions += static_cast<double>(r.telemetry.expansions + r.telemetry.local_expansions);
    if (++i == w->problems.size()) {
      i = 0;
      ++seed;
    }
  }
  state.counters["expansions/s"] = benchmark::Counter(expansions, benchmark::Counter::kIsRate);
  state.counters["expansions/query"] =
      benchmark::Counter(expansions, benchmark::Counter::kAvgIterations);
}

}  // namespace

int main(int argc, char** argv) {
  bool tails = true;
  bool benchmarks = true;
  std::vector<char*> rest = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--tails-only") == 0) {
      benchmarks = false;
    } else if (std::strcmp(argv[i], "--no-tails") == 0) {
      tails = false;
    } else if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) {
      g_seeds = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--only") == 0 && i + 1 < argc) {
      g_only.emplace_back(argv[++i]);
    } else if (std::strcmp(argv[i], "--maps") == 0 && i + 1 < argc) {
      g_maps = argv[++i];
    } else {
      rest.push_back(argv[i]);
    }
  }
  const auto workloads = build_workloads();
  if (tails) print_tails(workloads);
  if (!benchmarks) return 0;
  for (const auto& w : workloads) {
    for (const PlannerSpec& p : planners()) {
      if (w->costs.is_octile() && p.algorithm == Algorithm::rstar) continue;
      if (!selected(w->name, p.name)) continue;
      benchmark::RegisterBenchmark((w->name + "/" + p.name).c_str(), run_planner, w.get(), &p)
          ->Unit(benchmark::kMicrosecond)
          ->MinTime(1.0);
    }
  }
  int bargc = static_cast<int>(rest.size());
  benchmark::Initialize(&bargc, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
