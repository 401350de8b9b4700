#include "cli/plan_picture.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>
#include <variant>

#include "common/robot_options.hpp"
#include "rstar/core/costmap.hpp"
#include "rstar/core/map_frame.hpp"
#include "rstar/core/map_io.hpp"
#include "rstar/core/smoothing.hpp"

namespace rstar::cli {
namespace {

/// The grid the server plans on, and the resolution it reads, for a grid sent inline.
std::pair<core::Grid, double> grid_as_sent(const client::Request& sent) {
  if (const auto* grid = std::get_if<core::Grid>(&sent.grid)) {
    return {*grid, core::decimal_resolution(static_cast<float>(sent.grid_resolution))};
  }
  if (const auto* occupancy = std::get_if<client::OccupancyGrid>(&sent.grid)) {
    core::OccupancyOptions options;  // as the wire converts it (idl/src/convert.cpp)
    if (occupancy->occupied_threshold != 0) {
      options.occupied_threshold = occupancy->occupied_threshold;
    }
    options.unknown_is_blocked = !occupancy->unknown_is_free;
    return {
        core::grid_from_occupancy(occupancy->data, occupancy->width, occupancy->height, options),
        core::decimal_resolution(occupancy->resolution)};
  }
  throw std::invalid_argument("a picture needs the grid sent inline, not a map by reference");
}

core::Pose2D origin_sent(const client::Request& sent) {
  if (const auto* occupancy = std::get_if<client::OccupancyGrid>(&sent.grid)) {
    return {occupancy->origin_x, occupancy->origin_y, occupancy->origin_yaw};
  }
  return sent.grid_origin;
}

core::Grid flipped(const core::Grid& grid) {
  core::Grid out(grid.width(), grid.height());
  for (std::int32_t y = 0; y < grid.height(); ++y)
    for (std::int32_t x = 0; x < grid.width(); ++x)
      out.set_blocked({x, grid.height() - 1 - y}, grid.is_blocked({x, y}));
  return out;
}

core::CellCosts flipped(const core::CellCosts& costs) {
  core::CellCosts out(costs.width(), costs.height());
  for (std::int32_t y = 0; y < costs.height(); ++y)
    for (std::int32_t x = 0; x < costs.width(); ++x)
      out.set({x, costs.height() - 1 - y}, costs.at({x, y}));
  return out;
}

}  // namespace

RobotPicture robot_picture(const client::Request& sent, std::span<const core::Cell> reply_path,
                           std::span<const core::Cell> unsmoothed_path, bool image_rows) {
  const auto [grid, resolution] = grid_as_sent(sent);
  const FootprintCells cells = footprint_cells(sent.robot, resolution);
  RobotPicture out;
  RobotLayers& layers = out.layers;
  layers = footprint_layers(grid, cells.radius, cells.inflation, cells.scaling);
  // Costmap mode: the server's layer is the values' costs, raised to the inflation's where there
  // is one (idl/src/convert.cpp's occupancy_costs, under the same condition).
  const auto* occupancy = std::get_if<client::OccupancyGrid>(&sent.grid);
  if (sent.robot.costmap && occupancy != nullptr) {
    const std::int8_t threshold = occupancy->occupied_threshold != 0
                                      ? occupancy->occupied_threshold
                                      : core::OccupancyCostOptions{}.occupied_threshold;
    const bool any = std::ranges::any_of(occupancy->data, [&](std::int8_t v) {
      return (v > 0 && v < threshold) || (v < 0 && occupancy->unknown_is_free);
    });
    if (any) {
      core::OccupancyCostOptions options;
      options.occupied_threshold = threshold;
      options.unknown_cost = core::CellCosts::kMaxCost;
      const core::CellCosts values =
          core::costs_from_occupancy(occupancy->data, occupancy->width, occupancy->height, options);
      if (layers.costs.empty()) {
        layers.costs = values;
      } else {
        layers.costs.raise_to(values);
      }
    }
  }

  if (sent.robot.smooth && !reply_path.empty()) {
    core::SmoothingOptions options;
    options.diagonal = sent.query.diagonal;
    options.cell_costs = &layers.costs;  // an empty layer is none
    const core::Grid& planned_on = layers.inflated ? *layers.inflated : grid;
    if (unsmoothed_path.empty()) {
      out.raw_path_problem = "there is no plan without smoothing to compare";
    } else {
      const core::SmoothedPath smoothed = core::smooth_path(planned_on, unsmoothed_path, options);
      if (std::ranges::equal(smoothed.dense, reply_path)) {
        layers.raw_path.assign(unsmoothed_path.begin(), unsmoothed_path.end());
      } else {
        out.raw_path_problem =
            "the plan without smoothing does not smooth to the reply's path (did another server, "
            "or one of another version, plan it?)";
      }
    }
  }

  if (sent.robot.use_poses) {
    if (resolution > 0) {
      const core::MapFrame frame(origin_sent(sent), resolution, grid.width(), grid.height());
      layers.start_asked = frame.cell_at(sent.robot.start_pose);
      layers.goal_asked = frame.cell_at(sent.robot.goal_pose);
    }
  } else {
    layers.start_asked = sent.query.start;
    layers.goal_asked = sent.query.goal;
  }

  if (image_rows) {
    const std::int32_t h = grid.height();
    if (layers.inflated) layers.inflated = flipped(*layers.inflated);
    if (!layers.costs.empty()) layers.costs = flipped(layers.costs);
    for (core::Cell& c : layers.raw_path)
      c = flip_row(c, h);
    if (layers.start_asked) layers.start_asked = flip_row(*layers.start_asked, h);
    if (layers.goal_asked) layers.goal_asked = flip_row(*layers.goal_asked, h);
  }
  return out;
}

}  // namespace rstar::cli
