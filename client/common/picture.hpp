#pragma once
// Pictures of a plan: the grid, R*'s states of Γ, the path and the start and goal, as a PNG that is
// legible from a 10×10 grid up to a 512² map.

#include <cstdint>
#include <filesystem>
#include <vector>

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

/// Free cells white, blocked dark, Γ's states (result.states) as orange dots, the path as a blue
/// stroke, the start as a green and the goal as a red disc.
Canvas draw_plan(const core::Grid& grid, core::Cell start, core::Cell goal,
                 const core::PlanResult& result);

}  // namespace rstar::cli
