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

std::size_t midpoint_circle_size(std::int32_t radius) {
  if (radius <= 0) return 0;
  std::size_t count = 0;
  std::int32_t x = radius;
  std::int32_t y = 0;
  std::int32_t err = 1 - radius;
  while (x >= y) {
    // The eight images of (x, y) are distinct but on the axes (y = 0) and the diagonals (x = y),
    // where they coincide in pairs; distinct steps never share an image.
    count += (y == 0 || x == y) ? 4 : 8;
    ++y;
    if (err < 0) {
      err += 2 * y + 1;
    } else {
      --x;
      err += 2 * (y - x) + 1;
    }
  }
  return count;
}

}  // namespace rstar::core::detail
