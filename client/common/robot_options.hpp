#pragma once
// The robot-ready options of the planning commands (issue 16): poses in the map frame, the
// footprint, inflation, costmap, goal tolerance and smoothing, parsed and turned into the client
// library's RobotOptions; and how a ROS map travels with them.
//
// Rows. The tool reads a ROS map_server image with row 0 = the image's top row (load_grid),
// and its --start / --goal cells and printed paths are in that order. The wire's grid is
// nav_msgs/OccupancyGrid's: row 0 at the origin, rows along the origin's +y, which map_server
// gives the image's bottom row. So when robot options are given for a ROS map, the tool sends
// the grid with its rows flipped, with the YAML's resolution and origin, and flips the cells it
// sends (--start, --goal) and receives (path, start_used, goal_used); the server's poses are in
// the map frame and need no flip. Without robot options a ROS map is sent as before (no
// placement, no poses).

#include <cstdint>
#include <optional>
#include <string>

#include "rstar/client/client.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/map_frame.hpp"
#include "rstar/core/map_io.hpp"

namespace CLI {
class App;
}

namespace rstar::cli {

/// What the user asked for, as parsed.
struct RobotCliOptions {
  std::string start_pose;  ///< "X,Y[,YAW]" metres, metres, radians; empty = none
  std::string goal_pose;
  double radius = 0;      ///< metres
  std::string inflation;  ///< "M[,SCALING]": metres, per metre; empty = none
  bool costmap = false;
  double tolerance = 0;  ///< metres
  bool smooth = false;

  bool any() const {
    return !start_pose.empty() || !goal_pose.empty() || radius > 0 || !inflation.empty() ||
           costmap || tolerance > 0 || smooth;
  }
  bool poses() const { return !start_pose.empty() || !goal_pose.empty(); }
};

/// Adds --radius, --inflation, --costmap, --tolerance and --smooth, and with `poses`
/// --start-pose and --goal-pose, under an option group "Robot".
void add_robot_options(CLI::App& app, RobotCliOptions& options, bool poses);

/// Parses "X,Y" or "X,Y,YAW" (finite numbers; yaw 0 when left out). Throws std::invalid_argument
/// saying what is wrong.
core::Pose2D parse_pose(const std::string& text);

/// The library's RobotOptions. Both poses or neither: throws InputError for one pose alone, an
/// unparsable one or an unparsable --inflation.
client::RobotOptions make_robot_options(const RobotCliOptions& options);

/// The robot's footprint in cells, converted from a request's metres as the server converts them
/// (server/src/footprint.cpp): radius and inflation radius over the resolution, the cost scaling
/// factor (per metre) times it. `resolution` is the server's (core::decimal_resolution of the float
/// sent: a cell exactly at the inflation radius, 5 cells of 0.1 m from 0.5 m, has a cost with 0.1
/// and none with 0.100000001); all zero for a resolution ≤ 0.
struct FootprintCells {
  double radius = 0;
  double inflation = 0;
  double scaling = 0;  ///< per cell
};
FootprintCells footprint_cells(const client::RobotOptions& robot, double resolution);

/// The ROS map_server metadata of a .yaml / .yml map, nullopt for another map. Throws InputError
/// when the YAML cannot be read.
std::optional<core::RosMapMetadata> ros_metadata(const std::string& map_file);

/// `grid` (read from a ROS map by load_grid: row 0 = the image's top row) as the wire's
/// OccupancyGrid: rows flipped, with the YAML's resolution and origin. A trinary map is sent as
/// its grid, 0 free / 100 blocked, under the server's default threshold; a scale or raw map as its
/// own occupancy values (read again from metadata.image; InputError if they no longer fit `grid`)
/// with occupied_threshold 100 (ros_occupancy_options): the same cells blocked as in `grid`, and
/// the levels 1..99 costs under --costmap.
client::OccupancyGrid ros_grid_for_wire(const core::Grid& grid,
                                        const core::RosMapMetadata& metadata);
/// A cell between the two row orders (its own inverse).
inline core::Cell flip_row(core::Cell c, std::int32_t height) {
  return {c.x, height - 1 - c.y};
}

}  // namespace rstar::cli
