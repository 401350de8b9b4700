#include "common/picture.hpp"

#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

namespace rstar::cli {
namespace {

constexpr Rgb kGridLineColour{215, 215, 220};
constexpr Rgb kStateColour{255, 140, 0};
constexpr Rgb kOutlineColour{0, 0, 0};
constexpr Rgb kMarginColour{200, 200, 205};
constexpr double kOutlineWidth = 1.5;
/// From this many pixels per cell on, cells get a thin border so they can be counted.
constexpr std::int32_t kGridLineScale = 8;
/// A ring marking a cell asked for: this wide inside its outline.
constexpr double kRingWidth = 3.0;

std::uint8_t towards(std::uint8_t from, std::uint8_t to, double t) {
  return static_cast<std::uint8_t>(std::lround(from + (to - from) * t));
}

/// The colour of a cell that is not blocked in the grid.
Rgb open_cell_colour(core::Cell c, const RobotLayers* robot) {
  if (robot == nullptr) return kFreeColour;
  if (robot->inflated && robot->inflated->is_blocked(c)) return kBandColour;
  if (!robot->costs.empty()) return cost_shade(robot->costs.at(c));
  return kFreeColour;
}

}  // namespace

Rgb cost_shade(std::uint8_t cost) {
  const double t = kCostShadeMax * static_cast<double>(cost) / core::CellCosts::kMaxCost;
  return {towards(kFreeColour.r, kBandColour.r, t), towards(kFreeColour.g, kBandColour.g, t),
          towards(kFreeColour.b, kBandColour.b, t)};
}

RobotLayers footprint_layers(const core::Grid& grid, double radius_cells, double inflation_cells,
                             double scaling_per_cell) {
  RobotLayers out;
  const bool band = radius_cells > 0;
  const bool costs = inflation_cells > radius_cells && scaling_per_cell > 0;
  if (!band && !costs) return out;
  const core::DistanceField field = core::distance_field(grid);
  if (band) out.inflated = core::inflate(field, radius_cells);
  if (costs) {
    out.costs = core::inflation_costs(field, radius_cells, inflation_cells, scaling_per_cell);
  }
  return out;
}

Canvas::Canvas(std::int32_t width, std::int32_t height, Rgb background)
    : width_(width), height_(height) {
  if (width < 1 || height < 1) throw std::invalid_argument("a canvas needs a positive size");
  pixels_.resize(static_cast<std::size_t>(width) * height * 3);
  fill_rect(0, 0, width, height, background);
}

Rgb Canvas::at(std::int32_t x, std::int32_t y) const {
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  return {pixels_.at(i), pixels_.at(i + 1), pixels_.at(i + 2)};
}

void Canvas::fill_rect(std::int32_t x0, std::int32_t y0, std::int32_t x1, std::int32_t y1,
                       Rgb colour) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, width_);
  y1 = std::min(y1, height_);
  for (std::int32_t y = y0; y < y1; ++y) {
    std::uint8_t* p = pixels_.data() + (static_cast<std::size_t>(y) * width_ + x0) * 3;
    for (std::int32_t x = x0; x < x1; ++x) {
      *p++ = colour.r;
      *p++ = colour.g;
      *p++ = colour.b;
    }
  }
}

void Canvas::fill_disk(double cx, double cy, double radius, Rgb colour) {
  const auto lo_x = static_cast<std::int32_t>(std::floor(cx - radius));
  const auto hi_x = static_cast<std::int32_t>(std::ceil(cx + radius));
  const auto lo_y = static_cast<std::int32_t>(std::floor(cy - radius));
  const auto hi_y = static_cast<std::int32_t>(std::ceil(cy + radius));
  const double r2 = radius * radius;
  for (std::int32_t y = std::max(lo_y, 0); y <= std::min(hi_y, height_ - 1); ++y) {
    for (std::int32_t x = std::max(lo_x, 0); x <= std::min(hi_x, width_ - 1); ++x) {
      const double dx = x + 0.5 - cx;
      const double dy = y + 0.5 - cy;
      if (dx * dx + dy * dy <= r2) fill_rect(x, y, x + 1, y + 1, colour);
    }
  }
}

void Canvas::stroke(double x0, double y0, double x1, double y1, double radius, Rgb colour) {
  const double length = std::hypot(x1 - x0, y1 - y0);
  // Stamp a disc every half pixel: cheap at these sizes, and round joins come for free.
  const auto steps = static_cast<std::int32_t>(std::ceil(length * 2));
  for (std::int32_t i = 0; i <= steps; ++i) {
    const double t = steps == 0 ? 0.0 : static_cast<double>(i) / steps;
    fill_disk(x0 + t * (x1 - x0), y0 + t * (y1 - y0), radius, colour);
  }
}

void Canvas::fill_ring(double cx, double cy, double inner, double outer, Rgb colour) {
  const auto lo_x = static_cast<std::int32_t>(std::floor(cx - outer));
  const auto hi_x = static_cast<std::int32_t>(std::ceil(cx + outer));
  const auto lo_y = static_cast<std::int32_t>(std::floor(cy - outer));
  const auto hi_y = static_cast<std::int32_t>(std::ceil(cy + outer));
  for (std::int32_t y = std::max(lo_y, 0); y <= std::min(hi_y, height_ - 1); ++y) {
    for (std::int32_t x = std::max(lo_x, 0); x <= std::min(hi_x, width_ - 1); ++x) {
      const double dx = x + 0.5 - cx;
      const double dy = y + 0.5 - cy;
      const double d2 = dx * dx + dy * dy;
      if (d2 > inner * inner && d2 <= outer * outer) fill_rect(x, y, x + 1, y + 1, colour);
    }
  }
}

void Canvas::write_png(const std::filesystem::path& file) const {
  const std::string name = file.string();
  if (stbi_write_png(name.c_str(), width_, height_, 3, pixels_.data(), width_ * 3) == 0) {
    throw std::runtime_error("cannot write PNG '" + name + "'");
  }
}

PictureLayout picture_layout(const core::Grid& grid) {
  PictureLayout layout;
  const std::int32_t side = std::max(grid.width(), grid.height());
  layout.scale = side <= 0 ? 1 : std::max<std::int32_t>(1, (kMinPictureSide + side - 1) / side);
  layout.marker_radius = std::max(5.0, layout.scale * 0.45);
  layout.margin = static_cast<std::int32_t>(std::ceil(layout.marker_radius + kOutlineWidth + 1));
  return layout;
}

Canvas draw_plan(const core::Grid& grid, core::Cell start, core::Cell goal,
                 const core::PlanResult& result, const RobotLayers* robot) {
  const PictureLayout layout = picture_layout(grid);
  const std::int32_t s = layout.scale;
  const std::int32_t o = layout.margin;
  Canvas canvas(grid.width() * s + 2 * o, grid.height() * s + 2 * o, kMarginColour);
  const bool grid_lines = s >= kGridLineScale;
  for (std::int32_t y = 0; y < grid.height(); ++y) {
    for (std::int32_t x = 0; x < grid.width(); ++x) {
      const std::int32_t px = o + x * s;
      const std::int32_t py = o + y * s;
      if (grid.is_blocked({x, y})) {
        canvas.fill_rect(px, py, px + s, py + s, kBlockedColour);
      } else if (grid_lines) {
        canvas.fill_rect(px, py, px + s, py + s, kGridLineColour);
        canvas.fill_rect(px + 1, py + 1, px + s, py + s, open_cell_colour({x, y}, robot));
      } else {
        canvas.fill_rect(px, py, px + s, py + s, open_cell_colour({x, y}, robot));
      }
    }
  }

  const double scale = s;
  const double offset = o;
  auto centre = [scale, offset](core::Cell c) {
    return std::pair{offset + (c.x + 0.5) * scale, offset + (c.y + 0.5) * scale};
  };
  const double state_radius = std::max(1.6, scale * 0.22);
  const double path_radius = std::max(1.6, scale * 0.18);
  const double marker_radius = layout.marker_radius;

  for (const core::Cell c : result.states) {
    const auto [x, y] = centre(c);
    canvas.fill_disk(x, y, state_radius, kStateColour);
  }
  const auto draw_path = [&](const std::vector<core::Cell>& path, double radius, Rgb colour) {
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const auto [x0, y0] = centre(path[i]);
      const auto [x1, y1] = centre(path[i + 1]);
      canvas.stroke(x0, y0, x1, y1, radius, colour);
    }
  };
  if (robot != nullptr) draw_path(robot->raw_path, path_radius * 1.8, kRawPathColour);
  draw_path(result.path, path_radius, kPathColour);
  if (robot != nullptr) {
    for (const auto& [asked, drawn, colour] : {std::tuple{robot->start_asked, start, kStartColour},
                                               std::tuple{robot->goal_asked, goal, kGoalColour}}) {
      if (!asked || *asked == drawn) continue;
      const auto [x, y] = centre(*asked);
      canvas.fill_ring(x, y, marker_radius - kRingWidth - kOutlineWidth,
                       marker_radius + kOutlineWidth, kOutlineColour);
      canvas.fill_ring(x, y, marker_radius - kRingWidth, marker_radius, colour);
    }
  }
  for (const auto& [cell, colour] :
       {std::pair{start, kStartColour}, std::pair{goal, kGoalColour}}) {
    const auto [x, y] = centre(cell);
    canvas.fill_disk(x, y, marker_radius + kOutlineWidth, kOutlineColour);
    canvas.fill_disk(x, y, marker_radius, colour);
  }
  return canvas;
}

}  // namespace rstar::cli
