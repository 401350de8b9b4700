#pragma once
// Endpoints a robot can use (as nav_msgs/srv/GetPlan's `tolerance` and Nav2's planners): a goal
// replaced by a nearby free cell within a tolerance, and a start inside the robot's footprint band
// led out of it by the shortest way.
//
// Both take the raw grid (the map's obstacles) and the inflated grid (obstacles grown by the
// robot's footprint); the footprint band is the cells free in raw but blocked in inflated. The
// planner plans on the inflated grid, between the endpoints chosen here.
//
// Start. A robot is often inside the band (it was pushed, the map moved, it docked): Nav2's
// planners accept such a start. rstar does the same, but keeps the planned path out of the band:
// choose_start finds the shortest way (straight 1, diagonal √2) from the start over band cells to
// the nearest inflated-free cell, and the plan starts there; the exit path is prepended to the
// plan (with_exit). A start blocked in raw is an obstacle and stays start_invalid. The search
// expands band cells only (those of the start's band component), never the free space beyond.
//
// Goal. A goal free in inflated is kept. Otherwise the goal is the nearest inflated-free cell
// within `tolerance` cells (Euclidean, centre to centre), ties broken by smaller y then smaller x
// (row-major order). Whether it is reachable is the planner's to say: a full-grid search per
// request just to check would cost as much as planning. So choose_goal also lists alternatives,
// one per connected piece (8-connected under the query's diagonal rule, over inflated-free cells
// inside the tolerance disc) nearest first, each the nearest cell of its piece: when the planner
// answers no_path for one, cells connected to it inside the disc cannot do better, so the caller
// tries the next piece's. The work is O(disc cells · log) plus one plan per alternative tried.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "rstar/core/cost_model.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/status.hpp"

namespace rstar::core {

struct GoalChoice {
  /// ok or goal_invalid (outside the grid, or no inflated-free cell within the tolerance).
  Status status = Status::goal_invalid;
  /// The goal to plan to (candidates[0] when ok); the requested goal when goal_invalid.
  Cell goal;
  /// Euclidean distance from the requested goal to `goal`, cells; 0 when kept.
  double moved = 0;
  bool replaced = false;
  /// Why the goal was replaced or refused; empty when kept.
  std::string message;
  /// Nearest first, at most max_candidates: the nearest cell of each connected piece of the
  /// inflated-free cells within the tolerance disc; {goal} when kept.
  std::vector<Cell> candidates;
};

/// Throws std::invalid_argument when tolerance is negative or not finite, or the grids differ in
/// size. `rule` is the query's diagonal rule (it decides which cells are connected in the disc).
GoalChoice choose_goal(const Grid& raw, const Grid& inflated, Cell goal, double tolerance,
                       DiagonalRule rule = DiagonalRule::no_corner_cutting,
                       std::size_t max_candidates = 8);

struct StartChoice {
  /// ok or start_invalid (outside the grid, blocked in raw, or a band piece with no way out).
  Status status = Status::start_invalid;
  /// Where the plan starts: the requested start when it is free in inflated, else the exit cell.
  Cell start;
  /// Requested start to `start`, consecutive cells 8-adjacent and obeying `rule` on the raw grid,
  /// every cell but the last in the band; empty when the start was kept.
  std::vector<Cell> exit_path;
  /// Straight moves + √2 · diagonal moves of exit_path.
  double exit_length = 0;
  /// Band cells the search expanded.
  std::uint64_t expanded = 0;
  /// Why the start was moved or refused; empty when kept.
  std::string message;
};

/// Dijkstra over the band (diagonal steps obey `rule` on the raw grid), stopping at the first
/// inflated-free cell settled; among exits at the same distance the smaller (y, x) wins. Throws
/// std::invalid_argument when the grids differ in size.
StartChoice choose_start(const Grid& raw, const Grid& inflated, Cell start,
                         DiagonalRule rule = DiagonalRule::no_corner_cutting);

/// The robot's whole path: choice.exit_path followed by `planned` (which starts at choice.start,
/// so that cell appears once). `planned` unchanged when the start was kept or `planned` is empty
/// (no plan). Smoothing the whole path on the inflated grid keeps the exit's steps as they are
/// (no shortcut starts in the band).
std::vector<Cell> with_exit(const StartChoice& choice, std::vector<Cell> planned);

}  // namespace rstar::core
