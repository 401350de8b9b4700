#include "path_oracle.hpp"

#include <cmath>
#include <cstdlib>

namespace rstar::test::oracle {

namespace {

std::string at(std::size_t i, PlainCell c) {
  return "step " + std::to_string(i) + " (" + std::to_string(c.first) + "," +
         std::to_string(c.second) + ")";
}

}  // namespace

PathVerdict judge_path(const PlainGrid& grid, const std::vector<PlainCell>& path, PlainCell start,
                       PlainCell goal, std::int64_t straight, std::int64_t diagonal,
                       Diagonals rule) {
  PathVerdict v;
  const auto inside = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < grid.width && y < grid.height;
  };
  const auto free = [&](int x, int y) {
    return inside(x, y) &&
           !grid.blocked[static_cast<std::size_t>(y) * static_cast<std::size_t>(grid.width) +
                         static_cast<std::size_t>(x)];
  };
  if (grid.blocked.size() !=
      static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height)) {
    v.error = "the grid's flags do not match its size";
    return v;
  }
  if (path.empty()) {
    v.error = "the path is empty";
    return v;
  }
  if (path.front() != start) {
    v.error = "the path does not begin at the start";
    return v;
  }
  if (path.back() != goal) {
    v.error = "the path does not end at the goal";
    return v;
  }
  for (std::size_t i = 0; i < path.size(); ++i) {
    const auto [x, y] = path[i];
    if (!inside(x, y)) {
      v.error = at(i, path[i]) + " is outside the grid";
      return v;
    }
    if (!free(x, y)) {
      v.error = at(i, path[i]) + " is blocked";
      return v;
    }
    if (i == 0) continue;
    const auto [px, py] = path[i - 1];
    const int dx = x - px;
    const int dy = y - py;
    if (dx == 0 && dy == 0) {
      v.error = at(i, path[i]) + " repeats the cell before it";
      return v;
    }
    if (std::abs(dx) > 1 || std::abs(dy) > 1) {
      v.error = at(i, path[i]) + " is not next to the cell before it";
      return v;
    }
    if (dx != 0 && dy != 0) {
      // The two cells the diagonal passes between: beside the previous cell in x, and in y.
      const bool side_x = free(px + dx, py);
      const bool side_y = free(px, py + dy);
      const bool allowed = rule == Diagonals::both_sides_free ? side_x && side_y : side_x || side_y;
      if (!allowed) {
        v.error = at(i, path[i]) + " cuts a corner the diagonal rule forbids";
        return v;
      }
      ++v.diagonal_steps;
    } else {
      ++v.straight_steps;
    }
  }
  v.cost = straight * v.straight_steps + diagonal * v.diagonal_steps;
  v.length = static_cast<double>(v.straight_steps) +
             std::sqrt(2.0) * static_cast<double>(v.diagonal_steps);
  return v;
}

}  // namespace rstar::test::oracle
