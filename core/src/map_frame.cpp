#include "rstar/core/map_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "rstar/core/map_io.hpp"

namespace rstar::core {

namespace {

constexpr double kBoundarySnap = 1e-9;  // cells

// floor(v), except that v within kBoundarySnap of an integer counts as that integer.
double snapped_floor(double v) {
  const double r = std::round(v);
  return std::abs(v - r) <= kBoundarySnap ? r : std::floor(v);
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

double decimal_resolution(float resolution) {
  if (!std::isfinite(resolution)) return static_cast<double>(resolution);
  for (int digits = 1; digits <= 9; ++digits) {  // 9 significant digits round-trip any float
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*g", digits, static_cast<double>(resolution));
    const double value = std::strtod(buf, nullptr);
    if (static_cast<float>(value) == resolution) return value;
  }
  return static_cast<double>(resolution);
}

MapFrame::MapFrame(Pose2D origin, double resolution, std::int32_t width, std::int32_t height,
                   RowOrder rows)
    : origin_(origin), resolution_(resolution), width_(width), height_(height), rows_(rows) {
  if (!std::isfinite(resolution) || resolution <= 0) {
    throw std::invalid_argument("map resolution must be finite and > 0 metres per cell, got " +
                                std::to_string(resolution));
  }
  if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(origin.yaw)) {
    throw std::invalid_argument("map origin must be finite");
  }
  if (width < 1 || height < 1 || width > Grid::kMaxSide || height > Grid::kMaxSide) {
    throw std::invalid_argument("map size " + std::to_string(width) + "x" + std::to_string(height) +
                                " is outside 1.." + std::to_string(Grid::kMaxSide));
  }
  cos_ = std::cos(origin.yaw);
  sin_ = std::sin(origin.yaw);
}

MapFrame MapFrame::for_ros_map(const RosMapMetadata& metadata, std::int32_t width,
                               std::int32_t height) {
  return MapFrame({metadata.origin_x, metadata.origin_y, metadata.origin_yaw}, metadata.resolution,
                  width, height, RowOrder::image);
}

std::optional<Cell> MapFrame::cell_at(double x, double y) const {
  if (!std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
  // Into the grid frame (the inverse rotation), then into cells.
  const double dx = x - origin_.x;
  const double dy = y - origin_.y;
  const double gx = (cos_ * dx + sin_ * dy) / resolution_;
  const double gy = (-sin_ * dx + cos_ * dy) / resolution_;
  const double col = snapped_floor(gx);
  const double row_from_origin = snapped_floor(gy);
  if (col < 0 || col >= width_ || row_from_origin < 0 || row_from_origin >= height_) {
    return std::nullopt;
  }
  const auto c = static_cast<std::int32_t>(col);
  const auto r = static_cast<std::int32_t>(row_from_origin);
  return Cell{c, rows_ == RowOrder::occupancy_grid ? r : height_ - 1 - r};
}

Pose2D MapFrame::centre(Cell c) const {
  const double gx = (c.x + 0.5) * resolution_;
  const double row_from_origin = rows_ == RowOrder::occupancy_grid ? c.y : height_ - 1 - c.y;
  const double gy = (row_from_origin + 0.5) * resolution_;
  return {origin_.x + cos_ * gx - sin_ * gy, origin_.y + sin_ * gx + cos_ * gy, origin_.yaw};
}

std::vector<Pose2D> MapFrame::poses(std::span<const Cell> path,
                                    std::optional<double> goal_yaw) const {
  std::vector<Pose2D> out;
  out.reserve(path.size());
  for (const Cell c : path)
    out.push_back(centre(c));
  if (out.empty()) return out;
  const std::size_t n = out.size();
  auto direction = [&](std::size_t i) {
    return std::atan2(out[i + 1].y - out[i].y, out[i + 1].x - out[i].x);
  };
  // Leading repeated cells take the first move's yaw; a path that never moves, the fallback.
  double yaw = goal_yaw.value_or(origin_.yaw);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (!(path[i] == path[i + 1])) {
      yaw = direction(i);
      break;
    }
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (!(path[i] == path[i + 1])) yaw = direction(i);
    out[i].yaw = yaw;
  }
  out.back().yaw = goal_yaw ? *goal_yaw : (n == 1 ? origin_.yaw : yaw);
  return out;
}

std::vector<Pose2D> MapFrame::poses_along(std::span<const Cell> waypoints, double spacing_m,
                                          std::optional<double> goal_yaw) const {
  if (!std::isfinite(spacing_m) || spacing_m <= 0) {
    throw std::invalid_argument("pose spacing must be finite and > 0 metres");
  }
  const std::vector<Pose2D> corners = poses(waypoints, goal_yaw);
  std::vector<std::size_t> pieces(corners.empty() ? 0 : corners.size() - 1);
  std::size_t total = corners.size();
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const double len = std::hypot(corners[i + 1].x - corners[i].x, corners[i + 1].y - corners[i].y);
    const double k = std::max(1.0, std::ceil(len / spacing_m - 1e-9));
    if (k > static_cast<double>(kMaxPoses) || total + static_cast<std::size_t>(k) > kMaxPoses) {
      throw std::invalid_argument("poses at " + std::to_string(spacing_m) +
                                  " m spacing would exceed " + std::to_string(kMaxPoses));
    }
    pieces[i] = static_cast<std::size_t>(k);
    total += pieces[i] - 1;
  }
  std::vector<Pose2D> out;
  out.reserve(total);
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Pose2D& a = corners[i];
    const Pose2D& b = corners[i + 1];
    for (std::size_t j = 0; j < pieces[i]; ++j) {
      const double t = static_cast<double>(j) / static_cast<double>(pieces[i]);
      out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.yaw});
    }
  }
  if (!corners.empty()) out.push_back(corners.back());
  return out;
}

MapExtent MapFrame::extent() const {
  const double w = width_ * resolution_;
  const double h = height_ * resolution_;
  MapExtent e{origin_.x, origin_.x, origin_.y, origin_.y};
  for (const auto& [gx, gy] : {std::pair{w, 0.0}, std::pair{0.0, h}, std::pair{w, h}}) {
    const double x = origin_.x + cos_ * gx - sin_ * gy;
    const double y = origin_.y + sin_ * gx + cos_ * gy;
    e.min_x = std::min(e.min_x, x);
    e.max_x = std::max(e.max_x, x);
    e.min_y = std::min(e.min_y, y);
    e.max_y = std::max(e.max_y, y);
  }
  return e;
}

std::string MapFrame::describe_extent() const {
  const MapExtent e = extent();
  return "it spans x " + fixed(e.min_x, 2) + ".." + fixed(e.max_x, 2) + ", y " + fixed(e.min_y, 2) +
         ".." + fixed(e.max_y, 2) + " in the map frame (origin yaw " + fixed(origin_.yaw, 2) +
         " rad" + (origin_.yaw != 0 ? ", so not all of that box is grid" : "") + ")";
}

std::string MapFrame::outside_message(double x, double y) const {
  return "pose (" + fixed(x, 2) + ", " + fixed(y, 2) +
         ") is outside the grid: " + describe_extent();
}

}  // namespace rstar::core
