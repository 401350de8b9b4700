// Robot-ready requests: frame, endpoints, smoothing. See robot.hpp.

#include "robot.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <utility>

#include "rstar/core/endpoints.hpp"
#include "rstar/core/smoothing.hpp"

namespace rstar::server {
namespace {

using wire::StatusCode;
using wire::Validation;

std::string metres(double x, double y) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", x, y);
  return buf;
}

core::PlanResult outcome(core::Status status, std::string message) {
  core::PlanResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

/// The frame of the request's grid, when it has a usable resolution and origin.
std::optional<core::MapFrame> frame_of(const core::Grid& grid, const wire::GridPlacement& p) {
  if (!(p.resolution > 0)) return std::nullopt;
  try {
    return core::MapFrame(p.origin, p.resolution, grid.width(), grid.height());
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

/// Poses for a smoothed path: one per dense cell at its centre, each with the yaw of the
/// waypoint segment it lies on (what the robot drives), the last one goal_yaw when given.
std::vector<core::Pose2D> smoothed_poses(const core::MapFrame& frame,
                                         const core::SmoothedPath& smoothed,
                                         std::optional<double> goal_yaw) {
  const std::vector<core::Pose2D> along = frame.poses(smoothed.waypoints, goal_yaw);
  std::vector<core::Pose2D> out;
  out.reserve(smoothed.dense.size());
  std::size_t segment = 0;  // the waypoint the current segment starts at
  for (const core::Cell c : smoothed.dense) {
    while (segment + 1 < smoothed.waypoints.size() && c == smoothed.waypoints[segment + 1] &&
           segment + 1 < along.size())
      ++segment;
    core::Pose2D p = frame.centre(c);
    p.yaw = along.empty() ? p.yaw : along[std::min(segment, along.size() - 1)].yaw;
    out.push_back(p);
  }
  if (!out.empty() && !along.empty()) out.back().yaw = along.back().yaw;
  return out;
}

}  // namespace

wire::Checked<PlanningGrid> planning_grid(const std::shared_ptr<const core::Grid>& grid,
                                          const wire::RobotRequest& robot, FootprintCache* cache,
                                          const std::shared_ptr<const core::CellCosts>& values) {
  const bool costmap = robot.costmap && values != nullptr && !values->empty();
  if (costmap && !values->matches(*grid)) {  // to_job builds both from one message
    return Validation::fail(StatusCode::internal, "the costmap's costs do not match its grid");
  }
  FootprintSpec spec = footprint_spec(robot);
  spec.raised_to_values = costmap && spec.has_costs();
  PlanningGrid out{grid, {}};
  const core::CellCosts* raise = spec.raised_to_values ? values.get() : nullptr;
  out.footprint = cache != nullptr && spec.any() ? cache->get(grid, spec, raise)
                                                 : build_footprint(grid, spec, raise);
  if (costmap && !out.footprint.costs) out.footprint.costs = values;  // the values' costs alone
  return out;
}

RobotPlan plan_for_robot(core::Engine& engine, const std::shared_ptr<const core::Grid>& grid_ptr,
                         core::Query query, const wire::RobotRequest& robot,
                         const core::Budget& budget, FootprintCache* cache,
                         const std::shared_ptr<const core::CellCosts>& values) {
  const core::Grid& grid = *grid_ptr;
  RobotPlan out;
  const std::optional<core::MapFrame> frame = frame_of(grid, robot.placement);
  const std::optional<double> goal_yaw =
      robot.use_poses ? std::optional<double>(robot.goal_pose.yaw) : std::nullopt;
  const auto finish = [&](RobotPlan& plan) {
    if (plan.result.status == core::Status::ok && frame) {
      plan.poses = frame->poses(plan.result.path, goal_yaw);
    }
    plan.planned_length = plan.result.telemetry.length;
  };

  if (!robot.any()) {  // today's request: exactly as before
    out.start_used = query.start;
    out.goal_used = query.goal;
    out.result = engine.plan(grid, query, budget);
    finish(out);
    return out;
  }

  const auto grids = planning_grid(grid_ptr, robot, cache, values);
  if (!grids) {
    out.result = outcome(core::Status::invalid_params, grids.problem().message);
    return out;
  }
  const core::Grid& raw = *grids->raw;
  const core::Grid& inflated = *grids->footprint.inflated;
  const core::CellCosts* costs = grids->footprint.costs.get();
  query.cell_costs = costs;

  if (robot.use_poses) {
    if (!frame) {  // to_robot refuses this; kept for a caller that did not check
      out.result = outcome(core::Status::invalid_params, "use_poses needs a resolution > 0");
      return out;
    }
    const auto start = frame->cell_at(robot.start_pose);
    if (!start) {
      out.result =
          outcome(core::Status::start_invalid,
                  "start " + frame->outside_message(robot.start_pose.x, robot.start_pose.y));
      return out;
    }
    const auto goal = frame->cell_at(robot.goal_pose);
    if (!goal) {
      out.result = outcome(core::Status::goal_invalid,
                           "goal " + frame->outside_message(robot.goal_pose.x, robot.goal_pose.y));
      return out;
    }
    query.start = *start;
    query.goal = *goal;
  }
  out.start_used = query.start;
  out.goal_used = query.goal;

  // The start, led out of the footprint band when it is inside.
  const core::StartChoice start = core::choose_start(raw, inflated, query.start, query.diagonal);
  if (start.status != core::Status::ok) {
    out.result = outcome(start.status, start.message);
    return out;
  }
  query.start = start.start;
  out.start_used = start.start;

  // The goal, moved within the tolerance when blocked; candidates one per connected piece.
  std::vector<core::Cell> candidates{query.goal};
  std::string goal_moved;
  if (robot.goal_tolerance > 0) {
    const double tolerance_cells = robot.goal_tolerance / robot.placement.resolution;
    core::GoalChoice choice =
        core::choose_goal(raw, inflated, query.goal, tolerance_cells, query.diagonal);
    if (choice.status != core::Status::ok) {
      std::string message = choice.message;
      if (robot.use_poses) {
        message = "goal " + metres(robot.goal_pose.x, robot.goal_pose.y) + ": " + message +
                  " (tolerance " + std::to_string(robot.goal_tolerance) + " m)";
      }
      out.result = outcome(choice.status, std::move(message));
      return out;
    }
    candidates = std::move(choice.candidates);
  }

  const core::Cell requested_goal = query.goal;
  std::int64_t planning_us = 0;
  std::size_t tried = 0;
  for (const core::Cell goal : candidates) {
    query.goal = goal;
    out.result = engine.plan(inflated, query, budget);
    planning_us += out.result.telemetry.time_us;
    ++tried;
    if (out.result.status != core::Status::no_path) break;
  }
  out.result.telemetry.time_us = planning_us;
  out.goal_used = query.goal;
  if (out.result.status == core::Status::no_path && tried > 1) {
    out.result.message += " (tried " + std::to_string(tried) +
                          " goals within the tolerance, one per connected piece)";
  }

  if (out.result.status == core::Status::ok) {
    out.result.path = core::with_exit(start, std::move(out.result.path));
    out.result.telemetry.length = core::path_length(out.result.path);
    out.result.telemetry.cost = core::cost_of_path(query, out.result.path);
    if (!start.exit_path.empty()) goal_moved = start.message;
    if (query.goal != requested_goal && frame) {
      const core::Pose2D used = frame->centre(query.goal);
      const core::Pose2D asked = robot.use_poses ? robot.goal_pose : frame->centre(requested_goal);
      const double away = std::hypot(used.x - asked.x, used.y - asked.y);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.2f", away);
      if (!goal_moved.empty()) goal_moved += "; ";
      goal_moved += "goal " + metres(asked.x, asked.y) + " is blocked; planned to " +
                    metres(used.x, used.y) + ", " + buf + " m away" +
                    (tried > 1 ? " (the nearer free cells are not connected to the start)" : "");
    }
  }
  out.note = std::move(goal_moved);

  if (out.result.status == core::Status::ok && robot.smooth) {
    out.planned_length = out.result.telemetry.length;
    const auto t0 = std::chrono::steady_clock::now();
    core::SmoothingOptions options;
    options.diagonal = query.diagonal;
    // Smoothing keeps off walls as the plan did: a shortcut may not raise the path's cost.
    options.cell_costs = costs;
    core::SmoothedPath smoothed = core::smooth_path(inflated, out.result.path, options);
    out.smoothing_us =
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    if (frame) out.poses = smoothed_poses(*frame, smoothed, goal_yaw);
    out.result.telemetry.length = smoothed.length;
    out.result.path = std::move(smoothed.dense);
    // The cost of what the robot drives, the waypoints' segments: the straight cost per cell of
    // length plus the cell costs' line integral at the plan's penalty (the continuous form of a
    // search's move cost). The dense path's cells would price a staircase (its steps are straight
    // but where a segment runs through a corner), dearer than the plan it shortens.
    const double per_cell = query.costs.to_units(query.costs.straight);
    out.result.telemetry.cost =
        per_cell * (smoothed.length + (costs != nullptr && !costs->empty()
                                           ? query.cost_penalty * smoothed.cost /
                                                 static_cast<double>(core::CellCosts::kMaxCost)
                                           : 0.0));
    return out;
  }
  finish(out);
  return out;
}

void add_robot_members(RobotPlan&& plan, wire::PlanReplyMsg& reply) {
  if (reply.status == StatusCode::ok) reply.poses = std::move(plan.poses);
  reply.start_used = plan.start_used;
  reply.goal_used = plan.goal_used;
  reply.planned_length = plan.planned_length;
  reply.smoothing_us = plan.smoothing_us;
  reply.note = std::move(plan.note);
}

}  // namespace rstar::server
