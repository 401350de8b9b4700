#include "rstar/core/rstar_params.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "circle.hpp"

namespace rstar::core {

namespace {

constexpr NamedBindings kNamed[] = {{"paper", kPaperBindings}, {"tuned", kTunedBindings}};

}  // namespace

std::span<const NamedBindings> named_bindings() {
  return kNamed;
}

RStarBindings parse_bindings(std::string_view name) {
  for (const NamedBindings& n : kNamed) {
    if (n.name == name) return n.bindings;
  }
  throw std::invalid_argument("unknown parameter set '" + std::string(name) +
                              "': expected paper or tuned");
}

ResolvedRStarParams resolve_rstar_params(const RStarParams& given, double weight,
                                         Cost dist_start_goal, const CostModel& costs,
                                         const RStarBindings& bindings) {
  ResolvedRStarParams p;
  p.weight = weight == 0 ? bindings.w : weight;
  // Δ in internal units; the bindings work in the paper's units, where a straight step is 10.
  Cost delta =
      given.delta > 0
          ? static_cast<Cost>(std::llround(given.delta * static_cast<double>(costs.scale)))
          : static_cast<Cost>(std::floor(static_cast<double>(dist_start_goal) / bindings.a));
  delta = std::max(delta, costs.straight);
  p.delta = delta;
  p.radius_cells =
      static_cast<std::int32_t>(std::min<Cost>(delta / costs.straight, Grid::kMaxSide));
  const double delta_paper =
      static_cast<double>(delta) * 10.0 / static_cast<double>(costs.straight);
  p.k = given.k > 0 ? given.k
                    : std::max(bindings.b, static_cast<std::int32_t>(delta_paper / bindings.c));
  p.k = std::clamp(p.k, 1, circle_cell_count(p.radius_cells));
  p.m = given.m > 0 ? given.m : static_cast<std::int64_t>(delta_paper / bindings.d);
  p.m = std::max<std::int64_t>(p.m, p.radius_cells);
  return p;
}

BoundRequest bind_rstar_params(const RStarParams& given, double weight, Cost dist_start_goal,
                               const CostModel& costs, const RStarBindings& bindings) {
  const ResolvedRStarParams p =
      resolve_rstar_params(given, weight, dist_start_goal, costs, bindings);
  BoundRequest r;
  r.params.k = p.k;
  r.params.delta = costs.to_units(p.delta);
  r.params.m = p.m;
  r.weight = p.weight;
  return r;
}

std::int32_t circle_cell_count(std::int32_t radius) {
  return static_cast<std::int32_t>(detail::midpoint_circle_size(radius));
}

}  // namespace rstar::core
