#pragma once
// Shared test helpers: the benchmark maps folder and a plain Dijkstra oracle written
// independently of the library's searches.

#include <filesystem>
#include <optional>

#include "path_oracle.hpp"
#include "rstar/core/cost_model.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/rng.hpp"

namespace rstar::test {

/// RSTAR_MAPS_DIR if it names an existing folder, else nullopt. Tests that need the maps call
/// GTEST_SKIP() with a message when this is empty.
std::optional<std::filesystem::path> maps_dir();

/// Optimal cost from start to goal by a plain Dijkstra over the 8-connected grid with its own
/// neighbour rule (no shared code with the library's searches); nullopt when unreachable.
std::optional<core::Cost> dijkstra_cost(const core::Grid& grid, core::Cell start, core::Cell goal,
                                        const core::CostModel& costs, core::DiagonalRule rule);

/// The independent oracle's verdict (path_oracle.hpp) on a planner's path, the grid and the path
/// handed to it as plain data and the cost model as its two step costs.
oracle::PathVerdict judge_path(const core::Grid& grid, const std::vector<core::Cell>& path,
                               core::Cell start, core::Cell goal, const core::CostModel& costs,
                               core::DiagonalRule rule);

/// A width × height grid whose cells are blocked independently with the given probability.
core::Grid random_grid(core::Rng& rng, int width, int height, double density);
/// A uniformly drawn free cell; the grid must have one.
core::Cell random_free(core::Rng& rng, const core::Grid& grid);

}  // namespace rstar::test
