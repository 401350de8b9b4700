#pragma once
// Poses in the map frame and the one conversion between them and rstar's cells.
//
// Frames. The map frame is the frame a robot's poses are in (ROS `map`). The grid frame has its
// origin at the outer corner of cell (0, 0), its x axis along the grid's columns and its y axis
// along its rows; the grid frame's pose in the map frame is `origin`, exactly as
// nav_msgs/OccupancyGrid's `info.origin` (x, y and the yaw of its orientation).
//
// Rows. An rstar cell is (x = column, y = row), row 0 = the first row of the occupancy data.
// - RowOrder::occupancy_grid (nav_msgs/OccupancyGrid, core::grid_from_occupancy): data row 0 lies
//   at the origin and rows go along +y of the grid frame, so cell (c, r) covers the grid-frame
//   square [c·res, (c+1)·res) × [r·res, (r+1)·res) and its centre is ((c+0.5)·res, (r+0.5)·res).
// - RowOrder::image (a ROS map_server YAML + PGM read by core::read_ros_map, whose row 0 is the
//   image's top row): map_server puts the image's bottom row at `origin` (the YAML's origin is the
//   pose of the lower-left pixel's outer corner), so rstar's row r is OccupancyGrid row
//   height−1−r and cell (c, r) has its centre at ((c+0.5)·res, (height−r−0.5)·res).
//   MapFrame::for_ros_map makes this frame from the YAML's metadata.
//
// Cells are half-open squares: a point on the boundary between two cells belongs to the one with
// the larger grid-frame coordinate, and the grid's far edges (x = width·res, y = height·res in
// the grid frame) are outside. Grid-frame coordinates within 1e-9 cell of a cell boundary are
// taken to lie on it, so that rotation's rounding does not move boundary points between cells.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rstar/core/grid.hpp"

namespace rstar::core {

struct RosMapMetadata;

/// A pose in the map frame: metres, metres, radians (counter-clockwise from +x).
struct Pose2D {
  double x = 0;
  double y = 0;
  double yaw = 0;
  friend constexpr bool operator==(const Pose2D&, const Pose2D&) = default;
};

enum class RowOrder : std::uint8_t {
  /// Row 0 at the origin, rows along +y of the grid frame (nav_msgs/OccupancyGrid).
  occupancy_grid,
  /// Row 0 the farthest from the origin, rows along −y (a map_server image as read_ros_map reads
  /// it: row 0 = the image's top row).
  image,
};

/// The map frame's axis-aligned bounding box of the grid, metres.
struct MapExtent {
  double min_x = 0;
  double max_x = 0;
  double min_y = 0;
  double max_y = 0;
};

/// A resolution sent as a float (nav_msgs/OccupancyGrid's) as the decimal it was written from: the
/// shortest decimal that reads back as the same float (0.05f is 0.0500000007; a pose at 2.0 m
/// would land one cell short of the 40th boundary by that error). The server reads the wire's
/// resolution so, and a client that converts metres to cells as the server does uses the same.
double decimal_resolution(float resolution);

class MapFrame {
 public:
  /// Throws std::invalid_argument unless resolution is finite and > 0, the origin is finite and
  /// width, height are in 1..Grid::kMaxSide.
  MapFrame(Pose2D origin, double resolution, std::int32_t width, std::int32_t height,
           RowOrder rows = RowOrder::occupancy_grid);
  /// The frame of a map read by read_ros_map: origin and resolution from the YAML, RowOrder::image.
  static MapFrame for_ros_map(const RosMapMetadata& metadata, std::int32_t width,
                              std::int32_t height);

  const Pose2D& origin() const { return origin_; }
  double resolution() const { return resolution_; }
  std::int32_t width() const { return width_; }
  std::int32_t height() const { return height_; }
  RowOrder rows() const { return rows_; }

  /// The cell containing the map-frame point (x, y), or nullopt when it lies outside the grid or
  /// is not finite (outside_message says which way).
  std::optional<Cell> cell_at(double x, double y) const;
  std::optional<Cell> cell_at(const Pose2D& p) const { return cell_at(p.x, p.y); }
  /// The centre of a cell in the map frame, with the grid's yaw (origin().yaw). Cells outside the
  /// grid are converted too (the same affine map); in_bounds is the caller's to check.
  Pose2D centre(Cell c) const;
  /// One pose per cell at its centre. The yaw of pose i is the map-frame direction from pose i to
  /// pose i+1 (atan2, in [−π, π]); a repeated cell takes the previous yaw (leading repeats the
  /// first move's). The last pose takes goal_yaw when given, else the yaw of the segment before
  /// it; a path that never moves takes goal_yaw when given, else origin().yaw. Works for any cells:
  /// 8-adjacent paths and smoothed waypoints.
  std::vector<Pose2D> poses(std::span<const Cell> path,
                            std::optional<double> goal_yaw = std::nullopt) const;

  /// Poses along the segments between waypoints (a smoothed path), as a robot's controller wants
  /// them (Nav2's smoothers return poses along the path): every waypoint's centre, and between two
  /// waypoints evenly spaced points at most spacing_m metres apart, each with its segment's
  /// map-frame yaw; the last pose takes goal_yaw when given, else the last segment's yaw (yaws as
  /// poses()). Throws std::invalid_argument when spacing_m is not finite and > 0, or the result
  /// would hold more than kMaxPoses poses.
  std::vector<Pose2D> poses_along(std::span<const Cell> waypoints, double spacing_m,
                                  std::optional<double> goal_yaw = std::nullopt) const;
  static constexpr std::size_t kMaxPoses = std::size_t{1} << 24;

  MapExtent extent() const;
  /// "it spans x 0.0..10.0, y 0.0..5.0 in the map frame (origin yaw 0.52 rad)": the bounding box,
  /// for error messages.
  std::string describe_extent() const;
  /// "pose (12.3, -4.0) is outside the grid: it spans ..." (what a GOAL_INVALID carries).
  std::string outside_message(double x, double y) const;

 private:
  Pose2D origin_;
  double resolution_ = 1;
  std::int32_t width_ = 0;
  std::int32_t height_ = 0;
  RowOrder rows_ = RowOrder::occupancy_grid;
  double cos_ = 1;
  double sin_ = 0;
};

}  // namespace rstar::core
