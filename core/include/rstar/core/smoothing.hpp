#pragma once
// A post-pass that shortens a planned path of cells with line-of-sight shortcuts ("string
// pulling"), never through a blocked cell and never against the query's diagonal rule.
//
// Line of sight between cells a and b (on the grid the path was planned on, the inflated one):
// take the segment between their centres, and the cells whose closed squares it meets (its
// supercover). Every cell whose interior the segment crosses must be free. Where the segment runs
// exactly through a grid corner, it touches two more cells at that corner only (the two it does
// not cross):
// - DiagonalRule::no_corner_cutting: both must be free (the segment may not even touch a blocked
//   cell), as a diagonal step needs both orthogonal neighbours free;
// - DiagonalRule::corner_cutting: at least one must be free (it may graze a corner but never
//   squeeze between two diagonally touching obstacles), as a diagonal step needs one of them.
// A segment between centres never runs along a grid line, so these are the only cases. For a
// single step the test is exactly the planner's move rule.
//
// Costs. With a cell-cost layer (one byte per unpadded cell, row-major, 0 = no cost), the cost of
// a segment is the line integral of the cell cost along it: Σ cost(cell) · (length of the segment
// inside that cell), in cells; a path's cost is the sum over its segments (a straight grid step
// spends half its length in each of its two cells, a diagonal one likewise, its corner cells
// taking none). A shortcut is taken only if it does not raise that cost.
//
// Search. From each anchor, the candidate end is advanced by galloping (anchor+2, +3, +5, +9, …
// path cells) while the shortcut holds, then bisected between the last that held and the first
// that failed; the waypoint is that last one. Line of sight is not monotone along a path, so this
// is greedy, not the farthest visible cell; each shortcut is valid and replaces the sub-path it
// spans, so the result is never longer. A test costs O(|dx| + |dy|) of the segment, and each
// anchor O(log n) tests; the total is capped by SmoothingOptions::max_cells_checked.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rstar/core/cost_model.hpp"
#include "rstar/core/costmap.hpp"
#include "rstar/core/grid.hpp"

namespace rstar::core {

struct SmoothingOptions {
  DiagonalRule diagonal = DiagonalRule::no_corner_cutting;
  /// Null, or the cost layer the plan minimised (the grid's size; an empty layer is none): then a
  /// shortcut may not raise the path's cost. Not owned; it must outlive the call.
  const CellCosts* cell_costs = nullptr;
  /// Longest shortcut, in path cells spanned; 0 = no limit.
  std::size_t max_span = 0;
  /// Cells the line-of-sight tests may visit in all (checked before each test, so one segment's
  /// cells may go past it); past it no shortcut is taken and the rest of the path is kept as it
  /// is (SmoothedPath::complete is false). The default holds any path on any grid rstar accepts
  /// many times over.
  std::uint64_t max_cells_checked = std::uint64_t{1} << 32;
};

struct SmoothedPath {
  /// Start, the turning points, goal: consecutive waypoints in line of sight, usually not
  /// adjacent. Empty for an empty input.
  std::vector<Cell> waypoints;
  /// The cells the segments pass through, in order: consecutive cells 8-adjacent (a diagonal step
  /// only where a segment runs through a corner). For an input of free cells every cell is free
  /// and every step obeys the rule: a valid plan (check_path) on the same grid, for a reply that
  /// wants cells. Input cells that are blocked (a start's exit through the footprint band) are
  /// kept as they are: no shortcut starts or ends at a blocked cell.
  std::vector<Cell> dense;
  double length = 0;        ///< Σ Euclidean lengths of the waypoints' segments, cells
  double input_length = 0;  ///< straight + √2 · diagonal moves of the input
  double cost = 0;          ///< the cost layer's line integral along the waypoints (0 without)
  double input_cost = 0;    ///< the same along the input
  std::uint64_t cells_checked = 0;
  /// False when max_cells_checked stopped the pass early (the rest of the path is the input's).
  bool complete = true;
};

/// Throws std::invalid_argument when cell_costs is neither empty nor one per cell. The input is a
/// plan on `grid` (consecutive cells 8-adjacent, free, obeying the rule); steps of the input are
/// kept as they are, whatever they are.
SmoothedPath smooth_path(const Grid& grid, std::span<const Cell> path,
                         const SmoothingOptions& options = {});

/// Whether a and b are in line of sight on `grid` under `rule`, as defined above.
bool line_of_sight(const Grid& grid, Cell a, Cell b, DiagonalRule rule);

}  // namespace rstar::core
