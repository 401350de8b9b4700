// The footprint and the cost layer (core/costmap.hpp), timed: the distance transform, inflate
// and the inflation costs per cell on a Moving AI street map (512²) and a random 4096² grid, and
// A* on the street map's 200 longest problems without and with a cost layer (prints figures;
// never pass/fail).
//
//   rstar_costmap_bench [--maps DIR] [google benchmark flags]

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "rstar/core/costmap.hpp"
#include "rstar/core/map_io.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/rng.hpp"

namespace {

using namespace rstar::core;

std::filesystem::path g_maps = RSTAR_DEFAULT_MAPS_DIR;

struct Map {
  std::string name;
  Grid grid;
};

Grid random_grid(std::int32_t side, double density, std::uint64_t seed) {
  Rng rng(seed);
  return Grid::from_rows(side, side, [&](std::int32_t, std::span<std::uint8_t> row) {
    for (std::uint8_t& c : row)
      c = rng.uniform() < density ? Grid::kBlocked : Grid::kFree;
  });
}

void per_cell(benchmark::State& state, const Grid& g) {
  state.counters["cells/s"] = benchmark::Counter(
      static_cast<double>(g.cell_count()) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}

void run_field(benchmark::State& state, const Map* m) {
  for (auto _ : state) {
    const DistanceField f = distance_field(m->grid);
    benchmark::DoNotOptimize(f.squared_data().data());
  }
  per_cell(state, m->grid);
}

void run_inflate(benchmark::State& state, const Map* m) {
  for (auto _ : state) {
    const Grid g = inflate(m->grid, 3.0);
    benchmark::DoNotOptimize(g.padded_data());
  }
  per_cell(state, m->grid);
}

void run_costs(benchmark::State& state, const Map* m) {
  const DistanceField f = distance_field(m->grid);
  for (auto _ : state) {
    const CellCosts c = inflation_costs(f, 1.0, 8.0, 0.5);
    benchmark::DoNotOptimize(c.padded_data());
  }
  per_cell(state, m->grid);
}

struct Problems {
  Grid grid;  // inflated by 1 cell: the robot's footprint
  CellCosts costs;
  std::vector<std::pair<Cell, Cell>> problems;
};

void run_astar(benchmark::State& state, const Problems* p, bool with_costs) {
  Engine engine;
  std::size_t i = 0;
  double expansions = 0;
  for (auto _ : state) {
    Query q;
    q.algorithm = Algorithm::astar;
    q.start = p->problems[i].first;
    q.goal = p->problems[i].second;
    if (with_costs) q.cell_costs = &p->costs;
    const PlanResult r = engine.plan(p->grid, q);
    benchmark::DoNotOptimize(r.path.data());
    expansions += static_cast<double>(r.telemetry.expansions);
    if (++i == p->problems.size()) i = 0;
  }
  state.counters["expansions/query"] =
      benchmark::Counter(expansions, benchmark::Counter::kAvgIterations);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--maps") == 0 && i + 1 < argc) {
      g_maps = argv[++i];
    } else {
      rest.push_back(argv[i]);
    }
  }
  std::vector<std::unique_ptr<Map>> maps;
  const auto berlin = g_maps / "movingai" / "street" / "Berlin_0_512.map";
  const bool have_berlin = std::filesystem::exists(berlin);
  if (have_berlin) {
    maps.push_back(std::make_unique<Map>(Map{"Berlin_0_512", read_movingai_map(berlin)}));
  } else {
    std::fprintf(stderr, "rstar_costmap_bench: %s not found; the street map is left out\n",
                 berlin.c_str());
  }
  maps.push_back(std::make_unique<Map>(Map{"random_4096_20pct", random_grid(4096, 0.2, 1)}));
  for (const auto& m : maps) {
    benchmark::RegisterBenchmark(("distance_field/" + m->name).c_str(), run_field, m.get())
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("inflate_r3/" + m->name).c_str(), run_inflate, m.get())
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("inflation_costs/" + m->name).c_str(), run_costs, m.get())
        ->Unit(benchmark::kMillisecond);
  }
  std::unique_ptr<Problems> problems;
  if (have_berlin) {
    // The 200 longest problems whose start and goal stay free once the map is inflated by 1.
    problems = std::make_unique<Problems>();
    const Grid raw = read_movingai_map(berlin);
    const DistanceField f = distance_field(raw);
    problems->grid = inflate(f, 1.0);
    problems->costs = inflation_costs(f, 1.0, 8.0, 0.5);
    auto scen = read_movingai_scen(berlin.string() + ".scen");
    std::stable_sort(scen.begin(), scen.end(), [](const auto& a, const auto& b) {
      return a.optimal_length > b.optimal_length;
    });
    for (const auto& s : scen) {
      if (problems->problems.size() == 200) break;
      if (problems->grid.is_free(s.start) && problems->grid.is_free(s.goal) && s.start != s.goal)
        problems->problems.emplace_back(s.start, s.goal);
    }
    benchmark::RegisterBenchmark("astar/Berlin_0_512_inflated_top200/no_costs", run_astar,
                                 problems.get(), false)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("astar/Berlin_0_512_inflated_top200/inflation_costs", run_astar,
                                 problems.get(), true)
        ->Unit(benchmark::kMicrosecond);
  }
  int bargc = static_cast<int>(rest.size());
  benchmark::Initialize(&bargc, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
