#pragma once
// R*'s parameters and the bindings of Yakovlev, Baskin & Hramoin (2014) that set the ones a request
// leaves out from dist(start, goal) alone.

#include <cstdint>
#include <span>
#include <string_view>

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

/// The coefficients of the bindings, in the paper's units (straight step = 10):
///   Δ = dist(s,g) / a,  K = max(b, Δ / c),  m = Δ / d,  and the weight w.
struct RStarBindings {
  double a = 10;
  std::int32_t b = 10;
  double c = 20;
  double d = 5;
  double w = 3;
  friend constexpr bool operator==(const RStarBindings&, const RStarBindings&) = default;
};

/// Yakovlev, Baskin & Hramoin (2014): Δ = dist/10, K = max(10, Δ/20), m = Δ/5, w = 3. The default.
inline constexpr RStarBindings kPaperBindings{10, 10, 20, 5, 3};
/// The best of 1,680 sets on generated training grids for R* tail_safe (`rstar-client experiment
/// --series fit`; tests/experiment/results/fit/report.md): Δ = dist/10, K = max(10, Δ/40),
/// m = Δ/7, w = 5. On the test grids its objective (expansions × length/optimal) is 7 % below
/// the paper's, with paths about 3.5 % longer: under the fit's 10 % margin, so opt-in only.
inline constexpr RStarBindings kTunedBindings{10, 10, 40, 7, 5};

/// A named set of bindings, as `--params` spells it.
struct NamedBindings {
  std::string_view name;
  RStarBindings bindings;
};
/// "paper" then "tuned".
std::span<const NamedBindings> named_bindings();
/// Throws std::invalid_argument naming the accepted names.
RStarBindings parse_bindings(std::string_view name);

/// Applies the bindings to every parameter left at 0 (and to weight 0), then the floors that keep
/// short queries sane:
///   Δ ≥ c_hv (a radius of at least one cell), m ≥ Δ / c_hv (a local search can walk the radius),
///   1 ≤ K ≤ the number of cells on the successor circle.
/// With the paper's bindings, dist = 5000 and costs 10/14 this gives Δ = 500, K = 25, m = 100.
ResolvedRStarParams resolve_rstar_params(const RStarParams& given, double weight,
                                         Cost dist_start_goal, const CostModel& costs,
                                         const RStarBindings& bindings = kPaperBindings);

/// The request that runs, under any bindings, exactly what `bindings` resolve to for this
/// dist(s,g): every parameter given explicitly (Δ in user-facing cost units). Lets a set other
/// than the paper's travel in a request that carries only K, Δ, m and w (the service's).
struct BoundRequest {
  RStarParams params;
  double weight = 0;
};
BoundRequest bind_rstar_params(const RStarParams& given, double weight, Cost dist_start_goal,
                               const CostModel& costs, const RStarBindings& bindings);

/// Number of distinct cells on the midpoint circle of the given radius (r ≥ 1).
std::int32_t circle_cell_count(std::int32_t radius);

}  // namespace rstar::core
