#include <cmath>
#include <cstdlib>
#include <string>

#include "rstar/core/planner.hpp"

namespace rstar::core {

double path_length(const std::vector<Cell>& path) {
  std::int64_t straight = 0;
  std::int64_t diagonal = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const bool diag = path[i].x != path[i - 1].x && path[i].y != path[i - 1].y;
    (diag ? diagonal : straight) += 1;
  }
  return static_cast<double>(straight) + std::sqrt(2.0) * static_cast<double>(diagonal);
}

std::string check_path(const Grid& grid, const std::vector<Cell>& path, Cell start, Cell goal,
                       DiagonalRule rule) {
  auto at = [](std::size_t i, Cell c) {
    return "cell " + std::to_string(i) + " (" + std::to_string(c.x) + "," + std::to_string(c.y) +
           ")";
  };
  if (path.empty()) return "the path is empty";
  if (path.front() != start) return "the path does not begin at the start";
  if (path.back() != goal) return "the path does not end at the goal";
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!grid.is_free(path[i])) return at(i, path[i]) + " is blocked or outside the grid";
    if (i == 0) continue;
    const Cell a = path[i - 1];
    const Cell b = path[i];
    const int dx = b.x - a.x;
    const int dy = b.y - a.y;
    if (std::abs(dx) > 1 || std::abs(dy) > 1 || (dx == 0 && dy == 0)) {
      return at(i, b) + " is not 8-adjacent to the cell before it";
    }
    if (dx != 0 && dy != 0) {
      const bool p = grid.is_free({a.x + dx, a.y});
      const bool q = grid.is_free({a.x, a.y + dy});
      if (rule == DiagonalRule::no_corner_cutting ? !(p && q) : !(p || q)) {
        return at(i, b) + " is reached by a diagonal step that cuts a corner";
      }
    }
  }
  return {};
}

}  // namespace rstar::core
