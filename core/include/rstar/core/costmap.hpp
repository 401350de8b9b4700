#pragma once
// The robot's footprint and the costs that keep it off walls, over a Grid: an exact Euclidean
// distance transform, the grid inflated by the robot's radius, and a cost layer (one byte per
// cell, Nav2's scale) that the searches add to the cost of every move (Query::cell_costs).
//
// Distances are in cells, centre to centre. Cells outside the grid are not obstacles: a robot may
// run along the grid's edge (the searches never leave the grid anyway).
//
// Cost: every builder here is O(width · height) time, one pass over the grid plus one over the
// distance field, with no search and no budget (they are not cancellable): the caller bounds the
// work by the grid's size (20–30 ns per cell for the distance transform on the development
// machine: core/README.md) and the memory by the *_bytes() functions below, which give the most
// each builder holds at once.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rstar/core/grid.hpp"

namespace rstar::core {

/// For every cell of a grid, the squared Euclidean distance (in cells², centre to centre) to the
/// nearest blocked cell: 0 on a blocked cell, kNoObstacle on every cell of a grid without one.
/// Exact: integers throughout, the parabolas' intersections compared as exact fractions.
class DistanceField {
 public:
  static constexpr std::uint32_t kNoObstacle = UINT32_MAX;

  DistanceField() = default;
  std::int32_t width() const { return width_; }
  std::int32_t height() const { return height_; }
  bool empty() const { return width_ == 0; }

  /// Squared distance to the nearest blocked cell; kNoObstacle when the grid has none. The cell
  /// must be in the grid (unchecked).
  std::uint32_t squared(Cell c) const {
    return squared_[static_cast<std::size_t>(c.y) * static_cast<std::size_t>(width_) +
                    static_cast<std::size_t>(c.x)];
  }
  /// The distance in cells; +infinity when the grid has no blocked cell.
  double distance(Cell c) const {
    const std::uint32_t s = squared(c);
    return s == kNoObstacle ? INFINITY : std::sqrt(static_cast<double>(s));
  }
  /// Row-major, row 0 first, width() · height() values (no border).
  std::span<const std::uint32_t> squared_data() const { return squared_; }

  friend bool operator==(const DistanceField&, const DistanceField&) = default;

 private:
  friend DistanceField distance_field(const Grid& grid);
  std::int32_t width_ = 0;
  std::int32_t height_ = 0;
  std::vector<std::uint32_t> squared_;
};

/// The exact squared Euclidean distance transform of the grid (Felzenszwalb & Huttenlocher 2012:
/// the 1-D lower envelope of parabolas along every row, then along every column). Time
/// O(width · height); memory distance_field_bytes(width, height). Throws std::invalid_argument
/// for an empty grid.
DistanceField distance_field(const Grid& grid);
/// The most bytes distance_field() holds for a width × height grid: the field (4 B per cell) and
/// its scratch (32 B per cell of the longer side, 64 B per row).
std::size_t distance_field_bytes(std::int32_t width, std::int32_t height);

/// The grid with every cell blocked whose centre lies within radius_cells of a blocked cell's
/// centre, "within" meaning distance ≤ radius (so a radius of 1 blocks the 4 straight neighbours
/// of every obstacle, √2 the 8). A robot of that radius, its centre on a free cell of the result,
/// touches no obstacle's centre. radius 0 is the grid unchanged; cells outside the grid are not
/// obstacles. Throws std::invalid_argument for a negative or non-finite radius. Time
/// O(width · height); memory inflate_bytes(width, height).
Grid inflate(const Grid& grid, double radius_cells);
/// The same from a field already computed (field must be the grid's: same size).
Grid inflate(const DistanceField& field, double radius_cells);
/// The most bytes inflate(grid, r) holds for a width × height grid: its distance field and the
/// new grid ((width + 2) · (height + 2) B).
std::size_t inflate_bytes(std::int32_t width, std::int32_t height);

/// A cost per cell for entering it, one byte per cell on Nav2's scale: 0 = no cost up to
/// kMaxCost = 252 (Nav2's 253 "inscribed" and 254 "lethal" are blocked cells of the Grid here,
/// not costs). An empty CellCosts is no cost layer. Stored with a one-cell border of cost 0, as
/// Grid is, so the searches index it by their padded index.
class CellCosts {
 public:
  static constexpr std::uint8_t kNoCost = 0;
  static constexpr std::uint8_t kMaxCost = 252;

  CellCosts() = default;
  /// A width × height layer with every cost 0. Throws std::invalid_argument outside
  /// 1..Grid::kMaxSide.
  CellCosts(std::int32_t width, std::int32_t height);

  std::int32_t width() const { return width_; }
  std::int32_t height() const { return height_; }
  bool empty() const { return width_ == 0; }
  /// Same width and height as the grid.
  bool matches(const Grid& grid) const {
    return width_ == grid.width() && height_ == grid.height();
  }

  /// The cost of a cell in the layer; throws std::out_of_range outside it.
  std::uint8_t at(Cell c) const;
  /// Throws std::out_of_range outside the layer, std::invalid_argument for a cost > kMaxCost.
  void set(Cell c, std::uint8_t cost);
  /// Row y from one cost per cell; throws as set() does, and for a span whose size is not width().
  void assign_row(std::int32_t y, std::span<const std::uint8_t> costs);
  /// The largest cost in the layer (0 for an empty one). O(cells).
  std::uint8_t max_cost() const;
  /// Each cell's cost becomes the larger of its own and `other`'s (how Nav2's master costmap
  /// combines its layers): an inflation layer and a costmap's own costs, say. Throws
  /// std::invalid_argument when the sizes differ. O(cells).
  void raise_to(const CellCosts& other);

  // Padded access for the searches: the same layout as Grid::padded_data().
  std::uint32_t padded_width() const { return static_cast<std::uint32_t>(width_ + 2); }
  const std::uint8_t* padded_data() const { return cells_.data(); }

  friend bool operator==(const CellCosts&, const CellCosts&) = default;

 private:
  std::size_t raw_index(Cell c) const {
    return static_cast<std::size_t>(c.y + 1) * padded_width() + static_cast<std::size_t>(c.x + 1);
  }
  std::int32_t width_ = 0;
  std::int32_t height_ = 0;
  std::vector<std::uint8_t> cells_;
};

/// Nav2's inflation layer (nav2_costmap_2d's computeCost), in cells: a cell at distance d from
/// the nearest blocked cell costs
///   kMaxCost                                          when d ≤ radius_cells (blocked by inflate),
///   round(252 · exp(−cost_scaling_factor · (d − radius_cells)))
///                                                     when radius_cells < d ≤ inflation_radius,
///   0                                                 when d > inflation_radius_cells.
/// cost_scaling_factor is per cell: Nav2's factor (per metre) times the map's resolution (metres
/// per cell). Nav2 truncates the product where this rounds. Throws std::invalid_argument unless
/// 0 ≤ radius_cells, 0 ≤ inflation_radius_cells, 0 ≤ cost_scaling_factor, all finite. Time
/// O(width · height); memory the field's plus cell_costs_bytes(width, height).
CellCosts inflation_costs(const DistanceField& field, double radius_cells,
                          double inflation_radius_cells, double cost_scaling_factor);
/// The same, computing the grid's distance field first (memory distance_field_bytes on top).
CellCosts inflation_costs(const Grid& grid, double radius_cells, double inflation_radius_cells,
                          double cost_scaling_factor);
/// Bytes of the CellCosts a builder returns for a width × height grid: (width + 2) · (height + 2).
std::size_t cell_costs_bytes(std::int32_t width, std::int32_t height);

/// How occupancy values (nav_msgs/OccupancyGrid: 0..100, −1 unknown) become costs.
struct OccupancyCostOptions {
  /// Values ≤ this cost 0.
  std::int8_t free_threshold = 0;
  /// Values ≥ this are blocked (grid_from_occupancy's OccupancyOptions::occupied_threshold, the
  /// same default); they get kMaxCost here. Values between the two map linearly onto 1..252:
  /// free_threshold + 1 → 1, occupied_threshold − 1 → 252.
  std::int8_t occupied_threshold = 65;
  /// The cost of unknown cells (−1), for grids built with unknown_is_blocked = false.
  std::uint8_t unknown_cost = 252;
};
/// A costmap's values as traversal costs: row-major values, row 0 first, as grid_from_occupancy
/// takes them. Throws std::invalid_argument when the size does not match, a value is outside
/// −1..100, or the options are not 0 ≤ free_threshold < occupied_threshold ≤ 100 with
/// unknown_cost ≤ 252. Time O(width · height) (one lookup table over the 256 byte values).
CellCosts costs_from_occupancy(std::span<const std::int8_t> values, std::int32_t width,
                               std::int32_t height, const OccupancyCostOptions& options = {});

}  // namespace rstar::core
