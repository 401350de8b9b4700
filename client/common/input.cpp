#include "common/input.hpp"

#include <algorithm>
#include <cctype>
#include <exception>
#include <stdexcept>

#include "common/context.hpp"
#include "common/planner_options.hpp"

namespace rstar::cli {

core::OccupancyOptions ros_occupancy_options(const core::RosMapMetadata& metadata) {
  core::OccupancyOptions options;
  if (metadata.mode != "trinary") options.occupied_threshold = 100;
  return options;
}

core::Grid load_grid(const std::filesystem::path& file) {
  try {
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".yaml" || ext == ".yml") {
      const core::RosOccupancy map = core::read_ros_occupancy(file);
      return core::grid_from_occupancy(map.values, map.width, map.height,
                                       ros_occupancy_options(map.metadata));
    }
    return core::read_grid(file);
  } catch (const std::exception& e) {
    throw InputError("cannot read map '" + file.string() + "': " + e.what());
  }
}

std::vector<core::ScenarioProblem> load_scenario(const std::filesystem::path& file) {
  try {
    return core::read_movingai_scen(file);
  } catch (const std::exception& e) {
    throw InputError("cannot read scenario '" + file.string() + "': " + e.what());
  }
}

std::string size_text(const core::Grid& grid) {
  return std::to_string(grid.width()) + "x" + std::to_string(grid.height());
}

core::Cell cell_in_grid(const std::string& text, const core::Grid& grid, std::string_view option) {
  core::Cell cell;
  try {
    cell = parse_cell(text);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string(option) + ": " + e.what());
  }
  if (!grid.in_bounds(cell)) {
    throw InputError(std::string(option) + " " + text + " is outside the " + size_text(grid) +
                     " grid (x in 0.." + std::to_string(grid.width() - 1) + ", y in 0.." +
                     std::to_string(grid.height() - 1) + ")");
  }
  return cell;
}

}  // namespace rstar::cli
