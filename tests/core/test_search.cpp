// A* and weighted A*: exact values on hand-made grids, the Dijkstra oracle on thousands of
// generated grids, and every optimal length of the Moving AI scenario files.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "rstar/core/map_io.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/rng.hpp"
#include "test_support.hpp"

namespace rstar::core {
namespace {

Grid from_rows(const std::vector<std::string>& rows) {
  Grid g(static_cast<std::int32_t>(rows[0].size()), static_cast<std::int32_t>(rows.size()));
  for (std::size_t y = 0; y < rows.size(); ++y) {
    for (std::size_t x = 0; x < rows[y].size(); ++x) {
      if (rows[y][x] == '@') g.set_blocked({static_cast<int>(x), static_cast<int>(y)}, true);
    }
  }
  return g;
}

Query query(Cell s, Cell g, Algorithm a = Algorithm::astar) {
  Query q;
  q.start = s;
  q.goal = g;
  q.algorithm = a;
  return q;
}

TEST(AStar, StraightAndDiagonalCosts) {
  Engine engine;
  const Grid g(10, 10);
  auto r = engine.plan(g, query({0, 0}, {9, 0}));
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_EQ(r.telemetry.cost, 90);
  EXPECT_EQ(r.path.size(), 10u);
  EXPECT_DOUBLE_EQ(r.telemetry.length, 9.0);
  r = engine.plan(g, query({0, 0}, {9, 9}));
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_EQ(r.telemetry.cost, 9 * 14);
  EXPECT_NEAR(r.telemetry.length, 9 * std::sqrt(2.0), 1e-12);
  r = engine.plan(g, query({0, 0}, {9, 4}));
  EXPECT_EQ(r.telemetry.cost, 4 * 14 + 5 * 10);
  EXPECT_EQ(check_path(g, r.path, {0, 0}, {9, 4}, DiagonalRule::no_corner_cutting), "");
}

TEST(AStar, CornerCuttingRule) {
  // From (0,0) to (1,1) past a block at (1,0): no corner cutting needs 2 straight steps.
  const Grid g = from_rows({".@.", "...", "..."});
  Engine engine;
  Query q = query({0, 0}, {1, 1});
  auto r = engine.plan(g, q);
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_EQ(r.telemetry.cost, 20);
  q.diagonal = DiagonalRule::corner_cutting;
  r = engine.plan(g, q);
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_EQ(r.telemetry.cost, 14);
  EXPECT_EQ(check_path(g, r.path, q.start, q.goal, DiagonalRule::corner_cutting), "");
  EXPECT_NE(check_path(g, r.path, q.start, q.goal, DiagonalRule::no_corner_cutting), "");
}

TEST(AStar, NeverSqueezesBetweenDiagonalBlocks) {
  const Grid g = from_rows({".@", "@."});
  Engine engine;
  Query q = query({0, 0}, {1, 1});
  q.diagonal = DiagonalRule::corner_cutting;
  EXPECT_EQ(engine.plan(g, q).status, Status::no_path);
}

TEST(AStar, DetourAroundAWall) {
  const Grid g = from_rows({".....", ".@@@.", "...@.", "@@.@.", "....."});
  Engine engine;
  const auto r = engine.plan(g, query({0, 2}, {4, 2}));
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_EQ(r.telemetry.cost, test::dijkstra_cost(g, {0, 2}, {4, 2}, CostModel::paper(),
                                                  DiagonalRule::no_corner_cutting));
  EXPECT_EQ(r.telemetry.cost, 80);
}

TEST(AStar, StatusesForBadQueries) {
  Grid g(4, 4);
  g.set_blocked({1, 1}, true);
  Engine engine;
  EXPECT_EQ(engine.plan(g, query({1, 1}, {3, 3})).status, Status::start_invalid);
  EXPECT_EQ(engine.plan(g, query({-1, 0}, {3, 3})).status, Status::start_invalid);
  EXPECT_EQ(engine.plan(g, query({0, 0}, {1, 1})).status, Status::goal_invalid);
  EXPECT_EQ(engine.plan(g, query({0, 0}, {4, 0})).status, Status::goal_invalid);
  Query q = query({0, 0}, {3, 3});
  q.weight = 0.5;
  auto r = engine.plan(g, q);
  EXPECT_EQ(r.status, Status::invalid_params);
  EXPECT_NE(r.message.find("weight"), std::string::npos);
  q.weight = 2;  // A* takes no weight
  EXPECT_EQ(engine.plan(g, q).status, Status::invalid_params);
  q = query({2, 2}, {2, 2});
  r = engine.plan(g, q);
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_EQ(r.path.size(), 1u);
}

TEST(AStar, NoPathAcrossAWall) {
  Grid g(9, 9);
  for (int y = 0; y < 9; ++y)
    g.set_blocked({4, y}, true);
  Engine engine;
  for (Algorithm a : {Algorithm::astar, Algorithm::wastar}) {
    const auto r = engine.plan(g, query({0, 4}, {8, 4}, a));
    EXPECT_EQ(r.status, Status::no_path);
    EXPECT_EQ(r.telemetry.cells, 36u);  // the whole left side, and nothing else
  }
}

TEST(AStar, BudgetAndStop) {
  const Grid g(300, 300);
  Engine engine;
  Budget past;
  past.deadline = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  auto r = engine.plan(g, query({0, 0}, {299, 150}), past);
  EXPECT_EQ(r.status, Status::timeout);
  std::stop_source stop;
  stop.request_stop();
  Budget cancelled;
  cancelled.stop = stop.get_token();
  EXPECT_EQ(engine.plan(g, query({0, 0}, {299, 150}), cancelled).status, Status::cancelled);
  Budget capped;
  capped.max_expansions = 50;
  r = engine.plan(g, query({0, 0}, {299, 150}), capped);
  EXPECT_EQ(r.status, Status::timeout);
  EXPECT_LE(r.telemetry.expansions, 50u);
  // The engine is reusable after an interrupted search.
  EXPECT_EQ(engine.plan(g, query({0, 0}, {299, 150})).status, Status::ok);
}

using test::random_free;
using test::random_grid;

// A* against the Dijkstra oracle: 10,000 random grids, each under both cost models and both
// diagonal rules.
TEST(AStar, MatchesDijkstraOnTenThousandRandomGrids) {
  Rng rng(2024);
  Engine engine;
  int solved = 0;
  int unreachable = 0;
  for (int i = 0; i < 10000; ++i) {
    const Grid g =
        random_grid(rng, rng.between(2, 24), rng.between(2, 24), 0.1 + 0.3 * rng.uniform());
    if (g.blocked_count() + 2 > g.cell_count()) continue;
    Query q = query(random_free(rng, g), random_free(rng, g));
    for (const CostModel costs : {CostModel::paper(), CostModel::octile()}) {
      for (const DiagonalRule rule :
           {DiagonalRule::no_corner_cutting, DiagonalRule::corner_cutting}) {
        q.costs = costs;
        q.diagonal = rule;
        const auto r = engine.plan(g, q);
        const auto expected = test::dijkstra_cost(g, q.start, q.goal, costs, rule);
        if (!expected) {
          ASSERT_EQ(r.status, Status::no_path) << "grid " << i;
          ++unreachable;
          continue;
        }
        ASSERT_EQ(r.status, Status::ok) << "grid " << i;
        // The returned path, judged and costed by the independent oracle, is a shortest one; the
        // reported cost is that path's.
        const auto v = test::judge_path(g, r.path, q.start, q.goal, costs, rule);
        ASSERT_TRUE(v.ok()) << "grid " << i << ": " << v.error;
        ASSERT_EQ(v.cost, *expected) << "grid " << i;
        ASSERT_DOUBLE_EQ(r.telemetry.cost, costs.to_units(v.cost)) << "grid " << i;
        ASSERT_EQ(check_path(g, r.path, q.start, q.goal, rule), "") << "grid " << i;
        ++solved;
      }
    }
  }
  EXPECT_GT(solved, 20000);
  EXPECT_GT(unreachable, 1000);
}

TEST(WeightedAStar, WithinWeightTimesOptimal) {
  Rng rng(7);
  Engine engine;
  int strictly_worse = 0;
  for (int i = 0; i < 3000; ++i) {
    const Grid g = random_grid(rng, 40, 40, 0.3);
    Query q = query(random_free(rng, g), random_free(rng, g), Algorithm::wastar);
    for (const double w : {1.5, 3.0, 5.0}) {
      q.weight = w;
      const auto r = engine.plan(g, q);
      const auto opt = test::dijkstra_cost(g, q.start, q.goal, q.costs, q.diagonal);
      if (!opt) {
        ASSERT_EQ(r.status, Status::no_path);
        continue;
      }
      ASSERT_EQ(r.status, Status::ok);
      const auto v = test::judge_path(g, r.path, q.start, q.goal, q.costs, q.diagonal);
      ASSERT_TRUE(v.ok()) << "grid " << i << " w " << w << ": " << v.error;
      ASSERT_GE(v.cost, *opt) << "grid " << i << " w " << w;
      ASSERT_LE(static_cast<double>(v.cost), w * static_cast<double>(*opt)) << "grid " << i;
      ASSERT_DOUBLE_EQ(r.telemetry.cost, q.costs.to_units(v.cost)) << "grid " << i << " w " << w;
      ASSERT_LE(r.telemetry.cost, w * static_cast<double>(*opt)) << "grid " << i << " w " << w;
      ASSERT_EQ(check_path(g, r.path, q.start, q.goal, q.diagonal), "");
      ASSERT_DOUBLE_EQ(r.telemetry.weight, w);
      strictly_worse += r.telemetry.cost > static_cast<double>(*opt);
    }
  }
  EXPECT_GT(strictly_worse, 0);  // the weight is really applied
}

// Every line of every Moving AI scenario file, with octile costs and no corner cutting.
// RSTAR_SCEN_STRIDE=N checks every N-th line (the sanitizer build uses it to stay in CI's time).
class MovingAiScenarios : public ::testing::TestWithParam<const char*> {};

TEST_P(MovingAiScenarios, AStarReproducesEveryOptimalLength) {
  const auto dir = test::maps_dir();
  if (!dir) GTEST_SKIP() << "needs ../shared/maps (RSTAR_MAPS_DIR); not found";
  const std::filesystem::path map = *dir / "movingai" / GetParam();
  const Grid grid = read_movingai_map(map);
  const auto problems = read_movingai_scen(map.string() + ".scen");
  ASSERT_FALSE(problems.empty());
  const char* stride_env = std::getenv("RSTAR_SCEN_STRIDE");
  const std::size_t stride = stride_env ? std::max(1, std::atoi(stride_env)) : 1;
  Engine engine;
  std::size_t checked = 0;
  for (std::size_t i = 0; i < problems.size(); i += stride) {
    const auto& p = problems[i];
    Query q = query(p.start, p.goal);
    q.costs = CostModel::octile();
    const auto r = engine.plan(grid, q);
    ASSERT_EQ(r.status, Status::ok) << GetParam() << " line " << i;
    ASSERT_NEAR(r.telemetry.length, p.optimal_length, 1e-4) << GetParam() << " line " << i;
    const auto v = test::judge_path(grid, r.path, p.start, p.goal, q.costs, q.diagonal);
    ASSERT_TRUE(v.ok()) << GetParam() << " line " << i << ": " << v.error;
    ASSERT_NEAR(v.length, p.optimal_length, 1e-4) << GetParam() << " line " << i;
    ASSERT_EQ(check_path(grid, r.path, p.start, p.goal, q.diagonal), "")
        << GetParam() << " line " << i;
    ++checked;
  }
  EXPECT_EQ(checked, (problems.size() + stride - 1) / stride);
}

// Weighted A* and R* on every 50th line (every 350th with RSTAR_SCEN_STRIDE=7): each path is
// judged by the independent oracle, and its length is no shorter than Moving AI's optimum (and,
// for WA*, within its weight of it).
TEST_P(MovingAiScenarios, EveryPlannerReturnsAValidPathNoShorterThanTheOptimum) {
  const auto dir = test::maps_dir();
  if (!dir) GTEST_SKIP() << "needs ../shared/maps (RSTAR_MAPS_DIR); not found";
  const std::filesystem::path map = *dir / "movingai" / GetParam();
  const Grid grid = read_movingai_map(map);
  const auto problems = read_movingai_scen(map.string() + ".scen");
  ASSERT_FALSE(problems.empty());
  const char* stride_env = std::getenv("RSTAR_SCEN_STRIDE");
  const std::size_t stride = 50 * (stride_env ? std::max(1, std::atoi(stride_env)) : 1);
  Engine engine;
  std::size_t checked = 0;
  for (std::size_t i = 0; i < problems.size(); i += stride) {
    const auto& p = problems[i];
    for (const Algorithm a : {Algorithm::wastar, Algorithm::rstar}) {
      Query q = query(p.start, p.goal, a);
      q.costs = CostModel::octile();
      q.weight = 2.0;
      const auto r = engine.plan(grid, q);
      ASSERT_EQ(r.status, Status::ok) << GetParam() << " line " << i << " " << to_string(a);
      const auto v = test::judge_path(grid, r.path, p.start, p.goal, q.costs, q.diagonal);
      ASSERT_TRUE(v.ok()) << GetParam() << " line " << i << " " << to_string(a) << ": " << v.error;
      ASSERT_GE(v.length, p.optimal_length - 1e-4) << GetParam() << " line " << i;
      if (a == Algorithm::wastar) {
        ASSERT_LE(v.length, 2.0 * p.optimal_length + 1e-4) << GetParam() << " line " << i;
      }
      ASSERT_NEAR(r.telemetry.cost, q.costs.to_units(v.cost), 1e-9) << GetParam() << " line " << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 0u);
}

INSTANTIATE_TEST_SUITE_P(AllMaps, MovingAiScenarios,
                         ::testing::Values("street/Berlin_0_512.map", "street/Boston_0_512.map",
                                           "street/Paris_1_512.map", "street/Berlin_0_256.map",
                                           "street/Denver_2_256.map", "maze/maze512-1-0.map",
                                           "random/random512-10-0.map", "room/8room_000.map",
                                           "dao/arena2.map"),
                         [](const auto& p) {
                           std::string name = std::filesystem::path(p.param).stem().string();
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace rstar::core
