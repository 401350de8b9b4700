#include <chrono>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "grid_search.hpp"
#include "planners.hpp"
#include "rstar/core/costmap.hpp"
#include "rstar/core/planner.hpp"

namespace rstar::core {
namespace {

std::string describe(Cell c) {
  return "(" + std::to_string(c.x) + "," + std::to_string(c.y) + ")";
}

Status fail(std::string* message, Status status, std::string text) {
  if (message != nullptr) *message = std::move(text);
  return status;
}

}  // namespace

Status validate(const Grid& grid, const Query& q, std::string* message) {
  if (grid.empty()) return fail(message, Status::invalid_params, "the grid is empty");
  const std::string size = std::to_string(grid.width()) + "x" + std::to_string(grid.height());
  if (!grid.in_bounds(q.start)) {
    return fail(message, Status::start_invalid,
                "start " + describe(q.start) + " is outside the " + size + " grid");
  }
  if (!grid.is_free(q.start)) {
    return fail(message, Status::start_invalid,
                "start " + describe(q.start) + " is on a blocked cell");
  }
  if (!grid.in_bounds(q.goal)) {
    return fail(message, Status::goal_invalid,
                "goal " + describe(q.goal) + " is outside the " + size + " grid");
  }
  if (!grid.is_free(q.goal)) {
    return fail(message, Status::goal_invalid,
                "goal " + describe(q.goal) + " is on a blocked cell");
  }
  return validate_parameters(grid, q, message);
}

Status validate_parameters(const Grid& grid, const Query& q, std::string* message) {
  if (grid.empty()) return fail(message, Status::invalid_params, "the grid is empty");
  const std::string size = std::to_string(grid.width()) + "x" + std::to_string(grid.height());
  const CostModel& c = q.costs;
  if (c.straight < 1 || c.diagonal < c.straight || c.diagonal > 2 * c.straight || c.scale < 1 ||
      c.diagonal > 10'000'000) {
    return fail(message, Status::invalid_params,
                "cost model " + std::to_string(c.straight) + "/" + std::to_string(c.diagonal) +
                    " needs 1 <= straight <= diagonal <= 2*straight");
  }
  if (!std::isfinite(q.weight) || (q.weight != 0 && (q.weight < 1.0 || q.weight > 1000.0))) {
    return fail(message, Status::invalid_params,
                "weight must be 0 (default) or between 1 and 1000");
  }
  if (q.cell_costs != nullptr && !q.cell_costs->empty() && !q.cell_costs->matches(grid)) {
    return fail(message, Status::invalid_params,
                "the cell costs are " + std::to_string(q.cell_costs->width()) + "x" +
                    std::to_string(q.cell_costs->height()) + " but the grid is " + size +
                    ": build the cost layer from the same grid");
  }
  if (!std::isfinite(q.cost_penalty) || q.cost_penalty < 0 || q.cost_penalty > 100) {
    return fail(message, Status::invalid_params, "cost_penalty must be between 0 and 100");
  }
  if (q.algorithm == Algorithm::astar && q.weight != 0 && q.weight != 1.0) {
    return fail(message, Status::invalid_params, "A* takes no weight; use wastar for weighted A*");
  }
  if (q.algorithm == Algorithm::rstar) {
    const RStarParams& p = q.rstar;
    if (p.k < 0 || p.k > 100'000)
      return fail(message, Status::invalid_params, "K must be 0 (bindings) or 1..100000");
    if (!std::isfinite(p.delta) || p.delta < 0 || p.delta > 1e9) {
      return fail(message, Status::invalid_params,
                  "delta must be 0 (bindings) or positive, in cost units");
    }
    if (p.m < 0) return fail(message, Status::invalid_params, "m must be 0 (bindings) or positive");
  }
  if (message != nullptr) message->clear();
  return Status::ok;
}

double cost_of_path(const Query& query, const std::vector<Cell>& path) {
  detail::CellCostTable table;
  const bool layered = detail::make_cell_cost_table(query, table);
  Cost sum = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Cell a = path[i - 1];
    const Cell b = path[i];
    const std::int64_t dx = std::abs(static_cast<std::int64_t>(b.x) - a.x);
    const std::int64_t dy = std::abs(static_cast<std::int64_t>(b.y) - a.y);
    if (dx > 1 || dy > 1 || dx + dy == 0) {
      throw std::invalid_argument("cost_of_path: cells " + std::to_string(i - 1) + " and " +
                                  std::to_string(i) + " are not 8-adjacent");
    }
    const bool diagonal = dx == 1 && dy == 1;
    if (!layered) {
      sum += diagonal ? query.costs.diagonal : query.costs.straight;
      continue;
    }
    const CellCosts& layer = *query.cell_costs;
    if (b.x < 0 || b.y < 0 || b.x >= layer.width() || b.y >= layer.height()) {
      throw std::out_of_range("cost_of_path: cell " + std::to_string(i) +
                              " is outside the cost layer");
    }
    const std::size_t v = static_cast<std::size_t>(b.y + 1) * layer.padded_width() +
                          static_cast<std::size_t>(b.x + 1);
    sum += diagonal ? table.diagonal[table.cells[v]] : table.straight[table.cells[v]];
  }
  return query.costs.to_units(sum);
}

Engine::Engine()
    : space_(std::make_unique<detail::GridSearchSpace>()),
      astar_(detail::make_astar_planner(*space_)),
      rstar_(detail::make_rstar_planner(*space_)) {}
Engine::~Engine() = default;
Engine::Engine(Engine&&) noexcept = default;
Engine& Engine::operator=(Engine&&) noexcept = default;

PlanResult Engine::plan(const Grid& grid, const Query& query, const Budget& budget) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult result;
  result.status = validate(grid, query, &result.message);
  result.telemetry.seed = query.seed;
  result.telemetry.weight = query.weight;
  if (result.status != Status::ok) return result;
  if (query.start == query.goal) {
    result.path = {query.start};
    result.telemetry.cells = 1;
    result.telemetry.seed = query.seed;
    result.telemetry.weight =
        query.weight == 0 ? (query.algorithm == Algorithm::astar ? 1.0 : 3.0) : query.weight;
    if (query.algorithm == Algorithm::rstar) {
      result.telemetry.rstar = resolve_rstar_params(query.rstar, query.weight, 0, query.costs);
    }
    result.telemetry.time_us =
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    return result;
  }
  Planner& planner = query.algorithm == Algorithm::rstar ? *rstar_ : *astar_;
  planner.prepare(grid);
  return planner.plan(grid, query, budget);
}

std::size_t Engine::workspace_bytes() const {
  return space_->bytes() + astar_->workspace_bytes() + rstar_->workspace_bytes();
}

std::size_t Engine::trim(std::size_t keep_bytes) {
  const std::size_t before = workspace_bytes();
  if (before <= keep_bytes) return 0;
  // R*'s own memory first (its graph, then its per-cell arrays), then the shared search space.
  const std::size_t shared = space_->bytes() + astar_->workspace_bytes();
  rstar_->trim(keep_bytes > shared ? keep_bytes - shared : 0);
  const std::size_t own = astar_->workspace_bytes() + rstar_->workspace_bytes();
  space_->trim(keep_bytes > own ? keep_bytes - own : 0);
  return before - workspace_bytes();
}

std::size_t Engine::workspace_bound(std::size_t width, std::size_t height) {
  // Per padded cell: the search node (16 B), R*'s per-cell arrays (12 B), and the open list in
  // use, at most GridSearchSpace::open_list_limit = 1.5 entries per cell (plus a constant) of at
  // most 24 B (a 16 B heap entry, plus the ring's 8 B pool entry while the ring spills into the
  // heap). The constant covers the open lists' slack, the ring's buckets, idle open lists, R*'s
  // Γ cap and successor circle (core/README.md, "Bounded work per request", gives the figures).
  static_assert(sizeof(detail::SearchNode) + 12 + 24 * 3 / 2 <= kWorkspaceBytesPerCell);
  return kWorkspaceBytesPerCell * (width + 2) * (height + 2) + kWorkspaceConstantBytes;
}

std::size_t Engine::workspace_bound(std::size_t cells) {
  return kWorkspaceBytesPerCell * (3 * cells + 6) + kWorkspaceConstantBytes;
}

}  // namespace rstar::core
