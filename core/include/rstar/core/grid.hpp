#pragma once
// An 8-connected occupancy grid stored as one flat row-major buffer with a one-cell blocked border,
// so that neighbour loops in the searches need no bounds checks.

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace rstar::core {

/// A cell in unpadded grid coordinates: x is the column, y the row, (0,0) top left.
struct Cell {
  std::int32_t x = 0;
  std::int32_t y = 0;
  friend constexpr bool operator==(Cell, Cell) = default;
};

/// Index of a cell in the padded buffer. A distinct type so it is never confused with x + y *
/// width.
enum class PaddedIndex : std::uint32_t {};

class Grid {
 public:
  static constexpr std::uint8_t kFree = 0;
  static constexpr std::uint8_t kBlocked = 1;
  /// Largest width or height accepted; keeps every padded index within 32 bits.
  static constexpr std::int32_t kMaxSide = 1 << 15;

  Grid() = default;
  /// A width × height grid with every cell free. Throws std::invalid_argument outside 1..kMaxSide.
  Grid(std::int32_t width, std::int32_t height);

  std::int32_t width() const { return width_; }
  std::int32_t height() const { return height_; }
  std::size_t cell_count() const { return static_cast<std::size_t>(width_) * height_; }
  bool empty() const { return width_ == 0; }

  bool in_bounds(Cell c) const { return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_; }
  /// False for cells outside the grid.
  bool is_free(Cell c) const { return in_bounds(c) && cells_[raw_index(c)] == kFree; }
  bool is_blocked(Cell c) const { return !is_free(c); }
  void set_blocked(Cell c, bool blocked);
  /// Sets row y from one flag per cell (nonzero = blocked): the bulk form of set_blocked, for
  /// grids built from a raster. Throws std::out_of_range for a row outside the grid or a span
  /// whose size is not width().
  void assign_row(std::int32_t y, std::span<const std::uint8_t> blocked);

  /// A width × height grid whose rows `fill(y, row)` writes, y = 0..height-1 in order: `row`
  /// holds width() cells, each to be set to kFree or kBlocked (any nonzero value counts as
  /// blocked). The bulk form of assign_row for a grid that arrives whole (an inline occupancy
  /// grid, with every request): one pass over the buffer to block it, then each row filled and
  /// counted while it is in cache. Throws as Grid(width, height) does, and what `fill` throws.
  template <std::invocable<std::int32_t, std::span<std::uint8_t>> Fill>
  static Grid from_rows(std::int32_t width, std::int32_t height, Fill&& fill);

  std::size_t blocked_count() const { return blocked_; }
  double blocked_fraction() const;

  // Padded-buffer access for the searches.
  std::uint32_t padded_width() const { return static_cast<std::uint32_t>(width_ + 2); }
  std::size_t padded_size() const { return cells_.size(); }
  PaddedIndex index(Cell c) const { return PaddedIndex{raw_index(c)}; }
  std::uint32_t raw_index(Cell c) const {
    return static_cast<std::uint32_t>(c.y + 1) * padded_width() +
           static_cast<std::uint32_t>(c.x + 1);
  }
  Cell cell(PaddedIndex i) const { return cell_of_raw(static_cast<std::uint32_t>(i)); }
  Cell cell_of_raw(std::uint32_t i) const {
    return {static_cast<std::int32_t>(i % padded_width()) - 1,
            static_cast<std::int32_t>(i / padded_width()) - 1};
  }
  /// kFree / kBlocked per padded cell; the border is kBlocked.
  const std::uint8_t* padded_data() const { return cells_.data(); }

  friend bool operator==(const Grid&, const Grid&) = default;

 private:
  struct AllBlocked {};
  /// Every padded cell kBlocked (blocked_ is not counted): from_rows then writes the rows.
  Grid(std::int32_t width, std::int32_t height, AllBlocked);
  /// Makes every cell of row y kFree or kBlocked and returns how many are blocked.
  std::uint32_t normalise_row(std::int32_t y);

  std::int32_t width_ = 0;
  std::int32_t height_ = 0;
  std::size_t blocked_ = 0;
  std::vector<std::uint8_t> cells_;
};

template <std::invocable<std::int32_t, std::span<std::uint8_t>> Fill>
Grid Grid::from_rows(std::int32_t width, std::int32_t height, Fill&& fill) {
  Grid grid(width, height, AllBlocked{});
  std::size_t blocked = 0;
  for (std::int32_t y = 0; y < height; ++y) {
    const std::span<std::uint8_t> row(grid.cells_.data() + grid.raw_index({0, y}),
                                      static_cast<std::size_t>(width));
    fill(y, row);
    blocked += grid.normalise_row(y);
  }
  grid.blocked_ = blocked;
  return grid;
}

}  // namespace rstar::core
