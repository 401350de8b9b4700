#include "circle.hpp"

#include <algorithm>

namespace rstar::core::detail {

std::vector<Cell> midpoint_circle(std::int32_t radius) {
  std::vector<Cell> cells;
  if (radius <= 0) return cells;
  std::int32_t x = radius;
  std::int32_t y = 0;
  std::int32_t err = 1 - radius;
  while (x >= y) {
    for (const Cell c : {Cell{x, y}, Cell{y, x}, Cell{-y, x}, Cell{-x, y}, Cell{-x, -y},
                         Cell{-y, -x}, Cell{y, -x}, Cell{x, -y}}) {
      cells.push_back(c);
    }
    ++y;
    if (err < 0) {
      err += 2 * y + 1;
    } else {
      --x;
      err += 2 * (y - x) + 1;
    }
  }
  std::sort(cells.begin(), cells.end(),
            [](Cell a, Cell b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  return cells;
}

}  // namespace rstar::core::detail
