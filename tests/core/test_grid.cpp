#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "rstar/core/cost_model.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/rng.hpp"
#include "rstar/core/rstar_params.hpp"

namespace rstar::core {
namespace {

TEST(Grid, StartsFreeWithBlockedBorder) {
  Grid g(5, 3);
  EXPECT_EQ(g.width(), 5);
  EXPECT_EQ(g.height(), 3);
  EXPECT_EQ(g.cell_count(), 15u);
  EXPECT_EQ(g.padded_size(), 7u * 5u);
  EXPECT_EQ(g.blocked_count(), 0u);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 5; ++x)
      EXPECT_TRUE(g.is_free({x, y}));
  }
  EXPECT_FALSE(g.is_free({-1, 0}));
  EXPECT_FALSE(g.is_free({5, 0}));
  EXPECT_FALSE(g.is_free({0, 3}));
  // The border of the padded buffer is blocked, so neighbour loops need no bounds checks.
  const std::uint8_t* d = g.padded_data();
  for (std::uint32_t x = 0; x < g.padded_width(); ++x) {
    EXPECT_EQ(d[x], Grid::kBlocked);
    EXPECT_EQ(d[4 * g.padded_width() + x], Grid::kBlocked);
  }
}

TEST(Grid, IndexRoundTripAndBlockedCount) {
  Grid g(7, 4);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 7; ++x)
      EXPECT_EQ(g.cell(g.index({x, y})), (Cell{x, y}));
  }
  g.set_blocked({2, 1}, true);
  g.set_blocked({2, 1}, true);
  g.set_blocked({3, 3}, true);
  EXPECT_EQ(g.blocked_count(), 2u);
  EXPECT_TRUE(g.is_blocked({2, 1}));
  g.set_blocked({2, 1}, false);
  EXPECT_EQ(g.blocked_count(), 1u);
  EXPECT_DOUBLE_EQ(g.blocked_fraction(), 1.0 / 28.0);
  EXPECT_THROW(g.set_blocked({7, 0}, true), std::out_of_range);
}

TEST(Grid, AssignRowAgreesWithSetBlockedCellByCell) {
  Rng rng(41);
  Grid bulk(37, 9);
  Grid single(37, 9);
  std::vector<std::uint8_t> row(37);
  for (int round = 0; round < 3; ++round) {  // rows are overwritten: counts must follow
    for (int y = 0; y < 9; ++y) {
      for (int x = 0; x < 37; ++x) {
        // Any nonzero flag blocks, not only 1.
        row[static_cast<std::size_t>(x)] =
            static_cast<std::uint8_t>(rng.below(3) == 0 ? 1 + rng.below(255) : 0);
        single.set_blocked({x, y}, row[static_cast<std::size_t>(x)] != 0);
      }
      bulk.assign_row(y, row);
    }
    EXPECT_EQ(bulk, single);
    EXPECT_EQ(bulk.blocked_count(), single.blocked_count());
  }
  // The border stays blocked.
  EXPECT_TRUE(bulk.is_blocked({-1, 4}));
  EXPECT_EQ(bulk.padded_data()[bulk.raw_index({36, 4}) + 1], Grid::kBlocked);
  EXPECT_THROW(bulk.assign_row(9, row), std::out_of_range);
  EXPECT_THROW(bulk.assign_row(-1, row), std::out_of_range);
  row.pop_back();
  EXPECT_THROW(bulk.assign_row(0, row), std::out_of_range);
}

TEST(Grid, FromRowsAgreesWithSetBlockedCellByCell) {
  Rng rng(43);
  Grid single(37, 9);
  std::vector<std::int32_t> rows_seen;
  const Grid bulk = Grid::from_rows(37, 9, [&](std::int32_t y, std::span<std::uint8_t> row) {
    rows_seen.push_back(y);
    ASSERT_EQ(row.size(), 37u);
    for (int x = 0; x < 37; ++x) {
      // Any nonzero value blocks, not only kBlocked.
      row[static_cast<std::size_t>(x)] =
          static_cast<std::uint8_t>(rng.below(3) == 0 ? 1 + rng.below(255) : 0);
      single.set_blocked({x, y}, row[static_cast<std::size_t>(x)] != 0);
    }
  });
  EXPECT_EQ(rows_seen, (std::vector<std::int32_t>{0, 1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(bulk, single);
  EXPECT_EQ(bulk.blocked_count(), single.blocked_count());
  EXPECT_GT(bulk.blocked_count(), 0u);
  // The border is blocked, on every side.
  for (int y = -1; y <= 9; ++y) {
    EXPECT_EQ(bulk.padded_data()[bulk.raw_index({-1, y})], Grid::kBlocked);
    EXPECT_EQ(bulk.padded_data()[bulk.raw_index({37, y})], Grid::kBlocked);
  }
  for (int x = -1; x <= 37; ++x) {
    EXPECT_EQ(bulk.padded_data()[bulk.raw_index({x, -1})], Grid::kBlocked);
    EXPECT_EQ(bulk.padded_data()[bulk.raw_index({x, 9})], Grid::kBlocked);
  }
  EXPECT_THROW(Grid::from_rows(0, 3, [](std::int32_t, std::span<std::uint8_t>) {}),
               std::invalid_argument);
}

TEST(Grid, RejectsBadSizes) {
  EXPECT_THROW(Grid(0, 5), std::invalid_argument);
  EXPECT_THROW(Grid(5, -1), std::invalid_argument);
  EXPECT_THROW(Grid(Grid::kMaxSide + 1, 1), std::invalid_argument);
}

TEST(CostModel, OctileMetric) {
  const CostModel paper = CostModel::paper();
  EXPECT_EQ(paper.dist({0, 0}, {500, 0}), 5000);
  EXPECT_EQ(paper.dist({0, 0}, {3, 5}), 3 * 14 + 2 * 10);
  EXPECT_EQ(paper.dist({3, 5}, {0, 0}), paper.dist({0, 0}, {3, 5}));
  const CostModel oct = CostModel::octile();
  EXPECT_NEAR(oct.to_units(oct.dist({0, 0}, {4, 4})), 4 * std::sqrt(2.0), 4e-6);
  EXPECT_TRUE(oct.is_octile());
  EXPECT_EQ(oct.name(), "octile");
  EXPECT_EQ(paper.name(), "10,14");
}

TEST(CostModel, Parse) {
  EXPECT_EQ(CostModel::parse("10,14"), CostModel::paper());
  EXPECT_EQ(CostModel::parse("octile"), CostModel::octile());
  EXPECT_EQ(CostModel::parse("2,3"), (CostModel{2, 3, 1}));
  EXPECT_THROW(CostModel::parse("10"), std::invalid_argument);
  EXPECT_THROW(CostModel::parse("10,x"), std::invalid_argument);
  EXPECT_THROW(CostModel::parse("10,25"), std::invalid_argument);
  EXPECT_THROW(CostModel::parse("0,0"), std::invalid_argument);
}

TEST(Bindings, PaperValuesForDist5000) {
  const auto p = resolve_rstar_params({}, 0, 5000, CostModel::paper());
  EXPECT_EQ(p.delta, 500);
  EXPECT_EQ(p.k, 25);
  EXPECT_EQ(p.m, 100);
  EXPECT_EQ(p.radius_cells, 50);
  EXPECT_DOUBLE_EQ(p.weight, 3.0);
}

TEST(Bindings, KHasAFloorOfTen) {
  const auto p = resolve_rstar_params({}, 0, 2000, CostModel::paper());
  EXPECT_EQ(p.delta, 200);
  EXPECT_EQ(p.k, 10);  // Δ/20 = 10
  const auto q = resolve_rstar_params({}, 0, 1000, CostModel::paper());
  EXPECT_EQ(q.k, 10);  // Δ/20 = 5, floored to 10
  EXPECT_EQ(q.m, 20);
}

TEST(Bindings, GivenParametersWinAndFloorsHold) {
  const auto p = resolve_rstar_params({50, 500, 1000}, 2.0, 5000, CostModel::paper());
  EXPECT_EQ(p.k, 50);
  EXPECT_EQ(p.delta, 500);
  EXPECT_EQ(p.m, 1000);
  EXPECT_DOUBLE_EQ(p.weight, 2.0);
  // A short query: Δ = 3 would be under one cell; floors give radius 1, m ≥ radius, K ≤ 4.
  const auto s = resolve_rstar_params({}, 0, 30, CostModel::paper());
  EXPECT_EQ(s.delta, 10);
  EXPECT_EQ(s.radius_cells, 1);
  EXPECT_EQ(s.k, 4);
  EXPECT_GE(s.m, 1);
  // Octile: Δ in cells; the bindings see the same geometry as with 10/14.
  const auto o =
      resolve_rstar_params({}, 0, CostModel::octile().dist({0, 0}, {500, 0}), CostModel::octile());
  EXPECT_EQ(o.radius_cells, 50);
  EXPECT_EQ(o.k, 25);
  EXPECT_EQ(o.m, 100);
}

TEST(Bindings, OtherCoefficientsBindEveryParameterLeftAtZero) {
  const RStarBindings b{5, 20, 10, 2.5, 2};
  // Δ = 5000/5 = 1000, K = max(20, 1000/10) = 100, m = 1000/2.5 = 400, w = 2.
  const auto p = resolve_rstar_params({}, 0, 5000, CostModel::paper(), b);
  EXPECT_EQ(p.delta, 1000);
  EXPECT_EQ(p.k, 100);
  EXPECT_EQ(p.m, 400);
  EXPECT_DOUBLE_EQ(p.weight, 2.0);
  // At dist 1000: Δ = 200, K = max(20, 20) = 20, m = 80; given values still win.
  const auto q = resolve_rstar_params({7, 0, 0}, 4.0, 1000, CostModel::paper(), b);
  EXPECT_EQ(q.delta, 200);
  EXPECT_EQ(q.k, 7);
  EXPECT_EQ(q.m, 80);
  EXPECT_DOUBLE_EQ(q.weight, 4.0);
  // The default argument is the paper's set, and the names resolve to the library's sets.
  EXPECT_EQ(parse_bindings("paper"), kPaperBindings);
  EXPECT_EQ(parse_bindings("tuned"), kTunedBindings);
  EXPECT_THROW((void)parse_bindings("fast"), std::invalid_argument);
  ASSERT_EQ(named_bindings().size(), 2u);
  EXPECT_EQ(named_bindings()[0].name, "paper");
  // bind_rstar_params makes a request that resolves, under the paper's set, to the same.
  const BoundRequest r = bind_rstar_params({}, 0, 5000, CostModel::paper(), b);
  EXPECT_EQ(r.params.k, 100);
  EXPECT_DOUBLE_EQ(r.params.delta, 1000);
  EXPECT_EQ(r.params.m, 400);
  EXPECT_DOUBLE_EQ(r.weight, 2.0);
  const auto o =
      bind_rstar_params({}, 0, CostModel::octile().dist({0, 0}, {500, 0}), CostModel::octile(), b);
  EXPECT_DOUBLE_EQ(o.params.delta, 100);  // cells, with octile costs
  EXPECT_EQ(o.params.k, 100);
}

TEST(Bindings, CircleCellCounts) {
  EXPECT_EQ(circle_cell_count(1), 4);  // the midpoint circle of radius 1 is the 4 axis cells
  EXPECT_GT(circle_cell_count(50), 250);
  EXPECT_LT(circle_cell_count(50), 300);
}

TEST(Rng, SameOnEveryPlatform) {
  // Pinned outputs: xoshiro256** seeded by SplitMix64(1). A change here changes every seeded
  // result rstar has ever published.
  Rng r(1);
  const std::uint64_t first = r.next();
  Rng again(1);
  EXPECT_EQ(again.next(), first);
  EXPECT_EQ(first, 0xb3f2af6d0fc710c5ULL);
  Rng b(42);
  std::set<std::uint32_t> seen;
  for (int i = 0; i < 10000; ++i) {
    const auto v = b.below(10);
    ASSERT_LT(v, 10u);
    seen.insert(v);
  }
  EXPECT_EQ(seen.size(), 10u);
  for (int i = 0; i < 1000; ++i) {
    const auto v = b.between(-3, 3);
    ASSERT_GE(v, -3);
    ASSERT_LE(v, 3);
    const double u = b.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
}

TEST(Status, Spellings) {
  EXPECT_EQ(to_string(Status::ok), "ok");
  EXPECT_EQ(to_string(Status::no_path), "no_path");
  EXPECT_EQ(to_string(Status::start_invalid), "start_invalid");
  EXPECT_EQ(to_string(Status::goal_invalid), "goal_invalid");
  EXPECT_EQ(to_string(Status::timeout), "timeout");
  EXPECT_EQ(to_string(Status::cancelled), "cancelled");
  EXPECT_EQ(to_string(Status::invalid_params), "invalid_params");
  EXPECT_EQ(parse_status("no_path"), Status::no_path);
  EXPECT_EQ(parse_status("nope"), std::nullopt);
  EXPECT_EQ(parse_algorithm("wastar"), Algorithm::wastar);
  EXPECT_THROW(parse_algorithm("dijkstra"), std::invalid_argument);
  EXPECT_EQ(parse_rstar_variant("paper"), RStarVariant::paper);
}

}  // namespace
}  // namespace rstar::core
