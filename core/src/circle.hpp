#pragma once
// The midpoint-circle cells around a state, from which R* draws its successors
// (Yakovlev, Baskin & Hramoin 2014, Fig. 1).

#include <cstdint>
#include <vector>

#include "rstar/core/grid.hpp"

namespace rstar::core::detail {

/// Offsets (dx, dy) of the distinct cells of the midpoint circle of the given radius, sorted by
/// (dy, dx) so that the order, and so every seeded draw from it, is the same everywhere.
std::vector<Cell> midpoint_circle(std::int32_t radius);
/// midpoint_circle(radius).size(), counted in O(radius) without building or sorting the cells.
std::size_t midpoint_circle_size(std::int32_t radius);

}  // namespace rstar::core::detail
