#include "rstar/core/smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace rstar::core {

namespace {

// Walks the supercover of the segment between the centres of a and b, exactly, in integers: the
// segment crosses a column boundary at t = (1 + 2i) / (2|dx|) and a row boundary at
// t = (1 + 2j) / (2|dy|); when both fall at the same t it runs through a corner. Calls
// cell(c, t0, t1) for each crossed cell with the segment's parameter interval inside it, and
// corner(s1, s2) with the two cells touched at each corner; either returning false stops the walk
// (walk then returns false).
template <typename OnCell, typename OnCorner>
bool walk(Cell a, Cell b, OnCell&& cell, OnCorner&& corner) {
  const std::int64_t nx = std::abs(static_cast<std::int64_t>(b.x) - a.x);
  const std::int64_t ny = std::abs(static_cast<std::int64_t>(b.y) - a.y);
  const std::int32_t sx = b.x > a.x ? 1 : -1;
  const std::int32_t sy = b.y > a.y ? 1 : -1;
  std::int64_t ix = 0;
  std::int64_t iy = 0;
  Cell c = a;
  double t_prev = 0;
  while (ix < nx || iy < ny) {
    const std::int64_t lhs = (1 + 2 * ix) * ny;  // compares (1+2ix)/nx with (1+2iy)/ny
    const std::int64_t rhs = (1 + 2 * iy) * nx;
    const double t = lhs <= rhs ? static_cast<double>(1 + 2 * ix) / static_cast<double>(2 * nx)
                                : static_cast<double>(1 + 2 * iy) / static_cast<double>(2 * ny);
    if (!cell(c, t_prev, t)) return false;
    t_prev = t;
    if (lhs == rhs) {
      if (!corner(Cell{c.x + sx, c.y}, Cell{c.x, c.y + sy})) return false;
      c.x += sx;
      c.y += sy;
      ++ix;
      ++iy;
    } else if (lhs < rhs) {
      c.x += sx;
      ++ix;
    } else {
      c.y += sy;
      ++iy;
    }
  }
  return cell(c, t_prev, 1.0);
}

class Smoother {
 public:
  Smoother(const Grid& grid, const SmoothingOptions& options)
      : grid_(grid),
        options_(options),
        cells_(grid.padded_data()),
        costs_(options.cell_costs != nullptr && !options.cell_costs->empty()
                   ? options.cell_costs->padded_data()
                   : nullptr) {}

  // Line of sight; counts the cells it looks at. The walk of walk() on padded indices, without
  // the segment parameter: this is the hot loop.
  bool visible(Cell a, Cell b) {
    if (!grid_.in_bounds(a) || !grid_.in_bounds(b)) return false;
    const bool strict = options_.diagonal == DiagonalRule::no_corner_cutting;
    const std::int64_t nx = std::abs(static_cast<std::int64_t>(b.x) - a.x);
    const std::int64_t ny = std::abs(static_cast<std::int64_t>(b.y) - a.y);
    const std::int64_t step_x = b.x > a.x ? 1 : -1;
    const std::int64_t step_y =
        (b.y > a.y ? 1 : -1) * static_cast<std::int64_t>(grid_.padded_width());
    std::int64_t i = grid_.raw_index(a);
    // lhs − rhs of walk(), kept up to date by additions: (1 + 2ix)·ny − (1 + 2iy)·nx.
    std::int64_t diff = ny - nx;
    std::int64_t left = nx + ny;
    checked_ += static_cast<std::uint64_t>(nx + ny + 1);
    if (cells_[i] != Grid::kFree) return false;
    while (left > 0) {
      if (diff == 0) {
        const bool f1 = cells_[i + step_x] == Grid::kFree;
        const bool f2 = cells_[i + step_y] == Grid::kFree;
        if (strict ? !(f1 && f2) : !(f1 || f2)) return false;
        i += step_x + step_y;
        diff += 2 * ny - 2 * nx;
        left -= 2;
      } else if (diff < 0) {
        i += step_x;
        diff += 2 * ny;
        --left;
      } else {
        i += step_y;
        diff -= 2 * nx;
        --left;
      }
      if (cells_[i] != Grid::kFree) return false;
    }
    return true;
  }

  double cost(Cell a, Cell b) const {
    if (costs_ == nullptr) return 0;
    const double len = std::hypot(static_cast<double>(b.x - a.x), static_cast<double>(b.y - a.y));
    double sum = 0;
    walk(
        a, b,
        [&](Cell c, double t0, double t1) {
          sum += costs_[grid_.raw_index(c)] * (t1 - t0);
          return true;
        },
        [](Cell, Cell) { return true; });
    return sum * len;
  }

  std::uint64_t checked() const { return checked_; }

 private:
  const Grid& grid_;
  const SmoothingOptions& options_;
  const std::uint8_t* cells_;
  const std::uint8_t* costs_;  // padded as cells_; null without a layer
  std::uint64_t checked_ = 0;
};

double step_length(Cell a, Cell b) {
  return std::hypot(static_cast<double>(b.x - a.x), static_cast<double>(b.y - a.y));
}

}  // namespace

bool line_of_sight(const Grid& grid, Cell a, Cell b, DiagonalRule rule) {
  SmoothingOptions options;
  options.diagonal = rule;
  return Smoother(grid, options).visible(a, b);
}

SmoothedPath smooth_path(const Grid& grid, std::span<const Cell> path,
                         const SmoothingOptions& options) {
  if (const CellCosts* c = options.cell_costs; c != nullptr && !c->empty() && !c->matches(grid)) {
    throw std::invalid_argument(
        "the cost layer is " + std::to_string(c->width()) + " x " + std::to_string(c->height()) +
        " for a grid of " + std::to_string(grid.width()) + " x " + std::to_string(grid.height()));
  }
  SmoothedPath out;
  if (path.empty()) return out;
  Smoother s(grid, options);
  const std::size_t n = path.size();
  const bool costed = options.cell_costs != nullptr && !options.cell_costs->empty();
  // Prefix sums of the input's cost, so that a sub-path's cost is one subtraction.
  std::vector<double> prefix(costed ? n : 0, 0.0);
  for (std::size_t k = 1; k < n; ++k) {
    out.input_length += step_length(path[k - 1], path[k]);
    if (costed) prefix[k] = prefix[k - 1] + s.cost(path[k - 1], path[k]);
  }
  if (costed) out.input_cost = prefix[n - 1];

  bool exhausted = false;
  auto holds = [&](std::size_t i, std::size_t j) {
    if (options.max_span != 0 && j - i > options.max_span) return false;
    if (s.checked() >= options.max_cells_checked) {
      exhausted = true;
      return false;
    }
    if (!s.visible(path[i], path[j])) return false;
    if (!costed) return true;
    const double before = prefix[j] - prefix[i];
    return s.cost(path[i], path[j]) <= before + 1e-9 * std::max(1.0, before);
  };

  out.waypoints.push_back(path[0]);
  std::size_t i = 0;
  while (i + 1 < n) {
    if (exhausted) {
      out.waypoints.insert(out.waypoints.end(), path.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                           path.end());
      break;
    }
    std::size_t lo = i + 1;  // the next cell is always taken: it is the input's own step
    std::size_t hi = n;      // n = nothing has failed yet
    for (std::size_t step = 1; lo + 1 < n;) {
      const std::size_t probe = std::min(i + 1 + step, n - 1);
      if (holds(i, probe)) {
        lo = probe;
        step *= 2;
      } else {
        hi = probe;
        break;
      }
    }
    if (hi != n) {
      while (hi - lo > 1) {
        const std::size_t mid = lo + (hi - lo) / 2;
        (holds(i, mid) ? lo : hi) = mid;
      }
    }
    out.waypoints.push_back(path[lo]);
    i = lo;
    // Past the cap, holds() refuses every shortcut: the rest of the input stays as it is.
  }
  out.cells_checked = s.checked();
  out.complete = !exhausted;

  out.dense.push_back(out.waypoints[0]);
  for (std::size_t k = 1; k < out.waypoints.size(); ++k) {
    const Cell a = out.waypoints[k - 1];
    const Cell b = out.waypoints[k];
    out.length += step_length(a, b);
    if (costed) out.cost += s.cost(a, b);
    bool first = true;
    walk(
        a, b,
        [&](Cell c, double, double) {
          if (!first) out.dense.push_back(c);
          first = false;
          return true;
        },
        [](Cell, Cell) { return true; });
  }
  return out;
}

}  // namespace rstar::core
