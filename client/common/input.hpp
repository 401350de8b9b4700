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

/// A Moving AI .map or a ROS .yaml (core::read_grid).
core::Grid load_grid(const std::filesystem::path& file);
std::vector<core::ScenarioProblem> load_scenario(const std::filesystem::path& file);

/// The cell `text` ("X,Y") names, checked to lie inside the grid; `option` names it in messages.
core::Cell cell_in_grid(const std::string& text, const core::Grid& grid, std::string_view option);

/// "W×H".
std::string size_text(const core::Grid& grid);

}  // namespace rstar::cli
