#include "common/robot_options.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

#include "common/context.hpp"
#include "common/input.hpp"

namespace rstar::cli {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  return s;
}

/// Comma-separated finite numbers; `what` names them in messages.
std::vector<double> numbers(const std::string& text, const char* what) {
  std::vector<double> out;
  std::string_view rest(text);
  for (;;) {
    const auto comma = rest.find(',');
    const std::string_view part = trim(rest.substr(0, comma));
    double value = 0;
    const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
    if (part.empty() || ec != std::errc{} || ptr != part.data() + part.size() ||
        !std::isfinite(value)) {
      throw std::invalid_argument("'" + text + "' is not " + what + ": '" + std::string(part) +
                                  "' is not a finite number");
    }
    out.push_back(value);
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  return out;
}

std::string check_pose_text(const std::string& text) {
  try {
    (void)parse_pose(text);
    return {};
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
}

/// Nav2's inflation layer's default cost_scaling_factor (per metre).
constexpr double kNav2CostScaling = 10.0;

/// "M" or "M,SCALING", both ≥ 0; SCALING left out is Nav2's default.
std::pair<double, double> parse_inflation(const std::string& text) {
  const std::vector<double> v = numbers(text, "an inflation (M or M,SCALING)");
  if (v.size() > 2) {
    throw std::invalid_argument("'" + text + "' is not an inflation: expected M or M,SCALING");
  }
  if (v[0] < 0 || (v.size() == 2 && v[1] < 0)) {
    throw std::invalid_argument("'" + text + "': inflation and scaling must be >= 0");
  }
  return {v[0], v.size() == 2 ? v[1] : kNav2CostScaling};
}

std::string check_inflation_text(const std::string& text) {
  try {
    (void)parse_inflation(text);
    return {};
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
}

}  // namespace

void add_robot_options(CLI::App& app, RobotCliOptions& options, bool poses) {
  const std::string group = "Robot (over DDS; the server plans these)";
  if (poses) {
    app.add_option("--start-pose", options.start_pose,
                   "Start pose in the map frame: x,y[,yaw] in metres, metres, radians (needs a "
                   "map with a resolution: a ROS map_server .yaml); replaces --start")
        ->type_name("X,Y[,YAW]")
        ->check(check_pose_text)
        ->group(group);
    app.add_option("--goal-pose", options.goal_pose,
                   "Goal pose in the map frame: x,y[,yaw] in metres, metres, radians; its yaw is "
                   "the last pose's; replaces --goal")
        ->type_name("X,Y[,YAW]")
        ->check(check_pose_text)
        ->group(group);
  }
  app.add_option("--radius", options.radius, "Robot footprint radius in metres; 0 = a point")
      ->type_name("M")
      ->check(CLI::NonNegativeNumber)
      ->group(group);
  app.add_option("--inflation", options.inflation,
                 "Inflation radius in metres beyond the footprint, and the cost scaling factor "
                 "per metre (left out: 10, Nav2's inflation layer default; 0 = no inflation cost)")
      ->type_name("M[,SCALING]")
      ->check(check_inflation_text)
      ->group(group);
  app.add_flag("--costmap", options.costmap,
               "Occupancy values between free and the occupied threshold are traversal costs "
               "(with --inflation, each cell costs the larger of the two)")
      ->group(group);
  app.add_option("--tolerance", options.tolerance,
                 "Goal tolerance in metres: a blocked goal may move to a free cell this close")
      ->type_name("M")
      ->check(CLI::NonNegativeNumber)
      ->group(group);
  app.add_flag("--smooth", options.smooth,
               "Shorten the path with line-of-sight shortcuts (the reply's path is the dense "
               "smoothed path; length = the smoothed length)")
      ->group(group);
}

core::Pose2D parse_pose(const std::string& text) {
  const std::vector<double> v = numbers(text, "a pose (X,Y[,YAW])");
  if (v.size() < 2 || v.size() > 3) {
    throw std::invalid_argument("'" + text + "' is not a pose: expected X,Y or X,Y,YAW");
  }
  return {v[0], v[1], v.size() == 3 ? v[2] : 0.0};
}

client::RobotOptions make_robot_options(const RobotCliOptions& options) {
  client::RobotOptions r;
  if (options.start_pose.empty() != options.goal_pose.empty()) {
    throw InputError("--start-pose and --goal-pose go together (give both, or cells)");
  }
  try {
    if (!options.start_pose.empty()) {
      r.use_poses = true;
      r.start_pose = parse_pose(options.start_pose);
      r.goal_pose = parse_pose(options.goal_pose);
    }
    if (!options.inflation.empty()) {
      std::tie(r.inflation_radius, r.cost_scaling_factor) = parse_inflation(options.inflation);
    }
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  r.robot_radius = options.radius;
  r.costmap = options.costmap;
  r.goal_tolerance = options.tolerance;
  r.smooth = options.smooth;
  return r;
}

FootprintCells footprint_cells(const client::RobotOptions& robot, double resolution) {
  FootprintCells out;
  if (!(resolution > 0)) return out;
  out.radius = robot.robot_radius / resolution;
  out.inflation = robot.inflation_radius / resolution;
  out.scaling = robot.cost_scaling_factor * resolution;
  return out;
}

std::optional<core::RosMapMetadata> ros_metadata(const std::string& map_file) {
  std::string ext = std::filesystem::path(map_file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".yaml" && ext != ".yml") return std::nullopt;
  try {
    std::ifstream in(map_file, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open it");
    std::ostringstream text;
    text << in.rdbuf();
    return core::parse_ros_map_yaml(text.str(), map_file);
  } catch (const std::exception& e) {
    throw InputError("cannot read map '" + map_file + "': " + e.what());
  }
}

client::OccupancyGrid ros_grid_for_wire(const core::Grid& grid,
                                        const core::RosMapMetadata& metadata) {
  client::OccupancyGrid image;
  if (metadata.mode == "trinary") {
    image = client::to_occupancy(grid);
  } else {
    // A scale or raw map's own values: its levels 1..99 are what --costmap costs.
    core::RosOccupancy map;
    try {
      map = core::read_ros_occupancy(metadata);
    } catch (const std::exception& e) {
      throw InputError("cannot read map image '" + metadata.image.string() + "': " + e.what());
    }
    if (map.width != grid.width() || map.height != grid.height()) {
      throw InputError("map image '" + metadata.image.string() + "' is " +
                       std::to_string(map.width) + "x" + std::to_string(map.height) +
                       " now, the grid read from it " + std::to_string(grid.width()) + "x" +
                       std::to_string(grid.height()));
    }
    image.width = map.width;
    image.height = map.height;
    image.occupied_threshold = ros_occupancy_options(metadata).occupied_threshold;
    image.data = std::move(map.values);
  }
  client::OccupancyGrid out = image;
  const auto w = static_cast<std::size_t>(grid.width());
  const auto h = static_cast<std::size_t>(grid.height());
  for (std::size_t r = 0; r < h; ++r) {
    std::copy_n(image.data.begin() + static_cast<std::ptrdiff_t>(r * w), w,
                out.data.begin() + static_cast<std::ptrdiff_t>((h - 1 - r) * w));
  }
  out.resolution = static_cast<float>(metadata.resolution);
  out.origin_x = metadata.origin_x;
  out.origin_y = metadata.origin_y;
  out.origin_yaw = metadata.origin_yaw;
  return out;
}

}  // namespace rstar::cli
