#include "rstar/core/grid.hpp"

#include <stdexcept>
#include <string>

namespace rstar::core {

Grid::Grid(std::int32_t width, std::int32_t height, AllBlocked) : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide) {
    throw std::invalid_argument("grid size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is outside 1.." +
                                std::to_string(kMaxSide));
  }
  cells_.assign(static_cast<std::size_t>(width + 2) * static_cast<std::size_t>(height + 2),
                kBlocked);
}

std::uint32_t Grid::normalise_row(std::int32_t y) {
  std::uint8_t* __restrict row = cells_.data() + raw_index({0, y});
  // Branch-free with a 32-bit count, so that the compiler vectorises it (the row is in L1: its
  // fill just wrote it).
  const std::int32_t width = width_;
  std::uint32_t blocked = 0;
  for (std::int32_t x = 0; x < width; ++x) {
    const std::uint8_t v = row[x] != 0 ? kBlocked : kFree;
    row[x] = v;
    blocked += v;
  }
  return blocked;
}

Grid::Grid(std::int32_t width, std::int32_t height) : Grid(width, height, AllBlocked{}) {
  for (std::int32_t y = 0; y < height; ++y) {
    const std::size_t row = raw_index({0, y});
    std::fill_n(cells_.begin() + static_cast<std::ptrdiff_t>(row), width, kFree);
  }
}

void Grid::set_blocked(Cell c, bool blocked) {
  if (!in_bounds(c)) throw std::out_of_range("cell outside the grid");
  std::uint8_t& v = cells_[raw_index(c)];
  const std::uint8_t want = blocked ? kBlocked : kFree;
  if (v == want) return;
  blocked_ += blocked ? 1 : static_cast<std::size_t>(-1);
  v = want;
}

void Grid::assign_row(std::int32_t y, std::span<const std::uint8_t> blocked) {
  if (y < 0 || y >= height_) throw std::out_of_range("row outside the grid");
  if (blocked.size() != static_cast<std::size_t>(width_)) {
    throw std::out_of_range("row of " + std::to_string(blocked.size()) + " cells for a grid " +
                            std::to_string(width_) + " wide");
  }
  std::uint8_t* row = cells_.data() + raw_index({0, y});
  std::size_t was = 0;
  std::size_t now = 0;
  // Branch-free, so that the compiler vectorises it: grids arrive by the megabyte.
  for (std::size_t x = 0; x < blocked.size(); ++x) {
    const std::uint8_t v = blocked[x] != 0 ? kBlocked : kFree;
    was += row[x];
    now += v;
    row[x] = v;
  }
  blocked_ = blocked_ - was + now;
}

double Grid::blocked_fraction() const {
  return cell_count() == 0 ? 0.0
                           : static_cast<double>(blocked_) / static_cast<double>(cell_count());
}

}  // namespace rstar::core
