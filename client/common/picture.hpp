#pragma once
// Pictures of a plan: the grid, R*'s states of Γ, the path and the start and goal, as a PNG that is
// legible from a 10×10 grid up to a 512² map; for a robot-ready plan also the footprint band, the
// inflation cost and the path before smoothing.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "rstar/core/costmap.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/planner.hpp"

namespace rstar::cli {

struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
};

/// An RGB picture, row-major, (0,0) top left. Drawing outside it is clipped.
class Canvas {
 public:
  Canvas(std::int32_t width, std::int32_t height, Rgb background);

  std::int32_t width() const { return width_; }
  std::int32_t height() const { return height_; }
  Rgb at(std::int32_t x, std::int32_t y) const;

  void fill_rect(std::int32_t x0, std::int32_t y0, std::int32_t x1, std::int32_t y1, Rgb colour);
  /// Every pixel whose centre lies within `radius` of (cx, cy), in pixel units.
  void fill_disk(double cx, double cy, double radius, Rgb colour);
  /// A round-capped stroke of half-width `radius`.
  void stroke(double x0, double y0, double x1, double y1, double radius, Rgb colour);
  /// Every pixel whose centre lies farther than `inner` from (cx, cy) and within `outer`.
  void fill_ring(double cx, double cy, double inner, double outer, Rgb colour);

  /// Writes an 8-bit RGB PNG. Throws std::runtime_error when the file cannot be written.
  void write_png(const std::filesystem::path& file) const;

 private:
  std::int32_t width_;
  std::int32_t height_;
  std::vector<std::uint8_t> pixels_;
};

/// Pixels per cell (small grids are scaled up so the map is at least kMinPictureSide pixels wide or
/// tall), and the margin around the map that keeps start and goal markers on an edge whole.
inline constexpr std::int32_t kMinPictureSide = 500;
struct PictureLayout {
  std::int32_t scale = 1;
  std::int32_t margin = 0;
  double marker_radius = 0;
};
PictureLayout picture_layout(const core::Grid& grid);

/// The colours of a picture, for its legend (client/README.md) and its tests.
inline constexpr Rgb kFreeColour{255, 255, 255};
inline constexpr Rgb kBlockedColour{45, 45, 50};
inline constexpr Rgb kBandColour{150, 95, 200};  ///< free in the grid, blocked by the footprint
inline constexpr Rgb kPathColour{20, 90, 235};
inline constexpr Rgb kRawPathColour{0, 175, 150};  ///< the plan before smoothing
inline constexpr Rgb kStartColour{0, 175, 60};
inline constexpr Rgb kGoalColour{220, 20, 30};
/// A cell of inflation cost c (1..252) is kFreeColour moved towards kBandColour by
/// kCostShadeMax · c / 252 per channel (rounded), so it is never the band's colour and a higher
/// cost is never lighter.
inline constexpr double kCostShadeMax = 0.6;
Rgb cost_shade(std::uint8_t cost);

/// What a robot-ready plan (issue 16) adds to its picture, in the grid's cells and row order.
struct RobotLayers {
  /// The grid inflated by the robot's radius (core::inflate), nullopt without a radius: its
  /// blocked cells that are free in the grid are the footprint band.
  std::optional<core::Grid> inflated;
  /// The inflation cost beyond the band (core::inflation_costs); empty without one.
  core::CellCosts costs;
  /// The plan before smoothing, drawn under the path; empty when there is none to draw.
  std::vector<core::Cell> raw_path;
  /// The cells asked for; each is marked by a ring when the plan's start or goal is another cell.
  std::optional<core::Cell> start_asked;
  std::optional<core::Cell> goal_asked;
};

/// The footprint band and inflation cost of `grid` for a robot of radius_cells, an inflation
/// radius of inflation_cells and a cost scaling factor per cell, as the server builds them
/// (server/src/footprint.cpp): the band only for a radius > 0, the costs only when the inflation
/// radius exceeds the robot's and the factor is > 0.
RobotLayers footprint_layers(const core::Grid& grid, double radius_cells, double inflation_cells,
                             double scaling_per_cell);

/// Free cells white, blocked dark, Γ's states (result.states) as orange dots, the path as a blue
/// stroke, the start as a green and the goal as a red disc. With `robot`: the band in kBandColour,
/// cost cells shaded (cost_shade), the raw path as a wider teal stroke under the path, and a
/// green / red ring on a cell asked for that is not the start / goal drawn.
Canvas draw_plan(const core::Grid& grid, core::Cell start, core::Cell goal,
                 const core::PlanResult& result, const RobotLayers* robot = nullptr);

}  // namespace rstar::cli
