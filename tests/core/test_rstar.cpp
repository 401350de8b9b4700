// R*: valid paths whenever a path exists, no_path when none does, budgets, determinism, and a
// seeded statistical record of its path quality on the seed paper's testbed.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

#include "rstar/core/planner.hpp"
#include "rstar/core/rng.hpp"
#include "rstar/core/testbed.hpp"
#include "test_support.hpp"

namespace rstar::core {
namespace {

using test::random_free;
using test::random_grid;

Query rstar_query(Cell s, Cell g, RStarVariant v, std::uint64_t seed = 1) {
  Query q;
  q.start = s;
  q.goal = g;
  q.algorithm = Algorithm::rstar;
  q.variant = v;
  q.seed = seed;
  return q;
}

class RStarVariants : public ::testing::TestWithParam<RStarVariant> {};

TEST_P(RStarVariants, ValidPathWheneverOneExists) {
  Rng rng(99);
  Engine engine;
  int solved = 0;
  int unreachable = 0;
  for (int i = 0; i < 1500; ++i) {
    const int side = rng.between(8, 80);
    const Grid g = random_grid(rng, side, rng.between(8, 80), 0.15 + 0.3 * rng.uniform());
    Query q = rstar_query(random_free(rng, g), random_free(rng, g), GetParam(), rng.next());
    if (i % 3 == 1) q.costs = CostModel::octile();
    if (i % 4 == 2) q.diagonal = DiagonalRule::corner_cutting;
    if (i % 5 == 3) q.rstar = {3, 0, 0};  // few successors: more local searches fail
    const auto r = engine.plan(g, q);
    const auto opt = test::dijkstra_cost(g, q.start, q.goal, q.costs, q.diagonal);
    if (!opt) {
      ASSERT_EQ(r.status, Status::no_path) << "grid " << i;
      EXPECT_TRUE(r.path.empty());
      ++unreachable;
      continue;
    }
    ASSERT_EQ(r.status, Status::ok) << "grid " << i << ": " << r.message;
    ASSERT_EQ(check_path(g, r.path, q.start, q.goal, q.diagonal), "") << "grid " << i;
    // The independent oracle: the path is valid and costs no less than the optimum.
    const auto v = test::judge_path(g, r.path, q.start, q.goal, q.costs, q.diagonal);
    ASSERT_TRUE(v.ok()) << "grid " << i << ": " << v.error;
    ASSERT_GE(v.cost, *opt) << "grid " << i;
    ASSERT_DOUBLE_EQ(r.telemetry.cost, q.costs.to_units(v.cost)) << "grid " << i;
    ASSERT_GE(r.telemetry.cost + 1e-9, q.costs.to_units(*opt));
    // The reported cost is the cost of the reported path.
    std::int64_t straight = 0;
    std::int64_t diagonal = 0;
    for (std::size_t k = 1; k < r.path.size(); ++k) {
      (r.path[k].x != r.path[k - 1].x && r.path[k].y != r.path[k - 1].y ? diagonal : straight)++;
    }
    ASSERT_DOUBLE_EQ(r.telemetry.cost,
                     q.costs.to_units(straight * q.costs.straight + diagonal * q.costs.diagonal));
    ASSERT_GE(r.telemetry.cells, q.start == q.goal ? 1u : 2u);
    ++solved;
  }
  EXPECT_GT(solved, 800);
  EXPECT_GT(unreachable, 100);
}

TEST_P(RStarVariants, NoPathOnDisconnectedGrids) {
  Engine engine;
  // The paper's R* proves a random state unreachable with an unlimited local search over the
  // start's whole component, once per such state: keep its grid small.
  const bool paper = GetParam() == RStarVariant::paper;
  const int w = paper ? 100 : 200;
  Grid g(w, 60);
  for (int y = 0; y < 60; ++y)
    g.set_blocked({w / 2, y}, true);
  for (std::uint64_t seed = 1; seed <= (paper ? 2u : 5u); ++seed) {
    const auto r = engine.plan(g, rstar_query({5, 30}, {w - 5, 30}, GetParam(), seed));
    EXPECT_EQ(r.status, Status::no_path);
    EXPECT_FALSE(r.message.empty());
  }
  // An enclosed goal.
  Grid box(60, 60);
  for (int i = 40; i <= 50; ++i) {
    box.set_blocked({i, 40}, true);
    box.set_blocked({i, 50}, true);
    box.set_blocked({40, i}, true);
    box.set_blocked({50, i}, true);
  }
  EXPECT_EQ(engine.plan(box, rstar_query({2, 2}, {45, 45}, GetParam())).status, Status::no_path);
  EXPECT_EQ(engine.plan(box, rstar_query({45, 45}, {2, 2}, GetParam())).status, Status::no_path);
}

TEST_P(RStarVariants, SameSeedSameResult) {
  const TestbedTask task = generate_testbed(TestbedType::rect, 3);
  Engine a;
  Engine b;
  for (std::uint64_t seed : {1u, 2u, 77u}) {
    const Query q = rstar_query(task.start, task.goal, GetParam(), seed);
    const auto r1 = a.plan(task.grid, q);
    b.plan(task.grid,
           rstar_query(task.start, task.goal, GetParam(), seed + 1000));  // disturb b's workspace
    const auto r2 = b.plan(task.grid, q);
    ASSERT_EQ(r1.status, Status::ok);
    EXPECT_EQ(r1.path, r2.path);
    EXPECT_EQ(r1.telemetry.cells, r2.telemetry.cells);
    EXPECT_EQ(r1.telemetry.expansions, r2.telemetry.expansions);
    EXPECT_EQ(r1.telemetry.local_searches, r2.telemetry.local_searches);
    EXPECT_EQ(r1.telemetry.local_expansions, r2.telemetry.local_expansions);
    EXPECT_EQ(r1.telemetry.avoid_labels, r2.telemetry.avoid_labels);
    EXPECT_EQ(r1.telemetry.cost, r2.telemetry.cost);
  }
  // The seed really drives the draws: five seeds give more than one distinct Γ.
  std::set<std::uint64_t> cells;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    cells.insert(
        a.plan(task.grid, rstar_query(task.start, task.goal, GetParam(), seed)).telemetry.cells);
  }
  EXPECT_GT(cells.size(), 1u);
}

TEST_P(RStarVariants, RespectsDeadlineCancelAndCap) {
  const TestbedTask task = generate_testbed(TestbedType::tetris, 5);
  Engine engine;
  const Query q = rstar_query(task.start, task.goal, GetParam());
  Budget past;
  past.deadline = std::chrono::steady_clock::now() - std::chrono::milliseconds(1);
  // The deadline is checked every few hundred expansions; a query that needs more must time out.
  auto r = engine.plan(task.grid, q, past);
  EXPECT_EQ(r.status, Status::timeout);
  EXPECT_TRUE(r.path.empty());
  std::stop_source stop;
  stop.request_stop();
  Budget cancelled;
  cancelled.stop = stop.get_token();
  EXPECT_EQ(engine.plan(task.grid, q, cancelled).status, Status::cancelled);
  Budget capped;
  capped.max_expansions = 200;
  r = engine.plan(task.grid, q, capped);
  EXPECT_EQ(r.status, Status::timeout);
  EXPECT_LE(r.telemetry.expansions + r.telemetry.local_expansions, 200u);
  EXPECT_EQ(engine.plan(task.grid, q).status, Status::ok);
}

TEST_P(RStarVariants, ReportsTheParametersUsed) {
  const TestbedTask task = generate_testbed(TestbedType::rect, 11);
  Engine engine;
  Query q = rstar_query(task.start, task.goal, GetParam());
  const auto r = engine.plan(task.grid, q);
  ASSERT_EQ(r.status, Status::ok);
  const Cost d = q.costs.dist(task.start, task.goal);
  EXPECT_EQ(r.telemetry.rstar.delta, d / 10);
  EXPECT_EQ(r.telemetry.rstar.k,
            std::max<std::int32_t>(10, static_cast<std::int32_t>(d / 10 / 20)));
  EXPECT_EQ(r.telemetry.rstar.m, d / 10 / 5);
  EXPECT_DOUBLE_EQ(r.telemetry.weight, 3.0);
  EXPECT_GT(r.telemetry.local_searches, 0u);
  EXPECT_GE(r.telemetry.local_searches, r.telemetry.avoid_labels);
  EXPECT_GT(r.telemetry.local_expansions, 0u);
}

// Start and goal 20 cells apart across a long wall: dist(s,g) underestimates the path about
// thirtyfold, Δ = dist/10 is two cells, and R* crawls. The tail-safe variant's work cap hands the
// query to weighted A*; the paper's variant must still find a path.
TEST_P(RStarVariants, AWallThatDefeatsTheHeuristic) {
  Grid g(300, 300);
  for (int y = 0; y < 290; ++y)
    g.set_blocked({150, y}, true);
  const Cell start{140, 10};
  const Cell goal{160, 10};
  Engine engine;
  Query astar;
  astar.start = start;
  astar.goal = goal;
  astar.algorithm = Algorithm::astar;
  const auto opt = engine.plan(g, astar);
  ASSERT_EQ(opt.status, Status::ok);
  const auto r = engine.plan(g, rstar_query(start, goal, GetParam()));
  ASSERT_EQ(r.status, Status::ok) << r.message;
  EXPECT_EQ(check_path(g, r.path, start, goal, DiagonalRule::no_corner_cutting), "");
  const auto v =
      test::judge_path(g, r.path, start, goal, CostModel::paper(), DiagonalRule::no_corner_cutting);
  EXPECT_TRUE(v.ok()) << v.error;
  EXPECT_DOUBLE_EQ(r.telemetry.cost, static_cast<double>(v.cost));
  if (GetParam() == RStarVariant::tail_safe) {
    EXPECT_NE(r.message.find("work cap"), std::string::npos) << r.message;
    EXPECT_LE(r.telemetry.cost, 3.0 * opt.telemetry.cost);
    // The cap is a quarter of the free cells; the finishing WA* adds its own expansions.
    EXPECT_LE(r.telemetry.expansions + r.telemetry.local_expansions,
              (g.cell_count() - g.blocked_count()) / 4 + opt.telemetry.expansions);
  } else {
    EXPECT_TRUE(r.message.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(Both, RStarVariants,
                         ::testing::Values(RStarVariant::tail_safe, RStarVariant::paper),
                         [](const auto& p) { return std::string(to_string(p.param)); });

// A seeded statistical record on the seed paper's testbed: R* with the bindings, 10 rectangle
// and 10 tetris grids × 5 seeds. Thresholds are set from measurement (see the comment on each);
// they guard against a regression in path quality, not against chance.
TEST(RStarStatistics, LengthWithinBoundsOnTheTestbed) {
  Engine engine;
  for (const RStarVariant v : {RStarVariant::tail_safe, RStarVariant::paper}) {
    // The paper's variant has a tail of seconds on tetris grids (see the benchmarks): its record
    // uses the rectangle grids.
    const bool paper = v == RStarVariant::paper;
    std::vector<double> ratios;
    for (const TestbedType type : {TestbedType::rect, TestbedType::tetris}) {
      if (paper && type == TestbedType::tetris) continue;
      for (std::uint64_t grid = 1; grid <= 10; ++grid) {
        const TestbedTask task = generate_testbed(type, grid);
        Query astar;
        astar.start = task.start;
        astar.goal = task.goal;
        astar.algorithm = Algorithm::astar;
        const auto opt = engine.plan(task.grid, astar);
        ASSERT_EQ(opt.status, Status::ok);
        for (std::uint64_t seed = 1; seed <= 5; ++seed) {
          const auto r = engine.plan(task.grid, rstar_query(task.start, task.goal, v, seed));
          ASSERT_EQ(r.status, Status::ok);
          ASSERT_EQ(
              check_path(task.grid, r.path, task.start, task.goal, DiagonalRule::no_corner_cutting),
              "");
          const auto checked =
              test::judge_path(task.grid, r.path, task.start, task.goal, CostModel::paper(),
                               DiagonalRule::no_corner_cutting);
          ASSERT_TRUE(checked.ok()) << checked.error;
          ASSERT_DOUBLE_EQ(r.telemetry.cost, static_cast<double>(checked.cost));
          ratios.push_back(r.telemetry.cost / opt.telemetry.cost);
        }
      }
    }
    const double mean =
        std::accumulate(ratios.begin(), ratios.end(), 0.0) / static_cast<double>(ratios.size());
    const double worst = *std::max_element(ratios.begin(), ratios.end());
    std::printf("R* %s on the testbed: mean cost/optimal %.4f, worst %.4f over %zu runs\n",
                std::string(to_string(v)).c_str(), mean, worst, ratios.size());
    // Measured on 2026-12-14 (100 runs each): tail_safe mean 1.098, worst 1.236; paper mean
    // 1.103, worst 1.221. The thresholds leave room for seeds, not for a regression.
    EXPECT_GE(mean, 1.0);
    EXPECT_LE(mean, 1.13);
    EXPECT_LE(worst, 1.5);
  }
}

}  // namespace
}  // namespace rstar::core
