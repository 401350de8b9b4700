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
  /// The map as occupancy values (0 free, 100 occupied, -1 unknown), row 0 = the image's top row.
  std::vector<std::int8_t> occupancy;
  Grid grid;  ///< occupancy converted with the given OccupancyOptions
};
/// The YAML file plus its binary PGM (P5, maxval ≤ 255), trinary mode: p = (255 − v)/255
/// (v/255 with negate), occupied when p > occupied_thresh, free when p < free_thresh, else unknown.
/// With maxval M < 255, p = (M − v)/M. `#` comments in the PGM header are fine; ASCII P2 and
/// 16-bit images are refused, as are a truncated pixel block and pixels above maxval.
/// Only trinary mode is supported: `scale` and `raw` are refused with a MapFormatError.
RosMap read_ros_map(const std::filesystem::path& yaml_file, const OccupancyOptions& options = {});
/// Required keys: image, resolution (> 0), origin ([x, y, yaw]), negate (0/1 or a YAML bool),
/// occupied_thresh and free_thresh (0 ≤ free ≤ occupied ≤ 1); mode defaults to trinary. A relative
/// image path is resolved against yaml_file's folder; the image itself is not opened here.
RosMapMetadata parse_ros_map_yaml(std::string_view text, const std::filesystem::path& yaml_file);
/// The map from its PGM image's bytes, read as `metadata` says (read_ros_map is
/// parse_ros_map_yaml, then this on the bytes of metadata.image). Errors name metadata.image.
RosMap parse_ros_map(const RosMapMetadata& metadata, std::string_view pgm,
                     const OccupancyOptions& options = {});

/// Reads a Moving AI `.map` or a ROS `.yaml`/`.yml` by its extension (case-insensitive); any other
/// extension is a MapFormatError.
Grid read_grid(const std::filesystem::path& file, const OccupancyOptions& options = {});

}  // namespace rstar::core
