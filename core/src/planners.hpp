#pragma once
// The planners behind the Engine's seam.

#include <memory>

#include "rstar/core/planner.hpp"

namespace rstar::core::detail {

/// A* (weight 1) and weighted A*.
std::unique_ptr<Planner> make_astar_planner();
/// R*, both variants.
std::unique_ptr<Planner> make_rstar_planner();

/// Converts padded indices to cells.
std::vector<Cell> to_cells(const Grid& grid, const std::vector<std::uint32_t>& indices);

}  // namespace rstar::core::detail
