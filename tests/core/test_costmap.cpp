// The footprint and the cost layer (core/costmap.hpp): the distance transform and inflate against
// brute force on random grids of many shapes, inflation costs against values worked by hand, and
// occupancy costs against the documented linear map.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "rstar/core/costmap.hpp"
#include "rstar/core/rng.hpp"

namespace rstar::core {
namespace {

Grid random_grid(Rng& rng, std::int32_t w, std::int32_t h, double density) {
  Grid g(w, h);
  for (std::int32_t y = 0; y < h; ++y) {
    for (std::int32_t x = 0; x < w; ++x) {
      if (rng.uniform() < density) g.set_blocked({x, y}, true);
    }
  }
  return g;
}

/// The squared distance to the nearest blocked cell by looking at every one; -1 when none.
std::int64_t brute_squared(const Grid& g, Cell c) {
  std::int64_t best = -1;
  for (std::int32_t y = 0; y < g.height(); ++y) {
    for (std::int32_t x = 0; x < g.width(); ++x) {
      if (!g.is_blocked({x, y})) continue;
      const std::int64_t dx = x - c.x;
      const std::int64_t dy = y - c.y;
      const std::int64_t d = dx * dx + dy * dy;
      if (best < 0 || d < best) best = d;
    }
  }
  return best;
}

struct Shape {
  std::int32_t w;
  std::int32_t h;
};

const std::vector<Shape>& shapes() {
  static const std::vector<Shape> s = {{1, 1},  {1, 2},   {2, 1},  {1, 37},  {41, 1},
                                       {2, 2},  {3, 7},   {7, 3},  {16, 16}, {5, 31},
                                       {33, 9}, {40, 40}, {64, 3}, {1, 64},  {23, 29}};
  return s;
}

TEST(DistanceField, MatchesBruteForceOnRandomGrids) {
  Rng rng(2026'12'20);
  int grids = 0;
  for (const Shape s : shapes()) {
    for (const double density : {0.0, 0.002, 0.02, 0.1, 0.3, 0.7, 1.0}) {
      for (int rep = 0; rep < 3; ++rep) {
        const Grid g = random_grid(rng, s.w, s.h, density);
        const DistanceField f = distance_field(g);
        ASSERT_EQ(f.width(), s.w);
        ASSERT_EQ(f.height(), s.h);
        for (std::int32_t y = 0; y < s.h; ++y) {
          for (std::int32_t x = 0; x < s.w; ++x) {
            const std::int64_t want = brute_squared(g, {x, y});
            if (want < 0) {
              ASSERT_EQ(f.squared({x, y}), DistanceField::kNoObstacle) << s.w << "x" << s.h;
              ASSERT_TRUE(std::isinf(f.distance({x, y})));
            } else {
              ASSERT_EQ(f.squared({x, y}), static_cast<std::uint32_t>(want))
                  << s.w << "x" << s.h << " density " << density << " at " << x << "," << y;
              ASSERT_DOUBLE_EQ(f.distance({x, y}), std::sqrt(static_cast<double>(want)));
            }
          }
        }
        ++grids;
      }
    }
  }
  EXPECT_EQ(grids, static_cast<int>(shapes().size()) * 7 * 3);
}

TEST(DistanceField, ExactOnHandMadeCases) {
  // One obstacle in a corner of a 5 × 4 grid: the far corner is 4² + 3² = 25 away.
  Grid g(5, 4);
  g.set_blocked({0, 0}, true);
  const DistanceField f = distance_field(g);
  EXPECT_EQ(f.squared({0, 0}), 0u);
  EXPECT_EQ(f.squared({4, 3}), 25u);
  EXPECT_EQ(f.squared({1, 1}), 2u);
  EXPECT_DOUBLE_EQ(f.distance({4, 3}), 5.0);
  // A grid without obstacles: outside cells do not count, so nothing is near anything.
  const DistanceField none = distance_field(Grid(3, 2));
  for (const std::uint32_t v : none.squared_data())
    EXPECT_EQ(v, DistanceField::kNoObstacle);
  // A long strip: the far end of a 1 × 1000 strip blocked at one end is 999 away.
  Grid strip(1000, 1);
  strip.set_blocked({0, 0}, true);
  EXPECT_EQ(distance_field(strip).squared({999, 0}), 999u * 999u);
}

TEST(DistanceField, LargestDistancesDoNotOverflow) {
  // The longest spans a pass can see: a kMaxSide-long strip blocked at one end.
  Grid g(Grid::kMaxSide, 2);
  g.set_blocked({0, 0}, true);
  const DistanceField f = distance_field(g);
  const auto far = static_cast<std::uint32_t>(Grid::kMaxSide - 1);
  EXPECT_EQ(f.squared({Grid::kMaxSide - 1, 1}), far * far + 1);
  EXPECT_EQ(f.squared({Grid::kMaxSide - 1, 0}), far * far);
}

TEST(Inflate, MatchesBruteForceWithinTheRadius) {
  Rng rng(77);
  for (const Shape s : shapes()) {
    for (const double density : {0.0, 0.01, 0.05, 0.2}) {
      const Grid g = random_grid(rng, s.w, s.h, density);
      for (const double r :
           {0.0, 0.5, 1.0, std::sqrt(2.0), 1.5, 2.0, 2.2360679774997898, 3.7, 10.0}) {
        const Grid out = inflate(g, r);
        ASSERT_EQ(out.width(), s.w);
        ASSERT_EQ(out.height(), s.h);
        std::size_t blocked = 0;
        for (std::int32_t y = 0; y < s.h; ++y) {
          for (std::int32_t x = 0; x < s.w; ++x) {
            const std::int64_t d2 = brute_squared(g, {x, y});
            // Within: distance ≤ radius (so r = √2 and √5 as doubles take in d² = 2 and 5).
            const bool want = d2 >= 0 && std::sqrt(static_cast<double>(d2)) <= r;
            ASSERT_EQ(out.is_blocked({x, y}), want)
                << s.w << "x" << s.h << " r " << r << " at " << x << "," << y << " d2 " << d2;
            blocked += want ? 1 : 0;
          }
        }
        EXPECT_EQ(out.blocked_count(), blocked);
      }
      EXPECT_EQ(inflate(g, 0), g);
    }
  }
}

TEST(Inflate, RadiusOneBlocksTheFourNeighboursAndSqrtTwoTheEight) {
  Grid g(5, 5);
  g.set_blocked({2, 2}, true);
  const Grid one = inflate(g, 1.0);
  EXPECT_EQ(one.blocked_count(), 5u);
  EXPECT_TRUE(one.is_blocked({2, 1}));
  EXPECT_FALSE(one.is_blocked({1, 1}));
  const Grid diag = inflate(g, std::sqrt(2.0));
  EXPECT_EQ(diag.blocked_count(), 9u);
  EXPECT_FALSE(diag.is_blocked({0, 2}));
  // Outside cells are not obstacles: a free grid stays free whatever the radius.
  EXPECT_EQ(inflate(Grid(4, 4), 100.0).blocked_count(), 0u);
  EXPECT_EQ(inflate(Grid(4, 4), 1e6).blocked_count(), 0u);  // r² beyond the field's integers
  EXPECT_EQ(inflate(g, 1e6).blocked_count(), 25u);
  EXPECT_THROW(inflate(g, -1.0), std::invalid_argument);
  EXPECT_THROW(inflate(g, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

TEST(Footprint, BytesGrowWithTheCells) {
  EXPECT_GE(distance_field_bytes(100, 100), 4u * 100 * 100);
  EXPECT_GE(inflate_bytes(100, 100), distance_field_bytes(100, 100) + 102u * 102);
  EXPECT_EQ(cell_costs_bytes(100, 50), 102u * 52);
  EXPECT_LT(distance_field_bytes(4096, 4096),
            std::size_t{4} * 4096 * 4096 + (std::size_t{1} << 20));
}

TEST(InflationCosts, ValuesWorkedByHand) {
  // One obstacle at (0, 0) of a 12 × 1 strip: cell x is at distance x.
  Grid g(12, 1);
  g.set_blocked({0, 0}, true);
  const double radius = 1.5;
  const double inflation = 6.0;
  const double factor = 0.5;
  const CellCosts c = inflation_costs(g, radius, inflation, factor);
  ASSERT_EQ(c.width(), 12);
  EXPECT_EQ(c.at({0, 0}), 252);  // the obstacle
  EXPECT_EQ(c.at({1, 0}), 252);  // d = 1 ≤ radius: inscribed
  // round(252 · e^(−0.5 · (d − 1.5))): d = 2 → 196.26, 3 → 119.04, 4 → 72.20, 5 → 43.79,
  // 6 → 26.56.
  EXPECT_EQ(c.at({2, 0}), 196);
  EXPECT_EQ(c.at({3, 0}), 119);
  EXPECT_EQ(c.at({4, 0}), 72);
  EXPECT_EQ(c.at({5, 0}), 44);
  EXPECT_EQ(c.at({6, 0}), 27);  // d = inflation radius: still inflated
  EXPECT_EQ(c.at({7, 0}), 0);   // beyond it
  EXPECT_EQ(c.at({11, 0}), 0);
  // Diagonal distances: (3, 3) from (0, 0) in a 4 × 4 grid is √18 = 4.243 → round(252 ·
  // e^(−0.5 · 2.743)) = round(63.85) = 64.
  Grid sq(4, 4);
  sq.set_blocked({0, 0}, true);
  EXPECT_EQ(inflation_costs(sq, radius, inflation, factor).at({3, 3}), 64);
  // Factor 0: every inflated cell costs the most.
  EXPECT_EQ(inflation_costs(g, radius, inflation, 0.0).at({6, 0}), 252);
  // No obstacles, no costs.
  EXPECT_EQ(inflation_costs(Grid(5, 5), 1, 10, 1).max_cost(), 0);
  EXPECT_EQ(inflation_costs(Grid(5, 5), 1e6, 1e7, 1).max_cost(), 0);
  EXPECT_THROW(inflation_costs(g, -1, 2, 1), std::invalid_argument);
  EXPECT_THROW(inflation_costs(g, 1, 2, -1), std::invalid_argument);
  EXPECT_THROW(inflation_costs(g, 1, INFINITY, 1), std::invalid_argument);
}

TEST(InflationCosts, TheFieldAndTheGridGiveTheSameLayer) {
  Rng rng(5);
  for (int rep = 0; rep < 10; ++rep) {
    const Grid g = random_grid(rng, rng.between(1, 40), rng.between(1, 40), 0.05);
    const DistanceField f = distance_field(g);
    const CellCosts a = inflation_costs(g, 1.0, 5.0, 0.8);
    EXPECT_EQ(a, inflation_costs(f, 1.0, 5.0, 0.8));
    // Against the formula on the brute-force distance.
    for (std::int32_t y = 0; y < g.height(); ++y) {
      for (std::int32_t x = 0; x < g.width(); ++x) {
        const std::int64_t d2 = brute_squared(g, {x, y});
        int want = 0;
        if (d2 >= 0) {
          const double d = std::sqrt(static_cast<double>(d2));
          if (d <= 1.0) {
            want = 252;
          } else if (d <= 5.0) {
            want = static_cast<int>(std::lround(252.0 * std::exp(-0.8 * (d - 1.0))));
          }
        }
        ASSERT_EQ(a.at({x, y}), want) << x << "," << y;
      }
    }
  }
}

TEST(CellCosts, RefusesCostsAboveTheScaleAndCellsOutside) {
  CellCosts c(3, 2);
  EXPECT_EQ(c.at({2, 1}), 0);
  c.set({2, 1}, 252);
  EXPECT_EQ(c.at({2, 1}), 252);
  EXPECT_EQ(c.max_cost(), 252);
  EXPECT_THROW(c.set({2, 1}, 253), std::invalid_argument);
  EXPECT_THROW(c.set({3, 0}, 1), std::out_of_range);
  EXPECT_THROW((void)c.at({0, -1}), std::out_of_range);
  const std::vector<std::uint8_t> row = {1, 2, 3};
  c.assign_row(0, row);
  EXPECT_EQ(c.at({1, 0}), 2);
  const std::vector<std::uint8_t> bad = {1, 254, 3};
  EXPECT_THROW(c.assign_row(0, bad), std::invalid_argument);
  EXPECT_THROW(CellCosts(0, 3), std::invalid_argument);
  EXPECT_TRUE(CellCosts().empty());
  EXPECT_TRUE(c.matches(Grid(3, 2)));
  EXPECT_FALSE(c.matches(Grid(2, 3)));
}

TEST(CellCosts, RaiseToKeepsTheLargerCostOfEachCell) {
  CellCosts a(3, 2);
  CellCosts b(3, 2);
  const std::vector<std::uint8_t> a0 = {5, 0, 200};
  const std::vector<std::uint8_t> b0 = {3, 7, 252};
  const std::vector<std::uint8_t> b1 = {0, 0, 9};
  a.assign_row(0, a0);
  b.assign_row(0, b0);
  b.assign_row(1, b1);
  a.raise_to(b);
  const std::uint8_t want[2][3] = {{5, 7, 252}, {0, 0, 9}};
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      EXPECT_EQ(a.at({x, y}), want[y][x]) << x << "," << y;
  EXPECT_EQ(b.at({0, 0}), 3);  // the other is left as it was
  EXPECT_THROW(a.raise_to(CellCosts(2, 3)), std::invalid_argument);
}

TEST(OccupancyCosts, LinearBetweenFreeAndOccupied) {
  // free ≤ 10 → 0; ≥ 60 → 252; 11 → 1, 59 → 252, between linearly: 1 + round(251 · (v − 11) /
  // 48).
  const std::vector<std::int8_t> values = {0, 10, 11, 35, 59, 60, 100, -1};
  OccupancyCostOptions o;
  o.free_threshold = 10;
  o.occupied_threshold = 60;
  o.unknown_cost = 7;
  const CellCosts c = costs_from_occupancy(values, 4, 2, o);
  EXPECT_EQ(c.at({0, 0}), 0);
  EXPECT_EQ(c.at({1, 0}), 0);
  EXPECT_EQ(c.at({2, 0}), 1);
  EXPECT_EQ(c.at({3, 0}), 1 + static_cast<int>(std::lround(251.0 * 24 / 48)));  // 126.5 → 127
  EXPECT_EQ(c.at({0, 1}), 252);
  EXPECT_EQ(c.at({1, 1}), 252);
  EXPECT_EQ(c.at({2, 1}), 252);
  EXPECT_EQ(c.at({3, 1}), 7);
  // Every value in between is within the scale and does not fall as the value rises.
  std::vector<std::int8_t> ramp(101);
  for (int v = 0; v <= 100; ++v)
    ramp[static_cast<std::size_t>(v)] = static_cast<std::int8_t>(v);
  const CellCosts r = costs_from_occupancy(ramp, 101, 1, {});
  for (int v = 1; v <= 100; ++v)
    EXPECT_LE(r.at({v - 1, 0}), r.at({v, 0})) << v;
  EXPECT_EQ(r.at({0, 0}), 0);
  EXPECT_EQ(r.at({1, 0}), 1);
  EXPECT_EQ(r.at({64, 0}), 252);
  EXPECT_EQ(r.at({65, 0}), 252);

  const std::vector<std::int8_t> out_of_range = {0, 101};
  EXPECT_THROW(costs_from_occupancy(out_of_range, 2, 1), std::invalid_argument);
  EXPECT_THROW(costs_from_occupancy(values, 3, 2), std::invalid_argument);
  o.free_threshold = 60;
  EXPECT_THROW(costs_from_occupancy(values, 4, 2, o), std::invalid_argument);
}

}  // namespace
}  // namespace rstar::core
