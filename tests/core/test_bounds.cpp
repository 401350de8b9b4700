// Bounded work per request (issue 14, item 2): every accepted query stops at its deadline, its
// workspace stays within Engine::workspace_bound, trim() really frees it, and the open lists
// that keep memory bounded still give optimal A* and w-bounded weighted A* paths.
//
// No timing pass/fail on tight clocks: the deadline tests only check that a query that needs
// seconds returns timeout, within a second of its deadline (sanitizer builds included; before
// the bound the weight-1000 query overran its deadline by seconds).

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "../../core/src/circle.hpp"
#include "../../core/src/open_list.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/rng.hpp"
#include "test_support.hpp"

namespace rstar::core {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;

/// A side × side grid with a wall down the middle and a gap at the far end; start and goal on
/// either side of it near the top, so every search has to go around.
struct WallProblem {
  Grid grid;
  Cell start;
  Cell goal;
};

WallProblem wall_problem(int side) {
  WallProblem p{Grid(side, side), {side / 2 - 20, 4}, {side / 2 + 20, 4}};
  for (int y = 0; y < side - 4; ++y)
    p.grid.set_blocked({side / 2, y}, true);
  return p;
}

Query make_query(const WallProblem& p, Algorithm a, double weight = 0, RStarParams rp = {}) {
  Query q;
  q.start = p.start;
  q.goal = p.goal;
  q.algorithm = a;
  q.weight = weight;
  q.rstar = rp;
  return q;
}

constexpr std::int64_t kHugeM = std::numeric_limits<std::int64_t>::max();

struct Extreme {
  const char* name;
  Algorithm algorithm;
  double weight;
  RStarParams rstar;
  RStarVariant variant;
};

const std::vector<Extreme>& extremes() {
  static const std::vector<Extreme> cases = {
      {"wastar_w1000", Algorithm::wastar, 1000.0, {}, RStarVariant::tail_safe},
      {"wastar_w100", Algorithm::wastar, 100.0, {}, RStarVariant::tail_safe},
      {"rstar_max_k_delta_m", Algorithm::rstar, 0, {100'000, 1e9, kHugeM}, RStarVariant::tail_safe},
      {"rstar_max_k_m_w1000",
       Algorithm::rstar,
       1000.0,
       {100'000, 5000, kHugeM},
       RStarVariant::tail_safe},
      {"rstar_paper_max_k_m", Algorithm::rstar, 0, {100'000, 5000, kHugeM}, RStarVariant::paper},
      {"rstar_min_k_delta_m", Algorithm::rstar, 0, {1, 10, 1}, RStarVariant::tail_safe},
  };
  return cases;
}

class ExtremeQueries : public ::testing::TestWithParam<Extreme> {};

// A 2048² wall needs about two million expansions whatever the weight: far more than 10 ms.
TEST_P(ExtremeQueries, StopAtTheirDeadline) {
  const WallProblem p = wall_problem(2048);
  const Extreme& e = GetParam();
  Query q = make_query(p, e.algorithm, e.weight, e.rstar);
  q.variant = e.variant;
  Engine engine;
  const auto budget = Budget::with_timeout(milliseconds(10));
  const PlanResult r = engine.plan(p.grid, q, budget);
  const auto late = steady_clock::now() - budget.deadline;
  EXPECT_EQ(r.status, Status::timeout) << r.message;
  EXPECT_LT(late, milliseconds(1000));
  EXPECT_LE(engine.workspace_bytes(), Engine::workspace_bound(2048, 2048));
}

// Planned to the end (or for 5 s: R* as published, with m unlimited, runs for minutes), the same
// queries keep the workspace within its bound, on a grid large enough that the per-cell part of
// the bound matters (4.2 M cells: 269 MB of the bound's 336 MB). Before the bound, weight 1000's
// bucket ring alone outgrew it.
TEST_P(ExtremeQueries, KeepTheWorkspaceWithinItsBound) {
  const WallProblem p = wall_problem(2048);
  const Extreme& e = GetParam();
  Query q = make_query(p, e.algorithm, e.weight, e.rstar);
  q.variant = e.variant;
  Engine engine;
  const PlanResult r = engine.plan(p.grid, q, Budget::with_timeout(std::chrono::seconds(5)));
  if (r.status == Status::ok) {
    EXPECT_EQ(check_path(p.grid, r.path, p.start, p.goal, q.diagonal), "");
  } else {
    EXPECT_EQ(r.status, Status::timeout) << r.message;
  }
  EXPECT_LE(engine.workspace_bytes(), Engine::workspace_bound(2048, 2048));
  EXPECT_LE(Engine::workspace_bound(2048, 2048), Engine::workspace_bound(2048u * 2048u));
}

INSTANTIATE_TEST_SUITE_P(Bounds, ExtremeQueries, ::testing::ValuesIn(extremes()),
                         [](const auto& p) { return std::string(p.param.name); });

// Costs whose keys spread widely: the ring (c_d ≤ 1024) with a large weight spills into the heap;
// octile costs take the radix heap (A*) or the binary heap (WA*). Every query on one engine, so
// idle open lists must be released as the kinds alternate.
TEST(Bounds, WorkspaceStaysWithinItsBoundAcrossCostModels) {
  const WallProblem p = wall_problem(1024);
  Engine engine;
  for (const CostModel costs :
       {CostModel::paper(), CostModel{1000, 1000, 1}, CostModel::octile(), CostModel{1, 2, 1}}) {
    for (const double w : {1.0, 3.0, 1000.0}) {
      Query q = make_query(p, w == 1.0 ? Algorithm::astar : Algorithm::wastar, w);
      q.costs = costs;
      const PlanResult r = engine.plan(p.grid, q);
      ASSERT_EQ(r.status, Status::ok) << costs.name() << " w=" << w << ": " << r.message;
      EXPECT_LE(engine.workspace_bytes(), Engine::workspace_bound(1024, 1024))
          << costs.name() << " w=" << w;
    }
  }
}

TEST(Bounds, TrimFreesTheWorkspaceAndTheEngineStaysUsable) {
  const WallProblem p = wall_problem(1024);
  Engine engine;
  const Query astar = make_query(p, Algorithm::astar);
  const PlanResult first = engine.plan(p.grid, astar);
  ASSERT_EQ(first.status, Status::ok);
  ASSERT_EQ(engine.plan(p.grid, make_query(p, Algorithm::rstar)).status, Status::ok);
  const std::size_t held = engine.workspace_bytes();
  // At least the search nodes, 16 B per padded cell.
  EXPECT_GE(held, 16u * 1026u * 1026u);
  EXPECT_EQ(engine.trim(held), 0u);
  EXPECT_EQ(engine.workspace_bytes(), held);

  const std::size_t keep = std::size_t{8} << 20;
  const std::size_t freed = engine.trim(keep);
  EXPECT_EQ(freed, held - engine.workspace_bytes());
  EXPECT_LE(engine.workspace_bytes(), keep);

  // trim(0) leaves only the bucket ring's 64 empty buckets.
  const std::size_t rest = engine.workspace_bytes();
  EXPECT_EQ(engine.trim(0), rest - engine.workspace_bytes());
  EXPECT_LE(engine.workspace_bytes(), 1024u);

  const PlanResult again = engine.plan(p.grid, astar);
  ASSERT_EQ(again.status, Status::ok);
  EXPECT_EQ(again.path, first.path);
  EXPECT_EQ(again.telemetry.expansions, first.telemetry.expansions);
  EXPECT_GT(engine.workspace_bytes(), 0u);
}

// The memory bounds change how the open lists store entries, not what they order: A* stays
// optimal and WA* within w · optimal, against the Dijkstra oracle, for the cost models that pick
// each open list, with weights large enough that the ring spills.
TEST(Bounds, BoundedOpenListsKeepOptimalityAndTheWeightBound) {
  Rng rng(14);
  for (int i = 0; i < 60; ++i) {
    const Grid g = test::random_grid(rng, 40 + i % 7 * 20, 40 + i % 5 * 25, 0.3);
    const Cell s = test::random_free(rng, g);
    const Cell t = test::random_free(rng, g);
    for (const CostModel costs :
         {CostModel::paper(), CostModel{1000, 1000, 1}, CostModel::octile()}) {
      const auto opt = test::dijkstra_cost(g, s, t, costs, DiagonalRule::no_corner_cutting);
      for (const double w : {1.0, 1.5, 100.0, 1000.0}) {
        Engine engine;
        Query q;
        q.start = s;
        q.goal = t;
        q.algorithm = w == 1.0 ? Algorithm::astar : Algorithm::wastar;
        q.weight = w;
        q.costs = costs;
        const PlanResult r = engine.plan(g, q);
        if (!opt) {
          EXPECT_EQ(r.status, Status::no_path) << "grid " << i;
          continue;
        }
        ASSERT_EQ(r.status, Status::ok) << "grid " << i << ": " << r.message;
        EXPECT_EQ(check_path(g, r.path, s, t, q.diagonal), "") << "grid " << i;
        const double optimal = costs.to_units(*opt);
        if (w == 1.0) {
          EXPECT_DOUBLE_EQ(r.telemetry.cost, optimal) << "grid " << i;
        } else {
          EXPECT_LE(r.telemetry.cost, w * optimal + 1e-9) << "grid " << i << " w=" << w;
        }
      }
    }
  }
}

// The ring orders keys exactly, also once their spread has made it spill into the heap, and
// compaction keeps exactly the entries it is told are live.
TEST(Bounds, BucketQueueSpillsIntoTheHeapAndStaysExact) {
  detail::BucketQueue q;
  q.reset(1 << 20);
  Rng rng(7);
  std::vector<Cost> keys;
  const Cost spread = static_cast<Cost>(detail::BucketQueue::kMaxRingBuckets) * 4;
  for (std::uint32_t i = 0; i < 5000; ++i) {
    const Cost k = static_cast<Cost>(rng.below(static_cast<std::uint64_t>(i < 100 ? 50 : spread)));
    keys.push_back(k);
    q.push(k, 0, i);
  }
  EXPECT_TRUE(q.spilled());
  q.retain([](Cost, std::uint32_t node) { return node % 2 == 0; });
  EXPECT_EQ(q.size(), 2500u);
  Cost last = -1;
  std::size_t popped = 0;
  while (!q.empty()) {
    const Cost k = q.min_key();
    const std::uint32_t n = q.pop();
    EXPECT_EQ(n % 2, 0u);
    EXPECT_EQ(keys[n], k);
    EXPECT_GE(k, last);
    last = k;
    ++popped;
  }
  EXPECT_EQ(popped, 2500u);
  // Reset takes it back to the ring, whose span stays capped.
  q.reset(1 << 20);
  EXPECT_FALSE(q.spilled());
  q.push(10, 0, 1);
  q.push(5, 0, 2);
  EXPECT_EQ(q.pop(), 2u);
  EXPECT_EQ(q.pop(), 1u);
  EXPECT_LE(q.bytes(), detail::BucketQueue::kMaxRingBuckets * 4 + (std::size_t{1} << 20) * 24);
}

// K's clamp counts the circle's cells without drawing it (a radius of 32768 is 185 k cells to
// sort, before the search's first look at the clock).
TEST(Bounds, CircleCellCountMatchesTheCircle) {
  for (std::int32_t r = 0; r <= 400; ++r)
    EXPECT_EQ(detail::midpoint_circle_size(r), detail::midpoint_circle(r).size()) << r;
  for (const std::int32_t r : {1000, 4095, 32768})
    EXPECT_EQ(detail::midpoint_circle_size(r), detail::midpoint_circle(r).size()) << r;
}

}  // namespace
}  // namespace rstar::core
