#pragma once
// Readers and writers for the grid formats rstar accepts: Moving AI .map / .map.scen, ROS
// map_server .yaml + .pgm, and nav_msgs/OccupancyGrid-style occupancy values.
// Every reader throws MapFormatError with the file, the line where it applies, and what is wrong,
// as "<file>:<line>: <what>" (or "<file>: <what>"); sizes outside 1..Grid::kMaxSide are refused
// before anything is allocated. Writers throw std::runtime_error when the file cannot be written.

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rstar/core/grid.hpp"

namespace rstar::core {

class MapFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ---- Occupancy values (0..100, -1 unknown), the nav_msgs/OccupancyGrid convention -------------
struct OccupancyOptions {
  /// A cell is blocked when its value is ≥ this (ROS map_server's occupied_thresh 0.65).
  std::int8_t occupied_threshold = 65;
  /// Unknown cells (-1) are blocked unless this is false.
  bool unknown_is_blocked = true;
};
/// Row-major values, row 0 first. Throws std::invalid_argument if the size does not match or a
/// value is outside -1..100.
Grid grid_from_occupancy(std::span<const std::int8_t> values, std::int32_t width,
                         std::int32_t height, const OccupancyOptions& options = {});

// ---- Moving AI ----------------------------------------------------------------------------------
/// `type octile / height H / width W / map` then H rows of W characters; `.` `G` `S` free,
/// `@` `O` `T` `W` blocked (rstar has no water rule). CRLF, a missing final newline, trailing blank
/// lines and width before height are fine; any other type than octile is refused. The writer
/// emits `.` and `@` with LF line endings.
Grid parse_movingai_map(std::string_view text, const std::string& source = "<memory>");
Grid read_movingai_map(const std::filesystem::path& file);
std::string format_movingai_map(const Grid& grid);
void write_movingai_map(const Grid& grid, const std::filesystem::path& file);

struct ScenarioProblem {
  std::int32_t bucket = 0;
  std::string map;
  std::int32_t map_width = 0;
  std::int32_t map_height = 0;
  Cell start;
  Cell goal;
  double optimal_length = 0;
};
/// `version 1` then tab-separated lines: bucket map width height sx sy gx gy optimal. Lines
/// without a tab are split on whitespace; blank lines are skipped. Start and goal must lie inside
/// the declared map size. The writer prints optimal lengths in the shortest form that reads back
/// to the same double, and throws std::invalid_argument for a map name with a tab or line break.
std::vector<ScenarioProblem> parse_movingai_scen(std::string_view text,
                                                 const std::string& source = "<memory>");
std::vector<ScenarioProblem> read_movingai_scen(const std::filesystem::path& file);
std::string format_movingai_scen(const std::vector<ScenarioProblem>& problems);
void write_movingai_scen(const std::vector<ScenarioProblem>& problems,
                         const std::filesystem::path& file);

// ---- ROS map_server ---------------------------------------------------------------------------
struct RosMapMetadata {
  std::filesystem::path image;  ///< resolved against the YAML file's folder
  double resolution = 0;        ///< metres per cell
  double origin_x = 0;
  double origin_y = 0;
  double origin_yaw = 0;
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  std::string mode = "trinary";
};
struct RosMap {
  RosMapMetadata metadata;
  /// The map as occupancy values (-1..100, see read_ros_occupancy), row 0 = the image's top row.
  std::vector<std::int8_t> occupancy;
  Grid grid;  ///< occupancy converted with the given OccupancyOptions
};
/// A ROS map's occupancy values, as map_server publishes them, without a grid.
struct RosOccupancy {
  RosMapMetadata metadata;
  std::int32_t width = 0;
  std::int32_t height = 0;
  /// width × height values in -1..100, in the image's row order: row 0 = the image's top row.
  /// (nav_msgs/OccupancyGrid, as map_server publishes it, starts with the image's bottom row.)
  std::vector<std::int8_t> values;
};
/// The YAML file plus its binary PGM (P5, maxval M ≤ 255) as map_server's three modes read it
/// (nav2_map_server `loadMapFromFile`, the pixel-by-pixel version), with p = (M − v)/M, or v/M
/// with negate:
///   - trinary: 100 when p > occupied_thresh, 0 when p < free_thresh, else −1;
///   - scale: 100 when p > occupied_thresh, 0 when p < free_thresh, else
///     rint(100 · (p − free_thresh)/(occupied_thresh − free_thresh)), ties to even: 0..100, so a
///     pixel just under occupied_thresh may give 100 too. A PGM has no alpha channel, so never −1
///     (map_server's unknown in scale mode is a transparent pixel). The YAML must have
///     free_thresh < occupied_thresh;
///   - raw: the pixel itself, scaled to 8 bits (round(255 · v/M), v when M = 255), when it is
///     ≤ 100, else −1; negate and the thresholds do not apply (as in nav2_map_server; ROS 1's
///     map_server negates raw pixels and does not make those above 100 unknown).
/// (ROS 1's map_server and Nav2's first loader scale with 99 · ratio, truncated; Nav2's newer
/// loader compares floats with ≥ / ≤. map_server's pixels go through ImageMagick, which rounds a
/// pixel of maxval < 255 to its own depth first: an edge case there may fall the other way.)
/// `#` comments in the PGM header are fine; ASCII P2 and 16-bit images are refused, as are a
/// truncated pixel block and pixels above maxval.
RosOccupancy read_ros_occupancy(const std::filesystem::path& yaml_file);
/// The same from metadata already parsed: reads metadata.image.
RosOccupancy read_ros_occupancy(const RosMapMetadata& metadata);
/// The same from the PGM image's bytes. Errors name metadata.image.
RosOccupancy parse_ros_occupancy(const RosMapMetadata& metadata, std::string_view pgm);

/// read_ros_occupancy, then the grid of its values under `options` (grid_from_occupancy). The
/// options apply to every mode alike: on a scale or raw map, where map_server's obstacles are
/// the cells of value 100, occupied_threshold 100 blocks those and no others.
RosMap read_ros_map(const std::filesystem::path& yaml_file, const OccupancyOptions& options = {});
/// Required keys: image, resolution (> 0), origin ([x, y, yaw]), negate (0/1 or a YAML bool),
/// occupied_thresh and free_thresh (0 ≤ free ≤ occupied ≤ 1; free < occupied in scale mode);
/// mode trinary (the default), scale or raw. A relative image path is resolved against
/// yaml_file's folder; the image itself is not opened here.
RosMapMetadata parse_ros_map_yaml(std::string_view text, const std::filesystem::path& yaml_file);
/// parse_ros_occupancy, then the grid under `options` (read_ros_map is parse_ros_map_yaml, then
/// this on the bytes of metadata.image). Errors name metadata.image.
RosMap parse_ros_map(const RosMapMetadata& metadata, std::string_view pgm,
                     const OccupancyOptions& options = {});

/// Reads a Moving AI `.map` or a ROS `.yaml`/`.yml` by its extension (case-insensitive); any other
/// extension is a MapFormatError.
Grid read_grid(const std::filesystem::path& file, const OccupancyOptions& options = {});

}  // namespace rstar::core
