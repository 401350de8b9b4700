// What smoothing costs beside planning (issue 16): on the seed's testbed (501², ≥ 30 % random
// rectangles) and on the longest problems of a Moving AI street map, plans with A* and R* (its
// parameters bound from the query, costs 10/14 as the service's default), then smooth_path on the
// same grid (no corner cutting). Prints per workload and planner the medians of planning and
// smoothing time, smoothing's share of their sum (median of per-query shares), and the path
// lengths before and after smoothing against the octile optimum (an octile A* for the testbed,
// the scenario file's for Moving AI). Prints figures; not a test.
//
//   rstar_smoothing_bench [--seeds N] [--problems N] [--maps DIR]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "rstar/core/map_io.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/smoothing.hpp"
#include "rstar/core/testbed.hpp"

namespace {

using namespace rstar::core;
using Clock = std::chrono::steady_clock;

struct Problem {
  const Grid* grid;
  Cell start;
  Cell goal;
  double optimum;  ///< octile length, cells; 0 = compute it
};

struct Row {
  std::vector<double> plan_us, smooth_us, share, before, after, optimum, checked;
  std::size_t waypoints = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double us_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

void run(const char* workload, const std::vector<Problem>& problems) {
  Engine engine;
  for (const Algorithm algorithm : {Algorithm::astar, Algorithm::rstar}) {
    Row row;
    for (const Problem& p : problems) {
      double optimum = p.optimum;
      if (optimum == 0) {
        Query o;
        o.start = p.start;
        o.goal = p.goal;
        o.algorithm = Algorithm::astar;
        o.costs = CostModel::octile();
        optimum = engine.plan(*p.grid, o).telemetry.length;
      }
      Query q;
      q.start = p.start;
      q.goal = p.goal;
      q.algorithm = algorithm;
      auto t0 = Clock::now();
      const PlanResult r = engine.plan(*p.grid, q);
      const double plan_us = us_since(t0);
      if (r.status != Status::ok) continue;
      t0 = Clock::now();
      const SmoothedPath s = smooth_path(*p.grid, r.path);
      const double smooth_us = us_since(t0);
      row.plan_us.push_back(plan_us);
      row.smooth_us.push_back(smooth_us);
      row.share.push_back(smooth_us / (plan_us + smooth_us));
      row.before.push_back(s.input_length / optimum);
      row.after.push_back(s.length / optimum);
      row.optimum.push_back(optimum);
      row.waypoints += s.waypoints.size();
      row.checked.push_back(static_cast<double>(s.cells_checked) /
                            static_cast<double>(r.path.size()));
    }
    const std::size_t n = row.plan_us.size();
    std::printf("| %s | %s | %zu | %.0f | %.0f | %.1f %% | %.1f | %.4f | %.4f | %.1f | %.1f |\n",
                workload, std::string(to_string(algorithm)).c_str(), n, median(row.plan_us),
                median(row.smooth_us), 100 * median(row.share), median(row.optimum),
                median(row.before), median(row.after),
                n == 0 ? 0.0 : static_cast<double>(row.waypoints) / static_cast<double>(n),
                median(row.checked));
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path maps = RSTAR_DEFAULT_MAPS_DIR;
  int seeds = 20;
  std::size_t top = 200;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--problems") == 0 && i + 1 < argc) {
      top = static_cast<std::size_t>(std::atoll(argv[++i]));
    } else if (std::strcmp(argv[i], "--maps") == 0 && i + 1 < argc) {
      maps = argv[++i];
    } else {
      std::fprintf(stderr, "usage: %s [--seeds N] [--problems N] [--maps DIR]\n", argv[0]);
      return 2;
    }
  }
  std::printf(
      "| workload | planner | queries | plan µs (median) | smooth µs (median) | smoothing's share "
      "(median) | octile optimum (median, cells) | length / optimum before | after | waypoints "
      "(mean) | cells checked per path cell (median) "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  {
    std::vector<Grid> grids;
    grids.reserve(static_cast<std::size_t>(seeds));
    std::vector<Problem> problems;
    for (int seed = 1; seed <= seeds; ++seed) {
      TestbedTask t = generate_testbed(TestbedType::rect, static_cast<std::uint64_t>(seed));
      grids.push_back(std::move(t.grid));
      problems.push_back({&grids.back(), t.start, t.goal, 0});
    }
    run("testbed rect 501²", problems);
  }
  const auto map = maps / "movingai" / "street" / "Berlin_0_512.map";
  if (!std::filesystem::exists(map)) {
    std::fprintf(stderr, "%s not found: Moving AI row left out\n", map.c_str());
    return 0;
  }
  const Grid grid = read_movingai_map(map);
  auto scen = read_movingai_scen(map.string() + ".scen");
  std::stable_sort(scen.begin(), scen.end(), [](const auto& a, const auto& b) {
    return a.optimal_length > b.optimal_length;
  });
  scen.resize(std::min(top, scen.size()));
  std::vector<Problem> problems;
  for (const auto& p : scen)
    problems.push_back({&grid, p.start, p.goal, p.optimal_length});
  const std::string name = "Berlin_0_512, " + std::to_string(problems.size()) + " longest";
  run(name.c_str(), problems);
  return 0;
}
