#pragma once
// The planners behind the Engine's seam.

#include <memory>

#include "rstar/core/planner.hpp"

namespace rstar::core::detail {

class GridSearchSpace;

/// A* (weight 1) and weighted A*, searching in `space` (which must outlive the planner).
std::unique_ptr<Planner> make_astar_planner(GridSearchSpace& space);
/// R*, both variants; its local searches use `space`.
std::unique_ptr<Planner> make_rstar_planner(GridSearchSpace& space);

}  // namespace rstar::core::detail
