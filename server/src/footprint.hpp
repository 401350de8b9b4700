#pragma once
// The robot's footprint on a request's grid: the grid inflated by the robot's radius and the
// cost layer of the inflation beyond it (core/costmap.hpp), in cells from the request's metres.
// Built per request for an inline grid; for a map held by reference, kept by a FootprintCache,
// one per (map version, radius, inflation, scaling), so that after the first request by
// reference with a radius the next costs no more than one without. The cache's bytes count as
// held maps' in the memory budget (MapStore::bytes).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "rstar/core/costmap.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/wire/convert.hpp"

namespace rstar::server {

/// The footprint a request asks for, in cells (metres over the grid's resolution; Nav2's cost
/// scaling factor is per metre, core's per cell).
struct FootprintSpec {
  double radius_cells = 0;
  double inflation_cells = 0;   ///< the inflation radius; costs only beyond radius_cells
  double scaling_per_cell = 0;  ///< 0: no inflation cost
  /// Costmap mode with an inflation cost: the inflation's layer raised to the costs of the grid's
  /// own values (core::CellCosts::raise_to, Nav2's combination of layers), kept so.
  bool raised_to_values = false;
  bool any() const { return radius_cells > 0 || has_costs(); }
  bool has_costs() const { return inflation_cells > radius_cells && scaling_per_cell > 0; }
  friend bool operator==(const FootprintSpec&, const FootprintSpec&) = default;
};
FootprintSpec footprint_spec(const wire::RobotRequest& robot);

struct Footprint {
  std::shared_ptr<const core::Grid> inflated;    ///< the grid itself when radius is 0
  std::shared_ptr<const core::CellCosts> costs;  ///< nullptr without inflation costs
  std::size_t bytes = 0;                         ///< what inflated (when new) and costs hold
};
/// Builds the footprint of `grid`. O(cells): the distance transform, then one pass each. With
/// spec.raised_to_values, `values` (the costs of the grid's occupancy values, its size) raises the
/// inflation's layer.
Footprint build_footprint(const std::shared_ptr<const core::Grid>& grid, const FootprintSpec& spec,
                          const core::CellCosts* values = nullptr);
/// The most bytes build_footprint holds for a width × height grid, while building and after
/// (what a request's memory need adds for it).
std::size_t footprint_bytes(std::int32_t width, std::int32_t height, const FootprintSpec& spec);

/// Footprints of held maps, reused across requests. Thread-safe (workers share it); a footprint
/// is built outside the lock, so two workers missing at once may both build it (one is kept).
class FootprintCache {
 public:
  static constexpr std::size_t kMaxEntries = 16;
  /// Bytes kept at most; a footprint larger than what is left after evicting the least recently
  /// used ones is built for its request and not kept.
  static constexpr std::size_t kMaxBytes = std::size_t{256} << 20;

  /// The footprint of a held grid, from the cache or built (and kept when it fits); `values` as
  /// build_footprint's (a held grid's values' costs are the grid's, so the key holds them).
  Footprint get(const std::shared_ptr<const core::Grid>& grid, const FootprintSpec& spec,
                const core::CellCosts* values = nullptr);
  /// Bytes kept for grids still held (footprints of grids gone are dropped first).
  std::size_t bytes() const;
  std::uint64_t built() const;
  std::uint64_t reused() const;

 private:
  struct Entry {
    std::weak_ptr<const core::Grid> grid;
    const core::Grid* key = nullptr;
    FootprintSpec spec;
    Footprint footprint;
    std::uint64_t last_used = 0;
  };
  void drop_expired() const;  // under mutex_

  mutable std::mutex mutex_;
  mutable std::vector<Entry> entries_;
  mutable std::size_t bytes_ = 0;
  std::uint64_t clock_ = 0;
  std::uint64_t built_ = 0;
  std::uint64_t reused_ = 0;
};

}  // namespace rstar::server
