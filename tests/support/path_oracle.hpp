#pragma once
// An independent check of a planned path, written apart from rstar::core and sharing no code with
// it: it sees the grid as plain blocked flags and the path as plain (x, y) pairs, and judges them
// by the README's rules (8-connected moves over free cells, start and goal at the ends, the
// diagonal rule) and recomputes the path's cost from the two step costs alone. The oracle tests
// run every planner's paths through it, so a planner and the library's own check_path cannot
// agree on a wrong answer.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace rstar::test::oracle {

/// A width × height grid, row-major (index y * width + x); true = blocked.
struct PlainGrid {
  int width = 0;
  int height = 0;
  std::vector<bool> blocked;
};

/// (x, y).
using PlainCell = std::pair<int, int>;

enum class Diagonals : std::uint8_t {
  /// A diagonal step needs both cells beside it (the two orthogonal neighbours it passes between)
  /// free: the Moving AI rule.
  both_sides_free,
  /// A diagonal step needs at least one of them free: it may cut a corner, never squeeze between
  /// two diagonally touching blocked cells.
  one_side_free,
};

struct PathVerdict {
  /// Empty when the path is valid, else the first rule it breaks.
  std::string error;
  std::int64_t straight_steps = 0;
  std::int64_t diagonal_steps = 0;
  /// straight · straight_steps + diagonal · diagonal_steps.
  std::int64_t cost = 0;
  /// straight_steps + sqrt(2) · diagonal_steps: the Moving AI length.
  double length = 0.0;
  bool ok() const { return error.empty(); }
};

PathVerdict judge_path(const PlainGrid& grid, const std::vector<PlainCell>& path, PlainCell start,
                       PlainCell goal, std::int64_t straight, std::int64_t diagonal,
                       Diagonals rule);

}  // namespace rstar::test::oracle
