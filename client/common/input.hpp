#pragma once
// Reading the commands' inputs, turning every failure into an InputError that names the file or
// option and says what is wrong.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "rstar/core/grid.hpp"
#include "rstar/core/map_io.hpp"

namespace rstar::cli {

/// A Moving AI .map or a ROS .yaml (core::read_grid), a ROS map read under
/// ros_occupancy_options for its mode.
core::Grid load_grid(const std::filesystem::path& file);

/// How the tool turns a ROS map's occupancy values into blocked cells, by the map's mode. A
/// trinary map holds only 0, 100 and -1: the default options, as always. A scale or raw map
/// holds map_server's levels 0..100, of which 100 alone is an obstacle: occupied_threshold 100
/// (scale: map_server writes 100 above occupied_thresh; raw: map_server applies no threshold, and
/// Nav2's static layer takes >= 100 as lethal by default), so that its levels 1..99 stay free for
/// --costmap to cost. Unknown (-1) is blocked in every mode.
core::OccupancyOptions ros_occupancy_options(const core::RosMapMetadata& metadata);
std::vector<core::ScenarioProblem> load_scenario(const std::filesystem::path& file);

/// The cell `text` ("X,Y") names, checked to lie inside the grid; `option` names it in messages.
core::Cell cell_in_grid(const std::string& text, const core::Grid& grid, std::string_view option);

/// "W×H".
std::string size_text(const core::Grid& grid);

}  // namespace rstar::cli
