#pragma once
// Robot-ready requests (issue 16): the frame, the endpoints and the smoothing around
// core::Engine::plan. A worker hands a job's grid, query and robot members here and gets the
// plan with the reply's robot members. A request without robot members plans exactly as before
// (one Engine::plan on the request's grid and cells); its reply gains poses when the grid has a
// resolution.
//
// The way of a robot request: the planning grid is prepared (planning_grid); poses become cells
// through core::MapFrame (row 0 at the origin, nav_msgs/OccupancyGrid's order: a client sends a
// map_server image flipped into that order); the start is led out of the footprint band
// (core::choose_start, its exit prepended with core::with_exit); the goal is kept or moved within
// the tolerance (core::choose_goal), and on no_path the next connected piece's candidate is
// planned, all within the request's one budget; the path is smoothed (core::smooth_path) on the
// grid the plan used, under the query's diagonal rule; poses are the MapFrame poses of the path.
//
// Called by the worker threads; no state.

#include <cstdint>
#include <string>
#include <vector>

#include "footprint.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/map_frame.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/wire/convert.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::server {

/// The grids of one request: the map's obstacles (raw) and the grid the plan uses (inflated by
/// the robot's radius), and the inflation's cost layer (null without one); the footprint band is
/// the cells free in raw and blocked in inflated.
struct PlanningGrid {
  std::shared_ptr<const core::Grid> raw;
  Footprint footprint;
};

/// The planning grid for a request's robot members: the request's grid inflated by the robot's
/// radius with the inflation's costs (footprint.hpp), from `cache` when given (a held map's) or
/// built for this request. In costmap mode the costs of the grid's values (`values`, null when
/// they carry none) are the layer, or raise the inflation's when there is one.
wire::Checked<PlanningGrid> planning_grid(const std::shared_ptr<const core::Grid>& grid,
                                          const wire::RobotRequest& robot, FootprintCache* cache,
                                          const std::shared_ptr<const core::CellCosts>& values);

/// A plan with the reply's robot members.
struct RobotPlan {
  /// The whole path (a start's exit, the plan, smoothed when asked) and its telemetry:
  /// telemetry.length is the smoothed length when smoothed; telemetry.cost the cost of the path
  /// with a start's exit (core::cost_of_path), and when smoothed the cost of the waypoints'
  /// segments (straight cost × length + penalty × the cell costs' line integral / 252); time_us
  /// planning only (every goal candidate tried).
  core::PlanResult result;
  std::vector<core::Pose2D> poses;  ///< empty unless ok and the grid has a resolution
  core::Cell start_used;
  core::Cell goal_used;
  double planned_length = 0;  ///< straight + √2 · diagonal moves of the unsmoothed path
  std::int64_t smoothing_us = 0;
  std::string note;
};

/// Plans `query` on `grid` with the robot members (see the top of this file). Planning outcomes
/// are in result.status; throws only what Engine::plan throws.
/// `values`: the costs of the grid's occupancy values (wire::PlanJob::occupancy_costs), used in
/// costmap mode.
RobotPlan plan_for_robot(core::Engine& engine, const std::shared_ptr<const core::Grid>& grid,
                         core::Query query, const wire::RobotRequest& robot,
                         const core::Budget& budget, FootprintCache* cache = nullptr,
                         const std::shared_ptr<const core::CellCosts>& values = nullptr);

/// Moves the robot members into a reply that wire::to_reply made from plan.result: poses only
/// when the reply is ok (a path too long for a reply is not sent, nor are its poses).
void add_robot_members(RobotPlan&& plan, wire::PlanReplyMsg& reply);

}  // namespace rstar::server
