// choose_goal and choose_start on hand-made grids, and against oracles written here (a brute-force
// nearest cell, a plain Dijkstra in doubles) on random grids.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "rstar/core/endpoints.hpp"

namespace rstar::core {
namespace {

// Grids from rows of text: '#' blocked, anything else free.
Grid grid_of(const std::vector<std::string>& rows) {
  Grid g(static_cast<std::int32_t>(rows[0].size()), static_cast<std::int32_t>(rows.size()));
  for (std::size_t y = 0; y < rows.size(); ++y) {
    for (std::size_t x = 0; x < rows[y].size(); ++x) {
      if (rows[y][x] == '#') g.set_blocked({static_cast<int>(x), static_cast<int>(y)}, true);
    }
  }
  return g;
}

// The test's own inflation: blocked if a raw-blocked cell lies within `radius` (Euclidean).
Grid inflate(const Grid& raw, double radius) {
  Grid out(raw.width(), raw.height());
  const int r = static_cast<int>(std::floor(radius));
  for (int y = 0; y < raw.height(); ++y) {
    for (int x = 0; x < raw.width(); ++x) {
      bool near = false;
      for (int dy = -r; dy <= r && !near; ++dy) {
        for (int dx = -r; dx <= r && !near; ++dx) {
          if (dx * dx + dy * dy > radius * radius) continue;
          const int xx = x + dx;
          const int yy = y + dy;
          if (xx >= 0 && yy >= 0 && xx < raw.width() && yy < raw.height() &&
              raw.is_blocked({xx, yy})) {
            near = true;
          }
        }
      }
      if (near) out.set_blocked({x, y}, true);
    }
  }
  return out;
}

TEST(ChooseGoal, KeepsAFreeGoal) {
  const Grid g(5, 5);
  const GoalChoice c = choose_goal(g, g, {2, 3}, 2.0);
  EXPECT_EQ(c.status, Status::ok);
  EXPECT_EQ(c.goal, (Cell{2, 3}));
  EXPECT_FALSE(c.replaced);
  EXPECT_EQ(c.moved, 0);
  EXPECT_TRUE(c.message.empty());
}

TEST(ChooseGoal, ReplacesAGoalInAnObstacleByTheNearestFreeCell) {
  const Grid raw = grid_of({
      "........",
      "........",
      "...##...",
      "...###..",
      "...###..",
      "........",
  });
  // Goal (4, 3): free cells at distance 1? (4,2) '#', (3,3) '#', (5,3) '#', (4,4) '#'. At √2:
  // (3,2) '#', (5,2) free → (5, 2), the only one at √2 ((3,4), (5,4) blocked).
  const GoalChoice c = choose_goal(raw, raw, {4, 3}, 1.5);
  EXPECT_EQ(c.status, Status::ok);
  EXPECT_EQ(c.goal, (Cell{5, 2}));
  EXPECT_TRUE(c.replaced);
  EXPECT_NEAR(c.moved, std::sqrt(2.0), 1e-12);
  EXPECT_NE(c.message.find("is blocked"), std::string::npos) << c.message;
}

TEST(ChooseGoal, NothingWithinToleranceIsInvalidWithAnActionableMessage) {
  const Grid raw = grid_of({
      ".....",
      ".###.",
      ".###.",
      ".###.",
      ".....",
  });
  const GoalChoice c = choose_goal(raw, raw, {2, 2}, 1.9);  // the ring at distance 2 is free
  EXPECT_EQ(c.status, Status::goal_invalid);
  EXPECT_EQ(c.goal, (Cell{2, 2}));
  EXPECT_NE(c.message.find("tolerance"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("raise the tolerance"), std::string::npos) << c.message;
  EXPECT_TRUE(c.candidates.empty());
  const GoalChoice at_two = choose_goal(raw, raw, {2, 2}, 2.0);
  EXPECT_EQ(at_two.status, Status::ok);
  EXPECT_EQ(at_two.goal, (Cell{2, 0}));  // four cells at distance 2: the smallest y
  // Tolerance 0 never moves a goal.
  EXPECT_EQ(choose_goal(raw, raw, {2, 2}, 0).status, Status::goal_invalid);
  // Outside the grid.
  const GoalChoice out = choose_goal(raw, raw, {7, 2}, 5);
  EXPECT_EQ(out.status, Status::goal_invalid);
  EXPECT_NE(out.message.find("outside"), std::string::npos);
}

TEST(ChooseGoal, TiesGoToSmallerYThenSmallerX) {
  // A 3 × 3 block around (5, 5): (5, 3), (3, 5), (7, 5), (5, 7) are all at distance 2.
  Grid raw(11, 11);
  for (int y = 4; y <= 6; ++y)
    for (int x = 4; x <= 6; ++x)
      raw.set_blocked({x, y}, true);
  EXPECT_EQ(choose_goal(raw, raw, {5, 5}, 2.0).goal, (Cell{5, 3}));
  raw.set_blocked({5, 3}, true);  // now (3, 5) and (7, 5) tie on y: the smaller x
  EXPECT_EQ(choose_goal(raw, raw, {5, 5}, 2.0).goal, (Cell{3, 5}));
}

TEST(ChooseGoal, AGoalInTheFootprintBandIsMovedOutOfIt) {
  Grid raw(9, 9);
  raw.set_blocked({4, 4}, true);
  const Grid inflated = inflate(raw, 1.5);  // (3..5, 3..5) blocked
  const GoalChoice c = choose_goal(raw, inflated, {4, 3}, 3);
  EXPECT_EQ(c.status, Status::ok);
  EXPECT_EQ(c.goal, (Cell{4, 2}));
  EXPECT_NE(c.message.find("footprint"), std::string::npos) << c.message;
}

TEST(ChooseGoal, ListsOneCandidatePerPieceNearestFirst) {
  // A wall through the disc: the pieces left and right of it are not connected inside the disc.
  const Grid raw = grid_of({
      "....#....",
      "....#....",
      "....#....",
      "...###...",
      "....#....",
      "....#....",
      "....#....",
  });
  const GoalChoice c = choose_goal(raw, raw, {4, 3}, 3);
  ASSERT_EQ(c.status, Status::ok);
  // Nearest free cells are (2, 3) and (6, 3) at 2, and (3, 2), (5, 2), (3, 4), (5, 4) at √2:
  // (3, 2) first (smallest y, then x), then the right piece's nearest, (5, 2).
  ASSERT_EQ(c.candidates.size(), 2u);
  EXPECT_EQ(c.candidates[0], (Cell{3, 2}));
  EXPECT_EQ(c.candidates[1], (Cell{5, 2}));
  EXPECT_EQ(choose_goal(raw, raw, {4, 3}, 3, DiagonalRule::no_corner_cutting, 1).candidates.size(),
            1u);
}

TEST(ChooseGoal, MatchesABruteForceNearestCellOnRandomGrids) {
  std::mt19937 rng(11);
  for (int k = 0; k < 300; ++k) {
    Grid raw(17, 13);
    std::bernoulli_distribution wall(0.2 + 0.02 * (k % 20));
    for (int y = 0; y < raw.height(); ++y)
      for (int x = 0; x < raw.width(); ++x)
        if (wall(rng)) raw.set_blocked({x, y}, true);
    const Grid inflated = inflate(raw, 1.0 + (k % 3) * 0.5);
    const Cell goal{static_cast<int>(rng() % 17), static_cast<int>(rng() % 13)};
    const double tol = (k % 7) * 0.9;
    const GoalChoice c = choose_goal(raw, inflated, goal, tol);
    // The oracle: scan all cells, keep the least (d², y, x) among inflated-free cells within tol.
    bool found = false;
    Cell best{};
    double best_d2 = 0;
    for (int y = 0; y < raw.height(); ++y) {
      for (int x = 0; x < raw.width(); ++x) {
        if (inflated.is_blocked({x, y})) continue;
        const double d2 = (x - goal.x) * (x - goal.x) + (y - goal.y) * (y - goal.y);
        if (d2 > tol * tol) continue;
        if (!found || d2 < best_d2) {  // row-major scan: the first of equal d² has least (y, x)
          found = true;
          best = {x, y};
          best_d2 = d2;
        }
      }
    }
    ASSERT_EQ(c.status, found ? Status::ok : Status::goal_invalid) << "grid " << k;
    if (found) {
      ASSERT_EQ(c.goal, best) << "grid " << k;
      EXPECT_NEAR(c.moved, std::sqrt(best_d2), 1e-12);
      EXPECT_EQ(c.candidates.front(), best);
    }
  }
}

TEST(ChooseGoal, RefusesABadTolerance) {
  const Grid g(3, 3);
  EXPECT_THROW(choose_goal(g, g, {1, 1}, -1), std::invalid_argument);
  EXPECT_THROW(choose_goal(g, g, {1, 1}, std::nan("")), std::invalid_argument);
  EXPECT_THROW(choose_goal(g, g, {1, 1}, INFINITY), std::invalid_argument);
  EXPECT_THROW(choose_goal(g, Grid(3, 4), {1, 1}, 1), std::invalid_argument);
}

TEST(ChooseStart, KeepsAFreeStartAndRefusesABlockedOne) {
  Grid raw(7, 7);
  raw.set_blocked({3, 3}, true);
  const Grid inflated = inflate(raw, 1.5);
  const StartChoice kept = choose_start(raw, inflated, {0, 0});
  EXPECT_EQ(kept.status, Status::ok);
  EXPECT_EQ(kept.start, (Cell{0, 0}));
  EXPECT_TRUE(kept.exit_path.empty());
  const StartChoice blocked = choose_start(raw, inflated, {3, 3});
  EXPECT_EQ(blocked.status, Status::start_invalid);
  EXPECT_NE(blocked.message.find("is blocked"), std::string::npos);
  EXPECT_EQ(choose_start(raw, inflated, {7, 0}).status, Status::start_invalid);
}

TEST(ChooseStart, LeavesTheBandByTheShortestWay) {
  // Raw obstacle at (3, 3) inflated by 1.5: the band is the 8 cells around it. From (3, 2) the way
  // out is one straight step up to (3, 1).
  Grid raw(7, 7);
  raw.set_blocked({3, 3}, true);
  const Grid inflated = inflate(raw, 1.5);
  const StartChoice c = choose_start(raw, inflated, {3, 2});
  ASSERT_EQ(c.status, Status::ok);
  EXPECT_EQ(c.start, (Cell{3, 1}));
  ASSERT_EQ(c.exit_path.size(), 2u);
  EXPECT_EQ(c.exit_path[0], (Cell{3, 2}));
  EXPECT_NEAR(c.exit_length, 1.0, 1e-9);
  // From the corner (2, 2): (1, 2) and (2, 1) at 1 tie; the smaller (y, x) is (2, 1).
  EXPECT_EQ(choose_start(raw, inflated, {2, 2}).start, (Cell{2, 1}));
  // with_exit prepends the exit without repeating the plan's first cell.
  const auto whole = with_exit(c, {{3, 1}, {3, 0}});
  ASSERT_EQ(whole.size(), 3u);
  EXPECT_EQ(whole[0], (Cell{3, 2}));
  EXPECT_EQ(whole[1], (Cell{3, 1}));
  EXPECT_EQ(whole[2], (Cell{3, 0}));
}

TEST(ChooseStart, ABandPocketWithNoWayOutIsInvalid) {
  // The start (2, 2) sits in a pocket walled in raw; every pocket cell is in the band.
  const Grid raw = grid_of({
      ".......",
      ".#####.",
      ".#...#.",
      ".#####.",
      ".......",
  });
  const Grid inflated = inflate(raw, 1.0);
  ASSERT_TRUE(inflated.is_blocked({2, 2}));
  const StartChoice c = choose_start(raw, inflated, {2, 2});
  EXPECT_EQ(c.status, Status::start_invalid);
  EXPECT_NE(c.message.find("no free cell can be reached"), std::string::npos) << c.message;
  EXPECT_EQ(c.expanded, 3u);  // the pocket's three cells and nothing beyond
}

// The oracle: Dijkstra in doubles from the start over raw-free cells, expanding band cells only,
// stopping at the first inflated-free cell; diagonal steps obey the rule on the raw grid.
double oracle_exit_length(const Grid& raw, const Grid& inflated, Cell s, bool strict) {
  const int w = raw.width();
  const int h = raw.height();
  std::vector<double> dist(static_cast<std::size_t>(w * h),
                           std::numeric_limits<double>::infinity());
  using E = std::pair<double, int>;
  std::priority_queue<E, std::vector<E>, std::greater<>> q;
  dist[static_cast<std::size_t>(s.y * w + s.x)] = 0;
  q.push({0, s.y * w + s.x});
  auto rf = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && raw.is_free({x, y}); };
  while (!q.empty()) {
    const auto [d, i] = q.top();
    q.pop();
    if (d > dist[static_cast<std::size_t>(i)]) continue;
    const int x = i % w;
    const int y = i / w;
    if (inflated.is_free({x, y})) return d;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !rf(x + dx, y + dy)) continue;
        if (dx != 0 && dy != 0) {
          const bool a = rf(x + dx, y);
          const bool b = rf(x, y + dy);
          if (strict ? !(a && b) : !(a || b)) continue;
        }
        const double nd = d + ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0);
        const int j = (y + dy) * w + x + dx;
        if (nd < dist[static_cast<std::size_t>(j)]) {
          dist[static_cast<std::size_t>(j)] = nd;
          q.push({nd, j});
        }
      }
    }
  }
  return -1;
}

TEST(ChooseStart, MatchesAnIndependentDijkstraOnRandomGrids) {
  std::mt19937 rng(5);
  int moved = 0;
  for (int k = 0; k < 400; ++k) {
    Grid raw(20, 15);
    std::bernoulli_distribution wall(0.1 + 0.01 * (k % 25));
    for (int y = 0; y < raw.height(); ++y)
      for (int x = 0; x < raw.width(); ++x)
        if (wall(rng)) raw.set_blocked({x, y}, true);
    const Grid inflated = inflate(raw, 1.0 + (k % 4) * 0.6);
    const auto rule = k % 2 == 0 ? DiagonalRule::no_corner_cutting : DiagonalRule::corner_cutting;
    const bool strict = rule == DiagonalRule::no_corner_cutting;
    // A start in the band when there is one.
    std::vector<Cell> band;
    for (int y = 0; y < raw.height(); ++y)
      for (int x = 0; x < raw.width(); ++x)
        if (raw.is_free({x, y}) && inflated.is_blocked({x, y})) band.push_back({x, y});
    if (band.empty()) continue;
    const Cell s = band[rng() % band.size()];
    const StartChoice c = choose_start(raw, inflated, s, rule);
    const double want = oracle_exit_length(raw, inflated, s, strict);
    if (want < 0) {
      EXPECT_EQ(c.status, Status::start_invalid) << "grid " << k;
      continue;
    }
    ++moved;
    ASSERT_EQ(c.status, Status::ok) << "grid " << k;
    EXPECT_NEAR(c.exit_length, want, 1e-5) << "grid " << k;
    // The exit path is a valid walk: from s, 8-adjacent, raw-free, rule obeyed, band cells then
    // one inflated-free cell, and its length is exit_length.
    ASSERT_GE(c.exit_path.size(), 2u);
    EXPECT_EQ(c.exit_path.front(), s);
    EXPECT_EQ(c.exit_path.back(), c.start);
    EXPECT_TRUE(inflated.is_free(c.start));
    double len = 0;
    for (std::size_t i = 1; i < c.exit_path.size(); ++i) {
      const Cell a = c.exit_path[i - 1];
      const Cell b = c.exit_path[i];
      const int dx = b.x - a.x;
      const int dy = b.y - a.y;
      ASSERT_TRUE(std::abs(dx) <= 1 && std::abs(dy) <= 1 && (dx != 0 || dy != 0));
      ASSERT_TRUE(raw.is_free(b));
      if (i + 1 < c.exit_path.size()) {
        ASSERT_TRUE(inflated.is_blocked(b)) << "grid " << k;
      }
      if (dx != 0 && dy != 0) {
        const bool p = raw.is_free({a.x + dx, a.y});
        const bool q = raw.is_free({a.x, a.y + dy});
        ASSERT_TRUE(strict ? (p && q) : (p || q)) << "grid " << k;
      }
      len += (dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0;
    }
    EXPECT_NEAR(len, c.exit_length, 1e-5);
  }
  EXPECT_GT(moved, 200);
}

}  // namespace
}  // namespace rstar::core
