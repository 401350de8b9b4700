#include "rstar/core/rstar_params.hpp"

#include <algorithm>
#include <cmath>

#include "circle.hpp"

namespace rstar::core {

ResolvedRStarParams resolve_rstar_params(const RStarParams& given, double weight,
                                         Cost dist_start_goal, const CostModel& costs) {
  ResolvedRStarParams p;
  p.weight = weight == 0 ? 3.0 : weight;
  // Δ in internal units; the bindings work in the paper's units, where a straight step is 10.
  Cost delta = given.delta > 0
                   ? static_cast<Cost>(std::llround(given.delta * static_cast<double>(costs.scale)))
                   : dist_start_goal / 10;
  delta = std::max(delta, costs.straight);
  p.delta = delta;
  p.radius_cells =
      static_cast<std::int32_t>(std::min<Cost>(delta / costs.straight, Grid::kMaxSide));
  const double delta_paper =
      static_cast<double>(delta) * 10.0 / static_cast<double>(costs.straight);
  p.k = given.k > 0 ? given.k : std::max(10, static_cast<std::int32_t>(delta_paper / 20.0));
  p.k = std::clamp(p.k, 1, circle_cell_count(p.radius_cells));
  p.m = given.m > 0 ? given.m : static_cast<std::int64_t>(delta_paper / 5.0);
  p.m = std::max<std::int64_t>(p.m, p.radius_cells);
  return p;
}

std::int32_t circle_cell_count(std::int32_t radius) {
  return static_cast<std::int32_t>(detail::midpoint_circle(radius).size());
}

}  // namespace rstar::core
