#include <chrono>

#include "grid_search.hpp"
#include "planners.hpp"

namespace rstar::core::detail {
namespace {

class AStarPlanner final : public Planner {
 public:
  explicit AStarPlanner(GridSearchSpace& space) : space_(space) {}

  void prepare(const Grid& grid) override { space_.reserve(grid.padded_size()); }

  PlanResult plan(const Grid& grid, const Query& query, const Budget& budget) override {
    const auto t0 = std::chrono::steady_clock::now();
    PlanResult result;
    Telemetry& t = result.telemetry;
    t.weight = query.algorithm == Algorithm::astar ? 1.0 : (query.weight == 0 ? 3.0 : query.weight);
    t.seed = query.seed;

    const SearchSetup setup{&grid, query.costs, t.weight,
                            make_cell_cost_table(query, cell_costs_) ? &cell_costs_ : nullptr};
    BudgetMeter meter(budget);
    const std::uint32_t source = grid.raw_index(query.start);
    const std::uint32_t target = grid.raw_index(query.goal);
    const SearchOutcome out =
        search_grid(setup, query.diagonal, space_, source, target, UINT64_MAX, meter);
    t.expansions = out.expansions;
    t.cells = out.generated;
    switch (out.end) {
      case SearchEnd::found:
        take_found_path(grid, space_, source, target, out.cost, query.costs, meter, result);
        break;
      case SearchEnd::exhausted:
      case SearchEnd::limit:
        result.status = Status::no_path;
        result.message = "the goal is not reachable from the start";
        break;
      case SearchEnd::budget:
        result.status = meter.status();
        result.message = meter.why();
        break;
    }
    t.time_us =
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    return result;
  }

 private:
  GridSearchSpace& space_;
  CellCostTable cell_costs_{};  ///< the query's, rebuilt per query (4 KiB)
};

}  // namespace

std::unique_ptr<Planner> make_astar_planner(GridSearchSpace& space) {
  return std::make_unique<AStarPlanner>(space);
}

}  // namespace rstar::core::detail
