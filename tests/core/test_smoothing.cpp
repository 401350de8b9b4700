// smooth_path and line_of_sight, judged by a checker written here: each segment is sampled at
// steps of at most 0.01 cell and every sampled cell must be free, and every grid corner the
// segment runs through is checked against the diagonal rule. No code is shared with core/src.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "rstar/core/planner.hpp"
#include "rstar/core/smoothing.hpp"

namespace rstar::core {
namespace {

// Cell (x, y) is the square [x, x+1) × [y, y+1); its centre is (x + 0.5, y + 0.5).
std::string segment_fault(const Grid& g, Cell a, Cell b, bool strict) {
  const double ax = a.x + 0.5;
  const double ay = a.y + 0.5;
  const double bx = b.x + 0.5;
  const double by = b.y + 0.5;
  const double len = std::hypot(bx - ax, by - ay);
  const int steps = std::max(1, static_cast<int>(std::ceil(len / 0.01)));
  for (int k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / steps;
    const double x = ax + t * (bx - ax);
    const double y = ay + t * (by - ay);
    // A sample on a grid corner belongs to the corner check below.
    if (std::abs(x - std::round(x)) < 1e-9 && std::abs(y - std::round(y)) < 1e-9) continue;
    const Cell c{static_cast<int>(std::floor(x)), static_cast<int>(std::floor(y))};
    if (!g.is_free(c)) {
      return "segment (" + std::to_string(a.x) + "," + std::to_string(a.y) + ")-(" +
             std::to_string(b.x) + "," + std::to_string(b.y) + ") passes blocked cell (" +
             std::to_string(c.x) + "," + std::to_string(c.y) + ")";
    }
  }
  // Grid corners (X, Y) exactly on the segment: in doubled integer coordinates the segment runs
  // from (2ax+1, 2ay+1) to (2bx+1, 2by+1) and the corner is (2X, 2Y).
  const long long px = 2LL * a.x + 1, py = 2LL * a.y + 1, qx = 2LL * b.x + 1, qy = 2LL * b.y + 1;
  for (int X = std::min(a.x, b.x); X <= std::max(a.x, b.x) + 1; ++X) {
    for (int Y = std::min(a.y, b.y); Y <= std::max(a.y, b.y) + 1; ++Y) {
      const long long cx = 2LL * X, cy = 2LL * Y;
      if ((qx - px) * (cy - py) - (qy - py) * (cx - px) != 0) continue;
      if (cx < std::min(px, qx) || cx > std::max(px, qx) || cy < std::min(py, qy) ||
          cy > std::max(py, qy)) {
        continue;
      }
      // The four cells around the corner; the segment crosses two diagonal ones, the other two it
      // touches. Which pair it crosses follows from its direction's signs.
      const bool same_sign = (qx - px) * (qy - py) > 0;
      const Cell t1 = same_sign ? Cell{X, Y - 1} : Cell{X - 1, Y - 1};
      const Cell t2 = same_sign ? Cell{X - 1, Y} : Cell{X, Y};
      const bool f1 = g.is_free(t1);
      const bool f2 = g.is_free(t2);
      if (strict ? !(f1 && f2) : !(f1 || f2)) {
        return "segment (" + std::to_string(a.x) + "," + std::to_string(a.y) + ")-(" +
               std::to_string(b.x) + "," + std::to_string(b.y) + ") breaks the rule at corner (" +
               std::to_string(X) + "," + std::to_string(Y) + ")";
      }
    }
  }
  return {};
}

double polyline_length(const std::vector<Cell>& p) {
  double len = 0;
  for (std::size_t i = 1; i < p.size(); ++i)
    len += std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
  return len;
}

SmoothingOptions with_rule(DiagonalRule rule) {
  SmoothingOptions o;
  o.diagonal = rule;
  return o;
}

TEST(Smoothing, AStaircaseOnAnOpenGridBecomesOneSegment) {
  const Grid g(10, 10);
  const std::vector<Cell> stairs = {{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}, {3, 2}, {3, 3}};
  const SmoothedPath s = smooth_path(g, stairs);
  ASSERT_EQ(s.waypoints.size(), 2u);
  EXPECT_EQ(s.waypoints[0], (Cell{0, 0}));
  EXPECT_EQ(s.waypoints[1], (Cell{3, 3}));
  EXPECT_NEAR(s.length, 3 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(s.input_length, 6.0, 1e-12);
  EXPECT_TRUE(s.complete);
  // The dense form runs through the corners diagonally: (0,0), (1,1), (2,2), (3,3).
  ASSERT_EQ(s.dense.size(), 4u);
  EXPECT_EQ(s.dense[2], (Cell{2, 2}));
}

TEST(Smoothing, AnAStarPathOnAnOpenGridBecomesTheStraightLine) {
  const Grid g(40, 30);
  Engine engine;
  Query q;
  q.start = {1, 2};
  q.goal = {37, 19};
  q.algorithm = Algorithm::astar;
  q.costs = CostModel::octile();
  const PlanResult r = engine.plan(g, q);
  ASSERT_EQ(r.status, Status::ok);
  const SmoothedPath s = smooth_path(g, r.path);
  ASSERT_EQ(s.waypoints.size(), 2u);
  EXPECT_NEAR(s.length, std::hypot(36.0, 17.0), 1e-9);
  EXPECT_EQ(check_path(g, s.dense, q.start, q.goal, q.diagonal), "");
}

TEST(Smoothing, NeverSqueezesBetweenTwoTouchingObstacles) {
  // (2, 1) and (1, 2) touch at the corner (2, 2), which the segment (0,0)-(3,3) runs through.
  Grid g(5, 5);
  g.set_blocked({2, 1}, true);
  g.set_blocked({1, 2}, true);
  EXPECT_FALSE(line_of_sight(g, {0, 0}, {3, 3}, DiagonalRule::no_corner_cutting));
  EXPECT_FALSE(line_of_sight(g, {0, 0}, {3, 3}, DiagonalRule::corner_cutting));
  EXPECT_FALSE(line_of_sight(g, {1, 1}, {2, 2}, DiagonalRule::corner_cutting));
  // The other diagonal through that corner crosses the blocked cells themselves.
  EXPECT_FALSE(line_of_sight(g, {3, 0}, {0, 3}, DiagonalRule::corner_cutting));
}

TEST(Smoothing, CornerCuttingFollowsTheRule) {
  // One blocked cell (2, 1) beside the corner (2, 2) of the segment (0,0)-(3,3).
  Grid g(5, 5);
  g.set_blocked({2, 1}, true);
  EXPECT_FALSE(line_of_sight(g, {0, 0}, {3, 3}, DiagonalRule::no_corner_cutting));
  EXPECT_TRUE(line_of_sight(g, {0, 0}, {3, 3}, DiagonalRule::corner_cutting));
  // A path around the corner is smoothed across it only when corner cutting is allowed.
  const std::vector<Cell> around = {{0, 0}, {1, 1}, {1, 2}, {2, 2}, {3, 3}};
  EXPECT_EQ(smooth_path(g, around, with_rule(DiagonalRule::corner_cutting)).waypoints.size(), 2u);
  const SmoothedPath strict = smooth_path(g, around, with_rule(DiagonalRule::no_corner_cutting));
  EXPECT_GT(strict.waypoints.size(), 2u);
  for (std::size_t i = 1; i < strict.waypoints.size(); ++i) {
    EXPECT_EQ(segment_fault(g, strict.waypoints[i - 1], strict.waypoints[i], true), "");
  }
  // A segment that passes near a blocked cell without touching it: (0,0)-(4,1) crosses row 1 at
  // x = 2.5 (cells (0,0), (1,0), (2,0), (2,1), (3,1), (4,1)), so (1, 1) blocked does not matter.
  Grid h(6, 3);
  h.set_blocked({1, 1}, true);
  EXPECT_TRUE(line_of_sight(h, {0, 0}, {4, 1}, DiagonalRule::no_corner_cutting));
  h.set_blocked({2, 1}, true);
  EXPECT_FALSE(line_of_sight(h, {0, 0}, {4, 1}, DiagonalRule::no_corner_cutting));
}

TEST(Smoothing, AShortcutMayNotRaiseThePathsCost) {
  // A costly strip on row 2, x = 3..6. The input goes around it along row 0; the straight line
  // (0,2)-(9,2) would cross the strip.
  const Grid g(10, 5);
  CellCosts costs(10, 5);
  for (int x = 3; x <= 6; ++x)
    costs.set({x, 2}, 100);
  std::vector<Cell> around = {{0, 2}, {1, 1}, {2, 0}};
  for (int x = 3; x <= 7; ++x)
    around.push_back({x, 0});
  around.push_back({8, 1});
  around.push_back({9, 2});
  EXPECT_EQ(smooth_path(g, around).waypoints.size(), 2u);  // without costs: straight
  SmoothingOptions o;
  o.cell_costs = &costs;
  const SmoothedPath s = smooth_path(g, around, o);
  EXPECT_EQ(s.input_cost, 0);
  EXPECT_EQ(s.cost, 0);
  EXPECT_GT(s.waypoints.size(), 2u);
  EXPECT_LE(s.length, s.input_length);
  for (const Cell c : s.dense)
    EXPECT_EQ(costs.at(c), 0);
  // The cost of a straight step is half of each cell's: (0,2)-(1,2) with costs 10 and 30 is 20.
  CellCosts two(10, 5);
  two.set({0, 2}, 10);
  two.set({1, 2}, 30);
  o.cell_costs = &two;
  const std::vector<Cell> step = {{0, 2}, {1, 2}};
  EXPECT_NEAR(smooth_path(g, step, o).cost, 20.0, 1e-12);
  const CellCosts wrong(3, 1);
  o.cell_costs = &wrong;
  EXPECT_THROW(smooth_path(g, step, o), std::invalid_argument);
}

TEST(Smoothing, BlockedInputCellsAreKeptAsTheyAre) {
  // A path whose first two cells are blocked in this grid (an exit from the footprint band, planned
  // on the raw grid): no shortcut leaves them; from (2, 0) on, the rest is one straight segment.
  Grid g(10, 3);
  g.set_blocked({0, 0}, true);
  g.set_blocked({1, 0}, true);
  std::vector<Cell> path;
  for (int x = 0; x < 10; ++x)
    path.push_back({x, x < 3 ? 0 : 1});
  path[3] = {3, 1};
  const SmoothedPath s = smooth_path(g, path);
  ASSERT_EQ(s.waypoints.size(), 4u);
  EXPECT_EQ(s.waypoints[0], (Cell{0, 0}));
  EXPECT_EQ(s.waypoints[1], (Cell{1, 0}));
  EXPECT_EQ(s.waypoints[2], (Cell{2, 0}));
  EXPECT_EQ(s.waypoints[3], (Cell{9, 1}));
}

TEST(Smoothing, EmptyAndOneCellPaths) {
  const Grid g(3, 3);
  EXPECT_TRUE(smooth_path(g, std::vector<Cell>{}).waypoints.empty());
  const std::vector<Cell> one = {{1, 1}};
  const SmoothedPath s = smooth_path(g, one);
  ASSERT_EQ(s.waypoints.size(), 1u);
  EXPECT_EQ(s.length, 0);
  EXPECT_EQ(s.dense.size(), 1u);
}

TEST(Smoothing, AWorkCapStopsEarlyAndKeepsTheRestAsItIs) {
  const Grid g(60, 60);
  std::vector<Cell> stairs;
  for (int i = 0; i < 50; ++i) {
    stairs.push_back({i, i});
    stairs.push_back({i + 1, i});
  }
  SmoothingOptions o;
  o.max_cells_checked = 40;
  const SmoothedPath s = smooth_path(g, stairs, o);
  EXPECT_FALSE(s.complete);
  EXPECT_LE(s.length, s.input_length + 1e-9);
  EXPECT_EQ(s.waypoints.back(), stairs.back());
  EXPECT_EQ(check_path(g, s.dense, stairs.front(), stairs.back(), DiagonalRule::no_corner_cutting),
            "");
}

TEST(Smoothing, RandomGridsWithAStarPathsAreSmoothedSafely) {
  std::mt19937 rng(3);
  Engine engine;
  int smoothed = 0;
  for (int k = 0; k < 300; ++k) {
    const int w = 20 + static_cast<int>(rng() % 40);
    const int h = 20 + static_cast<int>(rng() % 40);
    Grid g(w, h);
    std::bernoulli_distribution wall(0.05 + 0.01 * (k % 30));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (wall(rng)) g.set_blocked({x, y}, true);
    // A few rectangles so that long walls and diagonal squeezes occur.
    for (int r = 0; r < 4; ++r) {
      const int x0 = static_cast<int>(rng() % w), y0 = static_cast<int>(rng() % h);
      for (int y = y0; y < std::min(h, y0 + 1 + static_cast<int>(rng() % 6)); ++y)
        for (int x = x0; x < std::min(w, x0 + 1 + static_cast<int>(rng() % 6)); ++x)
          g.set_blocked({x, y}, true);
    }
    const Cell s{static_cast<int>(rng() % w), static_cast<int>(rng() % h)};
    const Cell t{static_cast<int>(rng() % w), static_cast<int>(rng() % h)};
    if (g.is_blocked(s) || g.is_blocked(t)) continue;
    const auto rule = k % 2 == 0 ? DiagonalRule::no_corner_cutting : DiagonalRule::corner_cutting;
    Query q;
    q.start = s;
    q.goal = t;
    q.algorithm = Algorithm::astar;
    q.costs = CostModel::octile();
    q.diagonal = rule;
    const PlanResult r = engine.plan(g, q);
    if (r.status != Status::ok) continue;
    const SmoothedPath sm = smooth_path(g, r.path, with_rule(rule));
    ++smoothed;
    ASSERT_TRUE(sm.complete);
    ASSERT_EQ(sm.waypoints.front(), s);
    ASSERT_EQ(sm.waypoints.back(), t);
    const bool strict = rule == DiagonalRule::no_corner_cutting;
    for (std::size_t i = 1; i < sm.waypoints.size(); ++i) {
      ASSERT_EQ(segment_fault(g, sm.waypoints[i - 1], sm.waypoints[i], strict), "") << "grid " << k;
    }
    const double input = polyline_length(r.path);
    EXPECT_NEAR(sm.input_length, input, 1e-9);
    EXPECT_NEAR(sm.length, polyline_length(sm.waypoints), 1e-9);
    EXPECT_LE(sm.length, input + 1e-9) << "grid " << k;
    // The octile distance is a lower bound on no path, but the Euclidean one is.
    EXPECT_GE(sm.length, std::hypot(t.x - s.x, t.y - s.y) - 1e-9);
    EXPECT_EQ(check_path(g, sm.dense, s, t, rule), "") << "grid " << k;
  }
  EXPECT_GT(smoothed, 150);
}

TEST(Smoothing, LineOfSightAgreesWithTheCheckerOnRandomSegments) {
  std::mt19937 rng(9);
  int seen = 0;
  int blocked = 0;
  for (int k = 0; k < 3000; ++k) {
    Grid g(12, 12);
    std::bernoulli_distribution wall(0.08);
    for (int y = 0; y < 12; ++y)
      for (int x = 0; x < 12; ++x)
        if (wall(rng)) g.set_blocked({x, y}, true);
    const Cell a{static_cast<int>(rng() % 12), static_cast<int>(rng() % 12)};
    // Diagonals and other lines through corners are common on purpose.
    const int d = static_cast<int>(rng() % 12);
    Cell b = k % 3 == 0   ? Cell{a.x + d, a.y + d}
             : k % 3 == 1 ? Cell{a.x + 2 * (d / 2), a.y - (d / 2)}
                          : Cell{static_cast<int>(rng() % 12), static_cast<int>(rng() % 12)};
    if (!g.in_bounds(b) || g.is_blocked(a) || g.is_blocked(b)) continue;
    for (const auto rule : {DiagonalRule::no_corner_cutting, DiagonalRule::corner_cutting}) {
      const bool strict = rule == DiagonalRule::no_corner_cutting;
      const bool want = segment_fault(g, a, b, strict).empty();
      ASSERT_EQ(line_of_sight(g, a, b, rule), want)
          << "(" << a.x << "," << a.y << ")-(" << b.x << "," << b.y << ") strict " << strict;
      ++seen;
      blocked += want ? 0 : 1;
    }
  }
  EXPECT_GT(seen, 2000);
  EXPECT_GT(blocked, 200);
}

}  // namespace
}  // namespace rstar::core
