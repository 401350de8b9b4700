#pragma once
// What `plan --png` draws for a robot-ready request over DDS (issue 16): the footprint band and
// the inflation cost of the grid sent, the cells asked for, and with --smooth the plan before
// smoothing under the smoothed path.

#include <span>
#include <string>
#include <vector>

#include "common/picture.hpp"
#include "rstar/client/request.hpp"

namespace rstar::cli {

struct RobotPicture {
  RobotLayers layers;  ///< in the image's row order when built with image_rows
  /// Why the plan before smoothing is not drawn (empty when it is, or when nothing was smoothed).
  std::string raw_path_problem;
};

/// The layers of the picture of a reply to `sent` (a request with robot options as it went out,
/// its grid inline: a core::Grid or an OccupancyGrid), from cells in the wire's row order.
///
/// - The band and the cost layer are built from the grid sent, converted as the server converts
///   it (core::grid_from_occupancy with its threshold), with the server's metres→cells
///   conversion (footprint_cells over core::decimal_resolution of the resolution sent) and the same
///   core functions (footprint_layers).
/// - With smoothing, `reply_path` is the server's smoothed path and `unsmoothed_path` the path of
///   `sent` planned again without smoothing. That path is smoothed here as the server smooths
///   (server/src/robot.cpp: core::smooth_path on the inflated grid, the query's diagonal rule, the
///   plan's cost layer: the inflation's, raised to the values' in costmap mode; the other
///   options at their defaults). It becomes
///   layers.raw_path only when the result is `reply_path` cell for cell: then it is the plan the
///   server smoothed. Otherwise raw_path_problem says so (the second request planned otherwise:
///   by a server of another version, say), and only the smoothed path is drawn.
/// - start_asked / goal_asked: the request's cells, or the cells of its poses in the grid's frame
///   (none for a pose outside the grid).
/// image_rows: flip every row into the image's order (a ROS map, robot_options.hpp).
/// Throws std::invalid_argument for a grid given by reference (MapRef).
RobotPicture robot_picture(const client::Request& sent, std::span<const core::Cell> reply_path,
                           std::span<const core::Cell> unsmoothed_path, bool image_rows);

}  // namespace rstar::cli
