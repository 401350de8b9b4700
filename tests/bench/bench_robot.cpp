// What a robot's footprint costs a request on a map held by reference (issue 16): the server's
// robot part (plan_for_robot with the map store's FootprintCache) on a Moving AI street map taken
// as a map of 0.05 m cells, its longest problems planned by the server's default planner (R* with
// the bindings) and by A*:
//   - without a footprint (today's request);
//   - with a robot radius of 0.1 m (2 cells), the footprint kept in the cache after the first;
//   - with the radius and an inflation cost (0.5 m, scaling 10 per metre), kept likewise;
// and the first request of each, which builds the footprint. A goal tolerance of 0.25 m lets a
// goal inside the footprint band move, as a robot's request would; a problem is timed only when
// all three configurations plan it. Prints the median time per request over the problems (each
// problem's time the median of its repetitions, the three configurations interleaved) and the
// median over the problems of each one's ratio to the request without a footprint, in the same
// run. Prints figures; not a test.
//
//   rstar_robot_bench [--problems N] [--repetitions N] [--maps DIR]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "footprint.hpp"
#include "robot.hpp"
#include "rstar/core/map_io.hpp"
#include "rstar/core/planner.hpp"

namespace {

using namespace rstar;
using Clock = std::chrono::steady_clock;

constexpr double kResolution = 0.05;

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double us_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

struct Config {
  const char* name;
  double radius;
  double inflation;
  double scaling;
};

wire::RobotRequest robot_for(const Config& c) {
  wire::RobotRequest r;
  r.placement.resolution = kResolution;
  r.robot_radius = c.radius;
  r.inflation_radius = c.inflation;
  r.cost_scaling_factor = c.scaling;
  // Today's request has no tolerance either (it would make the server choose the goal).
  r.goal_tolerance = c.radius > 0 ? 0.25 : 0;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path maps = RSTAR_DEFAULT_MAPS_DIR;
  std::size_t top = 100;
  int repetitions = 5;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--problems") == 0 && i + 1 < argc) {
      top = static_cast<std::size_t>(std::atoll(argv[++i]));
    } else if (std::strcmp(argv[i], "--repetitions") == 0 && i + 1 < argc) {
      repetitions = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--maps") == 0 && i + 1 < argc) {
      maps = argv[++i];
    } else {
      std::fprintf(stderr, "usage: %s [--problems N] [--repetitions N] [--maps DIR]\n", argv[0]);
      return 2;
    }
  }
  const auto map = maps / "movingai" / "street" / "Berlin_0_512.map";
  if (!std::filesystem::exists(map)) {
    std::fprintf(stderr, "%s not found\n", map.c_str());
    return 1;
  }
  const auto grid = std::make_shared<const core::Grid>(core::read_movingai_map(map));
  auto scen = core::read_movingai_scen(map.string() + ".scen");
  std::stable_sort(scen.begin(), scen.end(), [](const auto& a, const auto& b) {
    return a.optimal_length > b.optimal_length;
  });
  scen.resize(std::min(top, scen.size()));

  const Config configs[] = {{"no footprint (today's request)", 0, 0, 0},
                            {"radius 0.1 m, kept", 0.1, 0, 0},
                            {"radius 0.1 m + inflation 0.5 m / 10, kept", 0.1, 0.5, 10}};
  std::printf(
      "Berlin_0_512 as 0.05 m cells, its %zu longest problems, %d repetitions each\n\n"
      "| planner | request | problems timed | µs per request (median) | per-problem ratio to no "
      "footprint (median) | "
      "first request (builds the footprint), µs |\n|---|---|---|---|---|---|\n",
      scen.size(), repetitions);
  for (const core::Algorithm algorithm : {core::Algorithm::rstar, core::Algorithm::astar}) {
    core::Engine engine;
    {  // its workspace grown first, so that a first request's figure is the footprint's build
      core::Query warm;
      warm.start = scen.front().start;
      warm.goal = scen.front().goal;
      warm.algorithm = algorithm;
      (void)engine.plan(*grid, warm);
    }
    // times[config][problem]; -1 where that configuration did not plan it.
    std::vector<std::vector<double>> times(std::size(configs),
                                           std::vector<double>(scen.size(), -1));
    std::vector<double> first(std::size(configs), 0);
    // One cache per configuration (the map store's, for this one held map), the configurations
    // interleaved in every repetition so that the machine's drift falls on all three alike.
    std::vector<server::FootprintCache> caches(std::size(configs));
    for (std::size_t p = 0; p < scen.size(); ++p) {
      core::Query q;
      q.start = scen[p].start;
      q.goal = scen[p].goal;
      q.algorithm = algorithm;
      std::vector<std::vector<double>> runs(std::size(configs));
      std::vector<bool> ok(std::size(configs), true);
      for (int r = 0; r < repetitions; ++r) {
        for (std::size_t c = 0; c < std::size(configs); ++c) {
          const wire::RobotRequest robot = robot_for(configs[c]);
          const auto t0 = Clock::now();
          const server::RobotPlan plan =
              server::plan_for_robot(engine, grid, q, robot, {}, &caches[c]);
          const double us = us_since(t0);
          ok[c] = ok[c] && plan.result.status == core::Status::ok;
          if (p == 0 && r == 0) {
            first[c] = us;
          } else {
            runs[c].push_back(us);
          }
        }
      }
      for (std::size_t c = 0; c < std::size(configs); ++c)
        if (ok[c] && !runs[c].empty()) times[c][p] = median(runs[c]);
    }
    std::vector<std::vector<double>> timed(std::size(configs));
    std::vector<std::vector<double>> ratios(std::size(configs));
    for (std::size_t p = 0; p < scen.size(); ++p) {
      const bool all = std::all_of(times.begin(), times.end(),
                                   [p](const std::vector<double>& t) { return t[p] >= 0; });
      if (!all) continue;
      for (std::size_t c = 0; c < std::size(configs); ++c) {
        timed[c].push_back(times[c][p]);
        ratios[c].push_back(times[c][p] / times[0][p]);
      }
    }
    for (std::size_t c = 0; c < std::size(configs); ++c) {
      std::printf("| %s | %s | %zu | %.0f | %.2f | %.0f |\n",
                  algorithm == core::Algorithm::rstar ? "R* (bindings)" : "A*", configs[c].name,
                  timed[c].size(), median(timed[c]), median(ratios[c]), first[c]);
    }
  }
  return 0;
}
