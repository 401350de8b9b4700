// The ROS map_server reader: the YAML metadata, then the PGM image it names, both from the fuzzer's
// bytes. The input is the YAML text, a NUL byte, then the image's bytes (no NUL: the YAML alone).
// Invariants: a refusal is a MapFormatError naming its file; metadata that parses satisfies what
// parse_ros_map_yaml promises (resolution > 0, 0 <= free <= occupied <= 1, free < occupied in scale
// mode, a mode map_server knows); a map that parses has one occupancy value per cell, each what its
// mode writes (trinary -1, 0 or 100; scale 0..100; raw -1..100), a grid of the image's size whose
// cells follow the occupancy under the options, and that grid round-trips through the Moving AI
// writer.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "rstar/core/map_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rstar::core;
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  const std::string_view yaml = input.substr(0, nul);
  const bool has_image = nul != std::string_view::npos;
  const std::string_view pgm = has_image ? input.substr(nul + 1) : std::string_view();

  RosMapMetadata meta;
  try {
    meta = parse_ros_map_yaml(yaml, "dir/fuzz.yaml");
  } catch (const MapFormatError& e) {
    const std::string_view what = e.what();
    RSTAR_FUZZ_REQUIRE(what.starts_with("dir/fuzz.yaml"),
                       "error without its file: " + std::string(what));
    return 0;
  }
  RSTAR_FUZZ_REQUIRE(meta.resolution > 0 && std::isfinite(meta.resolution), "bad resolution");
  RSTAR_FUZZ_REQUIRE(std::isfinite(meta.origin_x) && std::isfinite(meta.origin_y) &&
                         std::isfinite(meta.origin_yaw),
                     "origin not finite");
  RSTAR_FUZZ_REQUIRE(meta.free_thresh >= 0 && meta.free_thresh <= meta.occupied_thresh &&
                         meta.occupied_thresh <= 1,
                     "thresholds out of order");
  const bool trinary = meta.mode == "trinary";
  const bool scale = meta.mode == "scale";
  RSTAR_FUZZ_REQUIRE(trinary || scale || meta.mode == "raw", "an unknown mode parsed");
  RSTAR_FUZZ_REQUIRE(!scale || meta.free_thresh < meta.occupied_thresh,
                     "scale mode parsed with an empty band between the thresholds");
  RSTAR_FUZZ_REQUIRE(!meta.image.empty(), "an empty image path parsed");
  if (!has_image) return 0;

  // The options a caller may choose: from the last byte, so they do not disturb the image.
  OccupancyOptions options;
  if (!pgm.empty()) {
    const auto last = static_cast<std::uint8_t>(pgm.back());
    options.occupied_threshold = static_cast<std::int8_t>(last % 101);
    options.unknown_is_blocked = (last & 0x80) == 0;
  }
  RosMap map;
  try {
    map = parse_ros_map(meta, pgm, options);
  } catch (const MapFormatError& e) {
    const std::string_view what = e.what();
    RSTAR_FUZZ_REQUIRE(what.starts_with(meta.image.string()),
                       "error without the image's name: " + std::string(what));
    return 0;
  }
  const Grid& grid = map.grid;
  RSTAR_FUZZ_REQUIRE(!grid.empty() && map.occupancy.size() == grid.cell_count(),
                     "occupancy and grid sizes differ");
  RSTAR_FUZZ_REQUIRE(pgm.size() > grid.cell_count(), "fewer image bytes than cells");
  std::size_t i = 0;
  for (std::int32_t y = 0; y < grid.height(); ++y) {
    for (std::int32_t x = 0; x < grid.width(); ++x, ++i) {
      const std::int8_t v = map.occupancy[i];
      const bool in_mode = trinary ? (v == -1 || v == 0 || v == 100)
                           : scale ? (v >= 0 && v <= 100)
                                   : (v >= -1 && v <= 100);
      RSTAR_FUZZ_REQUIRE(in_mode, "occupancy value " + std::to_string(v) + " in mode " + meta.mode);
      const bool blocked = v == -1 ? options.unknown_is_blocked : v >= options.occupied_threshold;
      RSTAR_FUZZ_REQUIRE(grid.is_blocked({x, y}) == blocked, "cell (" + std::to_string(x) + "," +
                                                                 std::to_string(y) +
                                                                 ") disagrees with its occupancy");
    }
  }
  const Grid again = parse_movingai_map(format_movingai_map(grid), "formatted.map");
  RSTAR_FUZZ_REQUIRE(again == grid, "the grid does not round-trip through the Moving AI writer");
  return 0;
}
