#include "rstar/core/endpoints.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <queue>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace rstar::core {

namespace {

constexpr std::int32_t kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr std::int32_t kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

// Shortest form for a message: 1.5, 2, 1.41421.
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string cell_text(Cell c) {
  return "(" + std::to_string(c.x) + ", " + std::to_string(c.y) + ")";
}

void require_same_size(const Grid& raw, const Grid& inflated) {
  if (raw.width() != inflated.width() || raw.height() != inflated.height()) {
    throw std::invalid_argument("raw and inflated grids differ in size");
  }
}

// The step from c by (dx, dy) on `grid` under `rule`; `free` says which cells count as free.
template <typename Free>
bool can_step(Cell c, std::int32_t dx, std::int32_t dy, DiagonalRule rule, const Free& free) {
  if (!free(Cell{c.x + dx, c.y + dy})) return false;
  if (dx == 0 || dy == 0) return true;
  const bool a = free(Cell{c.x + dx, c.y});
  const bool b = free(Cell{c.x, c.y + dy});
  return rule == DiagonalRule::no_corner_cutting ? (a && b) : (a || b);
}

}  // namespace

GoalChoice choose_goal(const Grid& raw, const Grid& inflated, Cell goal, double tolerance,
                       DiagonalRule rule, std::size_t max_candidates) {
  require_same_size(raw, inflated);
  if (!std::isfinite(tolerance) || tolerance < 0) {
    throw std::invalid_argument("goal tolerance must be finite and >= 0 cells");
  }
  GoalChoice out;
  out.goal = goal;
  if (!inflated.in_bounds(goal)) {
    out.message = "goal " + cell_text(goal) + " is outside the " + std::to_string(raw.width()) +
                  "x" + std::to_string(raw.height()) + " grid";
    return out;
  }
  if (inflated.is_free(goal)) {
    out.status = Status::ok;
    out.candidates = {goal};
    return out;
  }
  const std::string why =
      raw.is_blocked(goal) ? "is blocked" : "is within the robot's footprint of an obstacle";
  // The tolerance disc, clipped to the grid.
  const auto reach = static_cast<std::int32_t>(
      std::min(std::floor(tolerance), static_cast<double>(Grid::kMaxSide)));
  const std::int32_t x0 = std::max(0, goal.x - reach);
  const std::int32_t x1 = std::min(inflated.width() - 1, goal.x + reach);
  const std::int32_t y0 = std::max(0, goal.y - reach);
  const std::int32_t y1 = std::min(inflated.height() - 1, goal.y + reach);
  const std::int32_t bw = x1 - x0 + 1;
  const std::int32_t bh = y1 - y0 + 1;
  const double tol2 = tolerance * tolerance;
  auto d2 = [&](Cell c) {
    const double dx = c.x - goal.x;
    const double dy = c.y - goal.y;
    return dx * dx + dy * dy;
  };
  auto local = [&](Cell c) {
    return static_cast<std::size_t>(c.y - y0) * static_cast<std::size_t>(bw) +
           static_cast<std::size_t>(c.x - x0);
  };
  auto in_disc = [&](Cell c) {
    return c.x >= x0 && c.x <= x1 && c.y >= y0 && c.y <= y1 && d2(c) <= tol2;
  };
  auto usable = [&](Cell c) { return in_disc(c) && inflated.is_free(c); };

  std::vector<Cell> cells;
  for (std::int32_t y = y0; y <= y1; ++y) {
    for (std::int32_t x = x0; x <= x1; ++x) {
      if (usable({x, y})) cells.push_back({x, y});
    }
  }
  if (cells.empty()) {
    out.message = "goal " + cell_text(goal) + " " + why +
                  " and no cell free of the robot's footprint lies within the tolerance of " +
                  number(tolerance) +
                  " cells: move the goal away from obstacles or raise the tolerance";
    return out;
  }
  std::sort(cells.begin(), cells.end(), [&](Cell a, Cell b) {
    const double da = d2(a);
    const double db = d2(b);
    if (da != db) return da < db;
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });
  // Label the connected pieces inside the disc, in order of distance, and keep the first cell met
  // of each piece: its nearest.
  constexpr std::uint32_t kUnlabelled = 0;
  std::vector<std::uint32_t> label(static_cast<std::size_t>(bw) * static_cast<std::size_t>(bh),
                                   kUnlabelled);
  std::vector<Cell> stack;
  std::uint32_t next_label = 1;
  for (const Cell c : cells) {
    if (label[local(c)] != kUnlabelled) continue;
    if (out.candidates.size() < std::max<std::size_t>(max_candidates, 1)) {
      out.candidates.push_back(c);
    }
    const std::uint32_t l = next_label++;
    label[local(c)] = l;
    stack.push_back(c);
    while (!stack.empty()) {
      const Cell u = stack.back();
      stack.pop_back();
      for (int k = 0; k < 8; ++k) {
        const Cell v{u.x + kDx[k], u.y + kDy[k]};
        if (!can_step(u, kDx[k], kDy[k], rule, usable) || label[local(v)] != kUnlabelled) continue;
        label[local(v)] = l;
        stack.push_back(v);
      }
    }
  }
  out.status = Status::ok;
  out.goal = out.candidates.front();
  out.moved = std::sqrt(d2(out.goal));
  out.replaced = true;
  out.message = "goal " + cell_text(goal) + " " + why + "; planning to " + cell_text(out.goal) +
                ", " + number(out.moved) + " cells away (tolerance " + number(tolerance) + ")";
  return out;
}

StartChoice choose_start(const Grid& raw, const Grid& inflated, Cell start, DiagonalRule rule) {
  require_same_size(raw, inflated);
  StartChoice out;
  out.start = start;
  if (!raw.in_bounds(start)) {
    out.message = "start " + cell_text(start) + " is outside the " + std::to_string(raw.width()) +
                  "x" + std::to_string(raw.height()) + " grid";
    return out;
  }
  if (raw.is_blocked(start)) {
    out.message = "start " + cell_text(start) + " is blocked";
    return out;
  }
  if (inflated.is_free(start)) {
    out.status = Status::ok;
    return out;
  }
  // Dijkstra with the octile integers, keyed by (cost, padded index) so ties settle row-major.
  const CostModel costs = CostModel::octile();
  struct Node {
    Cost g;
    std::uint32_t parent;
  };
  std::unordered_map<std::uint32_t, Node> nodes;
  using Entry = std::pair<Cost, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const std::uint32_t s = raw.raw_index(start);
  nodes[s] = {0, s};
  open.push({0, s});
  auto raw_free = [&](Cell c) { return raw.is_free(c); };
  while (!open.empty()) {
    const auto [g, i] = open.top();
    open.pop();
    const Cell u = raw.cell_of_raw(i);
    if (g != nodes[i].g) continue;
    if (inflated.is_free(u)) {
      for (std::uint32_t j = i;; j = nodes[j].parent) {
        out.exit_path.push_back(raw.cell_of_raw(j));
        if (j == s) break;
      }
      std::reverse(out.exit_path.begin(), out.exit_path.end());
      out.status = Status::ok;
      out.start = u;
      out.exit_length = costs.to_units(g);
      out.message = "start " + cell_text(start) +
                    " is within the robot's footprint of an obstacle; leaving it by " +
                    number(out.exit_length) + " cells to " + cell_text(u);
      return out;
    }
    ++out.expanded;
    for (int k = 0; k < 8; ++k) {
      if (!can_step(u, kDx[k], kDy[k], rule, raw_free)) continue;
      const std::uint32_t j = raw.raw_index({u.x + kDx[k], u.y + kDy[k]});
      const Cost ng = g + (kDx[k] != 0 && kDy[k] != 0 ? costs.diagonal : costs.straight);
      auto [it, fresh] = nodes.try_emplace(j, Node{ng, i});
      if (!fresh) {
        if (ng >= it->second.g) continue;
        it->second = {ng, i};
      }
      open.push({ng, j});
    }
  }
  out.message = "start " + cell_text(start) +
                " is within the robot's footprint of an obstacle and no free cell can be reached "
                "from it without crossing an obstacle";
  return out;
}

std::vector<Cell> with_exit(const StartChoice& choice, std::vector<Cell> planned) {
  if (choice.exit_path.empty() || planned.empty()) return planned;
  std::vector<Cell> out(choice.exit_path.begin(), choice.exit_path.end() - 1);
  out.insert(out.end(), planned.begin(), planned.end());
  return out;
}

}  // namespace rstar::core
