#pragma once
// R*'s parameters and the bindings of Yakovlev, Baskin & Hramoin (2014) that set the ones a request
// leaves out from dist(start, goal) alone.

#include <cstdint>

#include "rstar/core/cost_model.hpp"

namespace rstar::core {

/// R* parameters as a request gives them; 0 means "set by the bindings".
/// delta is in user-facing cost units (the paper's 500 with costs 10/14; cells with octile costs).
struct RStarParams {
  std::int32_t k = 0;
  double delta = 0;
  std::int64_t m = 0;
};

/// The parameters a search actually runs with, after bindings and floors.
struct ResolvedRStarParams {
  std::int32_t k = 0;
  Cost delta = 0;                 ///< internal cost units
  std::int32_t radius_cells = 0;  ///< successor circle radius = delta / c_hv, in cells
  std::int64_t m = 0;
  double weight = 3.0;
};

/// Applies the bindings, in the paper's units (straight step = 10):
///   Δ = dist(s,g) / 10,  K = max(10, Δ / 20),  m = Δ / 5,
/// to every parameter left at 0, then the floors that keep short queries sane:
///   Δ ≥ c_hv (a radius of at least one cell), m ≥ Δ / c_hv (a local search can walk the radius),
///   1 ≤ K ≤ the number of cells on the successor circle.
/// With dist = 5000 and costs 10/14 this gives Δ = 500, K = 25, m = 100.
ResolvedRStarParams resolve_rstar_params(const RStarParams& given, double weight,
                                         Cost dist_start_goal, const CostModel& costs);

/// Number of distinct cells on the midpoint circle of the given radius (r ≥ 1).
std::int32_t circle_cell_count(std::int32_t radius);

}  // namespace rstar::core
