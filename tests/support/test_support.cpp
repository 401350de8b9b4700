#include "test_support.hpp"

#include <cstdlib>
#include <functional>
#include <queue>
#include <utility>
#include <vector>

namespace rstar::test {

std::optional<std::filesystem::path> maps_dir() {
  const char* env = std::getenv("RSTAR_MAPS_DIR");
  if (env == nullptr || *env == '\0') return std::nullopt;
  std::error_code ec;
  if (!std::filesystem::is_directory(env, ec)) return std::nullopt;
  return std::filesystem::path(env);
}

std::optional<core::Cost> dijkstra_cost(const core::Grid& grid, core::Cell start, core::Cell goal,
                                        const core::CostModel& costs, core::DiagonalRule rule) {
  const int w = grid.width();
  const int h = grid.height();
  auto free = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < w && y < h && grid.is_free({x, y});
  };
  if (!free(start.x, start.y) || !free(goal.x, goal.y)) return std::nullopt;
  std::vector<core::Cost> dist(static_cast<std::size_t>(w) * h, core::kInfiniteCost);
  using Entry = std::pair<core::Cost, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  dist[start.y * w + start.x] = 0;
  open.push({0, start.y * w + start.x});
  while (!open.empty()) {
    const auto [d, id] = open.top();
    open.pop();
    if (d != dist[id]) continue;
    const int x = id % w;
    const int y = id / w;
    if (x == goal.x && y == goal.y) return d;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = x + dx;
        const int ny = y + dy;
        if (!free(nx, ny)) continue;
        const bool diagonal = dx != 0 && dy != 0;
        if (diagonal) {
          const bool a = free(x + dx, y);
          const bool b = free(x, y + dy);
          if (rule == core::DiagonalRule::no_corner_cutting ? !(a && b) : !(a || b)) continue;
        }
        const core::Cost nd = d + (diagonal ? costs.diagonal : costs.straight);
        const int nid = ny * w + nx;
        if (nd < dist[nid]) {
          dist[nid] = nd;
          open.push({nd, nid});
        }
      }
    }
  }
  return std::nullopt;
}

oracle::PathVerdict judge_path(const core::Grid& grid, const std::vector<core::Cell>& path,
                               core::Cell start, core::Cell goal, const core::CostModel& costs,
                               core::DiagonalRule rule) {
  oracle::PlainGrid plain{grid.width(), grid.height(), {}};
  plain.blocked.resize(static_cast<std::size_t>(grid.width()) * grid.height());
  for (int y = 0; y < grid.height(); ++y) {
    for (int x = 0; x < grid.width(); ++x)
      plain.blocked[static_cast<std::size_t>(y) * grid.width() + x] = !grid.is_free({x, y});
  }
  std::vector<oracle::PlainCell> cells;
  cells.reserve(path.size());
  for (const core::Cell c : path)
    cells.emplace_back(c.x, c.y);
  return oracle::judge_path(
      plain, cells, {start.x, start.y}, {goal.x, goal.y}, costs.straight, costs.diagonal,
      rule == core::DiagonalRule::no_corner_cutting ? oracle::Diagonals::both_sides_free
                                                    : oracle::Diagonals::one_side_free);
}

core::Grid random_grid(core::Rng& rng, int width, int height, double density) {
  core::Grid g(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (rng.uniform() < density) g.set_blocked({x, y}, true);
    }
  }
  return g;
}

core::Cell random_free(core::Rng& rng, const core::Grid& grid) {
  for (;;) {
    const core::Cell c{rng.between(0, grid.width() - 1), rng.between(0, grid.height() - 1)};
    if (grid.is_free(c)) return c;
  }
}

}  // namespace rstar::test
