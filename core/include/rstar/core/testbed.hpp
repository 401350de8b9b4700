#pragma once
// The seed paper's testbed (Yakovlev, Baskin & Hramoin 2014, §3.1): 501×501 grids at least 30 %
// blocked, start and goal on opposite edges, connected; dist(s,g) = 5000 under costs 10/14 when
// both sit on the middle row, as they do unless generated obstacles cut that row's edge cell off.
// Seeded and deterministic on every platform: all randomness comes from rstar::core::Rng.
//
// Obstacles are added one at a time at uniform positions, clipped at the border (so the density
// is uniform up to the edges), until the blocked fraction reaches min_blocked; it overshoots by
// at most one obstacle. Generated obstacles never cover (0, size/2) or (size-1, size/2).

#include <cstdint>
#include <filesystem>
#include <string_view>

#include "rstar/core/grid.hpp"

namespace rstar::core {

enum class TestbedType : std::uint8_t {
  /// Random axis-aligned rectangles, width and height each uniform in 3..40 cells.
  rect,
  /// The seven tetrominoes (I O T S Z J L) chosen uniformly, rotated by 0/90/180/270°, each unit
  /// square a block of s×s cells with s uniform in 4..12.
  tetris,
  /// A Moving AI street map: the `*.map` files of city_maps sorted by file name, one picked by the
  /// seed. Per axis, a map side ≥ size is cropped at a random offset (512 → 501), a shorter one
  /// resampled nearest-neighbour (256 → 501); each axis is flipped with probability 1/2. Then
  /// topped up to min_blocked with random rectangles of sides 2..8 (the map's own cells are kept,
  /// so a map may block the preferred endpoint cells).
  city,
};
std::string_view to_string(TestbedType t);
/// "rect", "tetris" or "city"; throws std::invalid_argument otherwise.
TestbedType parse_testbed_type(std::string_view s);

/// On grids smaller than 501 the obstacle sizes are capped (rectangles at size/8, tetromino
/// squares at size/16) so a single obstacle stays small against the grid.
struct TestbedOptions {
  std::int32_t size = 501;
  double min_blocked = 0.30;
  /// Folder of Moving AI street maps (`*.map`), needed for TestbedType::city.
  std::filesystem::path city_maps = "../shared/maps/movingai/street";
};

/// Connectivity is 8-connected without corner cutting (a diagonal step needs both orthogonal
/// neighbours free), the Moving AI rule.
struct TestbedTask {
  Grid grid;
  /// The left-edge cell nearest (0, size/2) (ties: smaller y) whose component reaches the right
  /// edge.
  Cell start;
  /// The right-edge cell nearest (size-1, size/2) (ties: smaller y) in the start's component.
  Cell goal;
};

/// Same type, seed and options give the same task everywhere. When no left-edge cell connects
/// to the right edge, the grid is regenerated from seeds derived from (seed, attempt), at most 32
/// attempts, then std::runtime_error. Throws std::runtime_error when the city maps cannot be
/// listed or read (MapFormatError for a malformed one), std::invalid_argument when size is
/// outside 2..Grid::kMaxSide or min_blocked outside [0, 1).
TestbedTask generate_testbed(TestbedType type, std::uint64_t seed,
                             const TestbedOptions& options = {});

}  // namespace rstar::core
