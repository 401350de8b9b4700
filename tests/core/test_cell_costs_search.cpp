// The searches with a cell cost layer (Query::cell_costs): A* optimal against a Dijkstra written
// here (no code of core/src), WA* within w · optimal, R*'s reported cost equal to its path's
// recomputed cost, a layer of zeros the search without costs bit for bit, and a corridor where
// the inflation costs keep A*'s path on the centre row where without them it keeps to a wall.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <queue>
#include <string>
#include <vector>

#include "rstar/core/costmap.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/rng.hpp"

namespace rstar::core {
namespace {

/// A penalty as an exact fraction, so the oracle rounds in integers: num / den.
struct Penalty {
  std::int64_t num;
  std::int64_t den;
  double value() const { return static_cast<double>(num) / static_cast<double>(den); }
};

/// The documented cost of a move into a cell of cost c: base · (1 + penalty · c / 252), rounded
/// to the nearest integer (half up; the penalties used have no exact halves).
std::int64_t move_cost(std::int64_t base, int c, Penalty p) {
  const std::int64_t n = base * p.num * c;
  const std::int64_t d = 252 * p.den;
  return base + (2 * n + d) / (2 * d);
}

struct Plain {
  std::int32_t w;
  std::int32_t h;
  std::vector<bool> blocked;  // row-major
  std::vector<int> cost;      // row-major
  bool free(std::int32_t x, std::int32_t y) const {
    return x >= 0 && y >= 0 && x < w && y < h && !blocked[static_cast<std::size_t>(y * w + x)];
  }
};

/// Whether the step a → b is allowed: 8-adjacent, b free, and the diagonal rule.
bool step_ok(const Plain& g, Cell a, Cell b, DiagonalRule rule) {
  const int dx = b.x - a.x;
  const int dy = b.y - a.y;
  if (std::abs(dx) > 1 || std::abs(dy) > 1 || (dx == 0 && dy == 0)) return false;
  if (!g.free(b.x, b.y)) return false;
  if (dx != 0 && dy != 0) {
    const bool p = g.free(a.x + dx, a.y);
    const bool q = g.free(a.x, a.y + dy);
    return rule == DiagonalRule::no_corner_cutting ? (p && q) : (p || q);
  }
  return true;
}

std::int64_t step_cost(const Plain& g, Cell a, Cell b, std::int64_t straight, std::int64_t diagonal,
                       Penalty p) {
  const bool diag = a.x != b.x && a.y != b.y;
  return move_cost(diag ? diagonal : straight, g.cost[static_cast<std::size_t>(b.y * g.w + b.x)],
                   p);
}

/// Dijkstra over the plain grid: the least cost from s to t, or -1.
std::int64_t dijkstra(const Plain& g, Cell s, Cell t, DiagonalRule rule, std::int64_t straight,
                      std::int64_t diagonal, Penalty p) {
  const auto n = static_cast<std::size_t>(g.w * g.h);
  std::vector<std::int64_t> dist(n, -1);
  using Item = std::pair<std::int64_t, std::int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  dist[static_cast<std::size_t>(s.y * g.w + s.x)] = 0;
  q.push({0, s.y * g.w + s.x});
  while (!q.empty()) {
    const auto [d, i] = q.top();
    q.pop();
    if (d != dist[static_cast<std::size_t>(i)]) continue;
    const Cell a{i % g.w, i / g.w};
    if (a == t) return d;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const Cell b{a.x + dx, a.y + dy};
        if (!step_ok(g, a, b, rule)) continue;
        const std::int64_t nd = d + step_cost(g, a, b, straight, diagonal, p);
        std::int64_t& db = dist[static_cast<std::size_t>(b.y * g.w + b.x)];
        if (db < 0 || nd < db) {
          db = nd;
          q.push({nd, b.y * g.w + b.x});
        }
      }
    }
  }
  return -1;
}

/// The path's cost recomputed from its steps; -1 (with a message) when it is not a valid path.
std::int64_t path_cost(const Plain& g, const std::vector<Cell>& path, Cell s, Cell t,
                       DiagonalRule rule, std::int64_t straight, std::int64_t diagonal, Penalty p,
                       std::string* why) {
  if (path.empty() || path.front() != s || path.back() != t) {
    *why = "the path does not run from start to goal";
    return -1;
  }
  std::int64_t c = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (!step_ok(g, path[i - 1], path[i], rule)) {
      *why = "step " + std::to_string(i) + " is not allowed";
      return -1;
    }
    c += step_cost(g, path[i - 1], path[i], straight, diagonal, p);
  }
  return c;
}

double geometric_length(const std::vector<Cell>& path) {
  double l = 0;
  for (std::size_t i = 1; i < path.size(); ++i)
    l += (path[i].x != path[i - 1].x && path[i].y != path[i - 1].y) ? std::sqrt(2.0) : 1.0;
  return l;
}

struct Case {
  Plain plain;
  Grid grid;
  CellCosts costs;
  Cell start;
  Cell goal;
};

Case random_case(Rng& rng) {
  Case c;
  const std::int32_t w = rng.between(2, 16);
  const std::int32_t h = rng.between(2, 16);
  const double density = rng.uniform() * 0.35;
  const double zero_share = rng.uniform();
  c.plain = {w, h, std::vector<bool>(static_cast<std::size_t>(w * h)),
             std::vector<int>(static_cast<std::size_t>(w * h))};
  c.grid = Grid(w, h);
  c.costs = CellCosts(w, h);
  for (std::int32_t y = 0; y < h; ++y) {
    for (std::int32_t x = 0; x < w; ++x) {
      const auto i = static_cast<std::size_t>(y * w + x);
      if (rng.uniform() < density) {
        c.plain.blocked[i] = true;
        c.grid.set_blocked({x, y}, true);
      }
      const int cost = rng.uniform() < zero_share ? 0 : rng.between(0, 252);
      c.plain.cost[i] = cost;
      c.costs.set({x, y}, static_cast<std::uint8_t>(cost));
    }
  }
  auto free_cell = [&] {
    for (;;) {
      const Cell p{rng.between(0, w - 1), rng.between(0, h - 1)};
      if (c.plain.free(p.x, p.y)) return p;
    }
  };
  if (c.grid.blocked_count() == c.grid.cell_count()) c.grid.set_blocked({0, 0}, false);
  c.plain.blocked[0] = c.grid.is_blocked({0, 0});
  c.start = free_cell();
  c.goal = free_cell();
  return c;
}

constexpr Penalty kPenalties[] = {{2, 1}, {5, 1}};
constexpr DiagonalRule kRules[] = {DiagonalRule::no_corner_cutting, DiagonalRule::corner_cutting};

TEST(CellCostSearch, AStarIsOptimalAgainstDijkstra) {
  Rng rng(16);
  Engine engine;
  int found = 0;
  int unreachable = 0;
  for (int rep = 0; rep < 1500; ++rep) {
    const Case c = random_case(rng);
    const Penalty p = kPenalties[rep % 2];
    const DiagonalRule rule = kRules[(rep / 2) % 2];
    const CostModel model = (rep / 4) % 2 == 0 ? CostModel::paper() : CostModel::octile();
    Query q;
    q.start = c.start;
    q.goal = c.goal;
    q.algorithm = Algorithm::astar;
    q.costs = model;
    q.diagonal = rule;
    q.cell_costs = &c.costs;
    q.cost_penalty = p.value();
    const PlanResult r = engine.plan(c.grid, q);
    const std::int64_t best =
        dijkstra(c.plain, c.start, c.goal, rule, model.straight, model.diagonal, p);
    if (best < 0) {
      ASSERT_EQ(r.status, Status::no_path) << rep;
      ++unreachable;
      continue;
    }
    ASSERT_EQ(r.status, Status::ok) << rep << " " << r.message;
    std::string why;
    const std::int64_t got =
        path_cost(c.plain, r.path, c.start, c.goal, rule, model.straight, model.diagonal, p, &why);
    ASSERT_GE(got, 0) << rep << ": " << why;
    ASSERT_EQ(got, best) << rep;
    ASSERT_DOUBLE_EQ(r.telemetry.cost, model.to_units(best)) << rep;
    ASSERT_DOUBLE_EQ(r.telemetry.length, geometric_length(r.path)) << rep;
    ++found;
  }
  EXPECT_GT(found, 1000);
  EXPECT_GT(unreachable, 10);
}

TEST(CellCostSearch, WeightedAStarIsWithinWTimesOptimal) {
  Rng rng(17);
  Engine engine;
  int strictly_worse = 0;
  for (int rep = 0; rep < 1000; ++rep) {
    const Case c = random_case(rng);
    const Penalty p = kPenalties[rep % 2];
    const DiagonalRule rule = kRules[(rep / 2) % 2];
    const CostModel model = (rep / 4) % 2 == 0 ? CostModel::paper() : CostModel::octile();
    const double w = (rep / 8) % 2 == 0 ? 1.5 : 3.0;
    Query q;
    q.start = c.start;
    q.goal = c.goal;
    q.algorithm = Algorithm::wastar;
    q.weight = w;
    q.costs = model;
    q.diagonal = rule;
    q.cell_costs = &c.costs;
    q.cost_penalty = p.value();
    const PlanResult r = engine.plan(c.grid, q);
    const std::int64_t best =
        dijkstra(c.plain, c.start, c.goal, rule, model.straight, model.diagonal, p);
    if (best < 0) {
      ASSERT_EQ(r.status, Status::no_path) << rep;
      continue;
    }
    ASSERT_EQ(r.status, Status::ok) << rep << " " << r.message;
    std::string why;
    const std::int64_t got =
        path_cost(c.plain, r.path, c.start, c.goal, rule, model.straight, model.diagonal, p, &why);
    ASSERT_GE(got, 0) << rep << ": " << why;
    ASSERT_LE(static_cast<double>(got), w * static_cast<double>(best)) << rep;
    ASSERT_DOUBLE_EQ(r.telemetry.cost, model.to_units(got)) << rep;
    // core's own pricing of a path (for paths changed after the search) agrees with this file's.
    ASSERT_DOUBLE_EQ(cost_of_path(q, r.path), model.to_units(got)) << rep;
    if (got > best) ++strictly_worse;
  }
  // The weight is used: some paths are not optimal.
  EXPECT_GT(strictly_worse, 0);
}

TEST(CellCostSearch, CostOfPathPricesEveryMoveAndRefusesAJump) {
  Query q;
  q.costs = CostModel::paper();
  const std::vector<Cell> path = {{0, 0}, {1, 0}, {2, 1}};
  EXPECT_DOUBLE_EQ(cost_of_path(q, path), 10 + 14);
  CellCosts layer(3, 2);
  layer.set({2, 1}, 126);  // half of 252: a diagonal into it costs 14 + round(14 * 2 * 0.5) = 28
  q.cell_costs = &layer;
  EXPECT_DOUBLE_EQ(cost_of_path(q, path), 10 + 28);
  EXPECT_DOUBLE_EQ(cost_of_path(q, {}), 0);
  EXPECT_THROW((void)cost_of_path(q, {{0, 0}, {2, 0}}), std::invalid_argument);
  EXPECT_THROW((void)cost_of_path(q, {{2, 1}, {3, 1}}), std::out_of_range);
}

TEST(CellCostSearch, RStarReportsItsPathsCost) {
  Rng rng(18);
  Engine engine;
  int found = 0;
  for (int rep = 0; rep < 600; ++rep) {
    const Case c = random_case(rng);
    const Penalty p = kPenalties[rep % 2];
    const DiagonalRule rule = kRules[(rep / 2) % 2];
    const CostModel model = (rep / 4) % 2 == 0 ? CostModel::paper() : CostModel::octile();
    Query q;
    q.start = c.start;
    q.goal = c.goal;
    q.algorithm = Algorithm::rstar;
    q.variant = (rep / 8) % 2 == 0 ? RStarVariant::tail_safe : RStarVariant::paper;
    q.seed = static_cast<std::uint64_t>(rep) + 1;
    // Small Δ, K and m, so the searches make several edges of Γ on these small grids.
    q.rstar = {4, 3.0 * model.to_units(model.straight), 4};
    q.costs = model;
    q.diagonal = rule;
    q.cell_costs = &c.costs;
    q.cost_penalty = p.value();
    const PlanResult r = engine.plan(c.grid, q);
    const std::int64_t best =
        dijkstra(c.plain, c.start, c.goal, rule, model.straight, model.diagonal, p);
    if (best < 0) {
      ASSERT_EQ(r.status, Status::no_path) << rep;
      continue;
    }
    ASSERT_EQ(r.status, Status::ok) << rep << " " << r.message;
    std::string why;
    const std::int64_t got =
        path_cost(c.plain, r.path, c.start, c.goal, rule, model.straight, model.diagonal, p, &why);
    ASSERT_GE(got, 0) << rep << ": " << why;
    ASSERT_GE(got, best) << rep;
    ASSERT_DOUBLE_EQ(r.telemetry.cost, model.to_units(got)) << rep;
    ASSERT_DOUBLE_EQ(r.telemetry.length, geometric_length(r.path)) << rep;
    ++found;
  }
  EXPECT_GT(found, 400);
}

TEST(CellCostSearch, ALayerOfZerosOrPenaltyZeroIsTheSearchWithoutCosts) {
  Rng rng(19);
  Engine engine;
  for (int rep = 0; rep < 300; ++rep) {
    Case c = random_case(rng);
    const CellCosts zeros(c.grid.width(), c.grid.height());
    for (const Algorithm a : {Algorithm::astar, Algorithm::wastar, Algorithm::rstar}) {
      Query q;
      q.start = c.start;
      q.goal = c.goal;
      q.algorithm = a;
      q.diagonal = kRules[rep % 2];
      q.costs = rep % 4 < 2 ? CostModel::paper() : CostModel::octile();
      const PlanResult plain = engine.plan(c.grid, q);
      q.cell_costs = &zeros;
      const PlanResult zero = engine.plan(c.grid, q);
      q.cell_costs = &c.costs;
      q.cost_penalty = 0;
      const PlanResult off = engine.plan(c.grid, q);
      for (const PlanResult* r : {&zero, &off}) {
        ASSERT_EQ(r->status, plain.status) << rep;
        ASSERT_EQ(r->path, plain.path) << rep;
        ASSERT_EQ(r->telemetry.cost, plain.telemetry.cost) << rep;
        ASSERT_EQ(r->telemetry.expansions, plain.telemetry.expansions) << rep;
        ASSERT_EQ(r->telemetry.local_expansions, plain.telemetry.local_expansions) << rep;
      }
    }
  }
}

TEST(CellCostSearch, InflationKeepsThePathInTheMiddleOfACorridor) {
  // A corridor 9 cells wide (rows 1..9) between walls on rows 0 and 10, 80 long; start and goal
  // by the upper wall. Without costs the straight run along row 1 is the one shortest path
  // (any other row costs the diagonal detours); with Nav2-style inflation costs (radius 0, the
  // inflation radius 4.5, factor 0.5 per cell) only row 5, 5 cells from both walls, is free of
  // cost, and the path runs along it.
  Grid g(80, 11);
  for (std::int32_t x = 0; x < 80; ++x) {
    g.set_blocked({x, 0}, true);
    g.set_blocked({x, 10}, true);
  }
  const CellCosts costs = inflation_costs(g, 0.0, 4.5, 0.5);
  ASSERT_EQ(costs.at({40, 5}), 0);
  ASSERT_GT(costs.at({40, 4}), 0);
  ASSERT_GT(costs.at({40, 1}), costs.at({40, 2}));
  Engine engine;
  Query q;
  q.start = {0, 1};
  q.goal = {79, 1};
  q.algorithm = Algorithm::astar;
  const PlanResult plain = engine.plan(g, q);
  ASSERT_EQ(plain.status, Status::ok);
  for (const Cell c : plain.path)
    EXPECT_EQ(c.y, 1) << "A* without costs leaves the wall at x = " << c.x;
  q.cell_costs = &costs;
  const PlanResult kept = engine.plan(g, q);
  ASSERT_EQ(kept.status, Status::ok);
  // Down to row 5 within the first 4 columns and up again in the last 4: every cell between is
  // on the centre row.
  for (const Cell c : kept.path) {
    if (c.x >= 4 && c.x <= 75) {
      EXPECT_EQ(c.y, 5) << "A* with costs leaves the centre at x = " << c.x;
    }
  }
  EXPECT_NEAR(kept.telemetry.length, 71 + 8 * std::sqrt(2.0), 1e-9);
  EXPECT_GT(kept.telemetry.cost, 10 * kept.telemetry.length);
  // The weighted searches may keep to the wall (its cost is within WA*'s bound): against the
  // costed optimum, WA* is within w of it and R* not below it.
  for (const Algorithm a : {Algorithm::wastar, Algorithm::rstar}) {
    q.algorithm = a;
    const PlanResult r = engine.plan(g, q);
    ASSERT_EQ(r.status, Status::ok) << to_string(a);
    if (a == Algorithm::wastar) {
      EXPECT_LE(r.telemetry.cost, r.telemetry.weight * kept.telemetry.cost);
    }
    EXPECT_GE(r.telemetry.cost, kept.telemetry.cost) << to_string(a);
  }
}

TEST(CellCostSearch, ValidateNamesALayerOfTheWrongSizeAndABadPenalty) {
  const Grid g(10, 8);
  const CellCosts wrong(8, 10);
  Query q;
  q.start = {0, 0};
  q.goal = {9, 7};
  q.cell_costs = &wrong;
  std::string message;
  EXPECT_EQ(validate(g, q, &message), Status::invalid_params);
  EXPECT_NE(message.find("8x10"), std::string::npos) << message;
  EXPECT_NE(message.find("10x8"), std::string::npos) << message;
  const CellCosts right(10, 8);
  q.cell_costs = &right;
  EXPECT_EQ(validate(g, q, &message), Status::ok) << message;
  for (const double bad : {-1.0, 101.0, std::nan(""), HUGE_VAL}) {
    q.cost_penalty = bad;
    EXPECT_EQ(validate(g, q, &message), Status::invalid_params);
    EXPECT_NE(message.find("cost_penalty"), std::string::npos) << message;
  }
  // An empty layer is no layer, whatever the grid.
  const CellCosts none;
  q.cell_costs = &none;
  q.cost_penalty = 2;
  EXPECT_EQ(validate(g, q, &message), Status::ok) << message;
}

}  // namespace
}  // namespace rstar::core
