#include "rstar/core/costmap.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

namespace rstar::core {
namespace {

constexpr std::int64_t kNoSite = -1;
/// Columns the columns' pass takes at a time: 16 values of 4 B, one cache line of a row.
constexpr std::int32_t kStrip = 16;

/// Scratch of the 1-D transform, sized for the longer side once per transform.
struct Envelope {
  std::vector<std::int64_t> f;   ///< the samples: squared distance, or kNoSite
  std::vector<std::int32_t> v;   ///< sites of the parabolas in the lower envelope
  std::vector<std::int64_t> zn;  ///< zn[k] / zd[k]: where parabola k starts to be the lowest
  std::vector<std::int64_t> zd;
  std::vector<std::uint32_t> d;  ///< the output

  explicit Envelope(std::size_t n) : f(n), v(n), zn(n), zd(n), d(n) {}
};

/// d[q] = min over sites p (f[p] ≠ kNoSite) of (q − p)² + f[p], for q < n; kNoObstacle when there
/// is no site. Felzenszwalb & Huttenlocher's lower envelope of parabolas, with the parabolas'
/// intersections kept as exact fractions (numerators < 2^33, denominators < 2^17: the cross
/// products fit in 64 bits), so ties are decided exactly.
void transform_1d(Envelope& e, std::int32_t n) {
  std::int64_t* f = e.f.data();
  std::int32_t* v = e.v.data();
  std::int64_t* zn = e.zn.data();
  std::int64_t* zd = e.zd.data();
  std::int32_t k = 0;  // parabolas in the envelope
  for (std::int32_t q = 0; q < n; ++q) {
    if (f[q] == kNoSite) continue;
    const std::int64_t fq = f[q] + std::int64_t{q} * q;
    std::int64_t sn = 0;
    std::int64_t sd = 1;
    while (k > 0) {
      const std::int32_t p = v[k - 1];
      // Where the parabola of q meets that of p: s = (fq − fp) / (2 (q − p)).
      sn = fq - (f[p] + std::int64_t{p} * p);
      sd = 2 * std::int64_t{q - p};
      // The first parabola starts at −∞; a later one is dropped when q's starts before it.
      if (k == 1 || sn * zd[k - 1] > zn[k - 1] * sd) break;
      --k;
    }
    v[k] = q;
    zn[k] = sn;
    zd[k] = sd;
    ++k;
  }
  if (k == 0) {
    std::fill_n(e.d.begin(), n, DistanceField::kNoObstacle);
    return;
  }
  std::int32_t j = 0;
  for (std::int32_t q = 0; q < n; ++q) {
    // Parabola j + 1 starts at zn/zd; it is the lowest from there on.
    while (j + 1 < k && zn[j + 1] < std::int64_t{q} * zd[j + 1])
      ++j;
    const std::int64_t dq = q - v[j];
    e.d[q] = static_cast<std::uint32_t>(dq * dq + f[v[j]]);
  }
}

void check_radius(double r, const char* what) {
  if (!std::isfinite(r) || r < 0) {
    throw std::invalid_argument(std::string(what) + " must be finite and ≥ 0, not " +
                                std::to_string(r));
  }
}

/// The largest squared distance n (an integer) whose distance is within r: sqrt(n) ≤ r as
/// doubles (sqrt is exact to the last bit), so that a radius of std::sqrt(2.0) takes in the
/// diagonal neighbours whichever way r · r rounds.
std::uint64_t squared_floor(double r) {
  const double r2 = r * r;
  if (r2 >= 1.0e18) return UINT64_MAX;  // beyond any distance of a grid
  auto n = static_cast<std::uint64_t>(std::floor(r2));
  while (std::sqrt(static_cast<double>(n + 1)) <= r)
    ++n;
  while (n > 0 && std::sqrt(static_cast<double>(n)) > r)
    --n;
  return n;
}

}  // namespace

DistanceField distance_field(const Grid& grid) {
  if (grid.empty()) throw std::invalid_argument("distance_field: the grid is empty");
  const std::int32_t w = grid.width();
  const std::int32_t h = grid.height();
  DistanceField field;
  field.width_ = w;
  field.height_ = h;
  field.squared_.resize(grid.cell_count());
  Envelope e(static_cast<std::size_t>(std::max(w, h)));
  const std::uint8_t* cells = grid.padded_data();
  const std::uint32_t pw = grid.padded_width();
  // Rows: the distance along the row to the nearest blocked cell in it, squared.
  for (std::int32_t y = 0; y < h; ++y) {
    const std::uint8_t* row = cells + static_cast<std::size_t>(y + 1) * pw + 1;
    for (std::int32_t x = 0; x < w; ++x)
      e.f[static_cast<std::size_t>(x)] = row[x] == Grid::kFree ? kNoSite : 0;
    transform_1d(e, w);
    std::copy_n(e.d.begin(), w, field.squared_.begin() + static_cast<std::ptrdiff_t>(y) * w);
  }
  // Columns, over the rows' result: the nearest site in 2-D. kStrip columns at a time, so that
  // every cache line of the field is read and written once per strip rather than once per column.
  std::uint32_t* out = field.squared_.data();
  std::vector<std::uint32_t> strip(static_cast<std::size_t>(kStrip) * static_cast<std::size_t>(h));
  for (std::int32_t x0 = 0; x0 < w; x0 += kStrip) {
    const std::int32_t n = std::min(kStrip, w - x0);
    for (std::int32_t y = 0; y < h; ++y) {
      const std::uint32_t* row = out + static_cast<std::size_t>(y) * w + x0;
      for (std::int32_t c = 0; c < n; ++c)
        strip[static_cast<std::size_t>(c) * h + y] = row[c];
    }
    for (std::int32_t c = 0; c < n; ++c) {
      std::uint32_t* col = strip.data() + static_cast<std::size_t>(c) * h;
      for (std::int32_t y = 0; y < h; ++y)
        e.f[static_cast<std::size_t>(y)] = col[y] == DistanceField::kNoObstacle ? kNoSite : col[y];
      transform_1d(e, h);
      std::copy_n(e.d.begin(), h, col);
    }
    for (std::int32_t y = 0; y < h; ++y) {
      std::uint32_t* row = out + static_cast<std::size_t>(y) * w + x0;
      for (std::int32_t c = 0; c < n; ++c)
        row[c] = strip[static_cast<std::size_t>(c) * h + y];
    }
  }
  return field;
}

std::size_t distance_field_bytes(std::int32_t width, std::int32_t height) {
  const auto w = static_cast<std::size_t>(std::max(width, 0));
  const auto h = static_cast<std::size_t>(std::max(height, 0));
  const std::size_t n = std::max(w, h);
  // The field, the 1-D scratch (f, v, zn, zd, d) and the columns' strip.
  return sizeof(std::uint32_t) * w * h + n * (8 + 4 + 8 + 8 + 4) +
         sizeof(std::uint32_t) * kStrip * h + sizeof(DistanceField);
}

Grid inflate(const DistanceField& field, double radius_cells) {
  check_radius(radius_cells, "inflate: the radius");
  if (field.empty()) throw std::invalid_argument("inflate: the distance field is empty");
  const std::uint64_t r2 = squared_floor(radius_cells);
  const std::span<const std::uint32_t> sq = field.squared_data();
  const auto w = static_cast<std::size_t>(field.width());
  return Grid::from_rows(
      field.width(), field.height(), [&](std::int32_t y, std::span<std::uint8_t> row) {
        const std::uint32_t* in = sq.data() + static_cast<std::size_t>(y) * w;
        for (std::size_t x = 0; x < w; ++x)
          row[x] =
              in[x] <= r2 && in[x] != DistanceField::kNoObstacle ? Grid::kBlocked : Grid::kFree;
      });
}

Grid inflate(const Grid& grid, double radius_cells) {
  check_radius(radius_cells, "inflate: the radius");
  if (radius_cells == 0 || grid.empty()) return grid;
  return inflate(distance_field(grid), radius_cells);
}

std::size_t inflate_bytes(std::int32_t width, std::int32_t height) {
  return distance_field_bytes(width, height) + cell_costs_bytes(width, height) + sizeof(Grid);
}

// ---- CellCosts ----------------------------------------------------------------------------------

CellCosts::CellCosts(std::int32_t width, std::int32_t height) : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > Grid::kMaxSide || height > Grid::kMaxSide) {
    throw std::invalid_argument("cost layer size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is outside 1.." +
                                std::to_string(Grid::kMaxSide));
  }
  cells_.assign(cell_costs_bytes(width, height), kNoCost);
}

std::uint8_t CellCosts::at(Cell c) const {
  if (c.x < 0 || c.y < 0 || c.x >= width_ || c.y >= height_) {
    throw std::out_of_range("cell outside the cost layer");
  }
  return cells_[raw_index(c)];
}

void CellCosts::set(Cell c, std::uint8_t cost) {
  if (c.x < 0 || c.y < 0 || c.x >= width_ || c.y >= height_) {
    throw std::out_of_range("cell outside the cost layer");
  }
  if (cost > kMaxCost) {
    throw std::invalid_argument("cell cost " + std::to_string(cost) + " is above " +
                                std::to_string(kMaxCost) + " (block the cell in the grid instead)");
  }
  cells_[raw_index(c)] = cost;
}

void CellCosts::assign_row(std::int32_t y, std::span<const std::uint8_t> costs) {
  if (y < 0 || y >= height_) throw std::out_of_range("row outside the cost layer");
  if (costs.size() != static_cast<std::size_t>(width_)) {
    throw std::out_of_range("row of " + std::to_string(costs.size()) + " costs for a layer " +
                            std::to_string(width_) + " wide");
  }
  const std::uint8_t worst = costs.empty() ? 0 : *std::max_element(costs.begin(), costs.end());
  if (worst > kMaxCost) {
    throw std::invalid_argument("cell cost " + std::to_string(worst) + " in row " +
                                std::to_string(y) + " is above " + std::to_string(kMaxCost));
  }
  std::copy(costs.begin(), costs.end(),
            cells_.begin() + static_cast<std::ptrdiff_t>(raw_index({0, y})));
}

std::uint8_t CellCosts::max_cost() const {
  return cells_.empty() ? 0 : *std::max_element(cells_.begin(), cells_.end());
}

void CellCosts::raise_to(const CellCosts& other) {
  if (other.width_ != width_ || other.height_ != height_) {
    throw std::invalid_argument("raise_to: a " + std::to_string(other.width_) + "x" +
                                std::to_string(other.height_) + " layer onto a " +
                                std::to_string(width_) + "x" + std::to_string(height_) + " one");
  }
  std::transform(cells_.begin(), cells_.end(), other.cells_.begin(), cells_.begin(),
                 [](std::uint8_t a, std::uint8_t b) { return std::max(a, b); });
}

std::size_t cell_costs_bytes(std::int32_t width, std::int32_t height) {
  return static_cast<std::size_t>(std::max(width, 0) + 2) *
         static_cast<std::size_t>(std::max(height, 0) + 2);
}

// ---- Builders -----------------------------------------------------------------------------------

CellCosts inflation_costs(const DistanceField& field, double radius_cells,
                          double inflation_radius_cells, double cost_scaling_factor) {
  check_radius(radius_cells, "inflation_costs: the radius");
  check_radius(inflation_radius_cells, "inflation_costs: the inflation radius");
  check_radius(cost_scaling_factor, "inflation_costs: the cost scaling factor");
  if (field.empty()) throw std::invalid_argument("inflation_costs: the distance field is empty");
  const std::int32_t w = field.width();
  const std::int32_t h = field.height();
  CellCosts out(w, h);
  const std::uint64_t inside = squared_floor(radius_cells);
  const std::uint64_t reach = squared_floor(inflation_radius_cells);
  // The cost depends on the squared distance alone, an integer: cache the last one, as runs of
  // equal distances are common along walls.
  std::uint64_t last_sq = UINT64_MAX;
  std::uint8_t last_cost = 0;
  auto cost_of = [&](std::uint32_t sq) -> std::uint8_t {
    if (sq == DistanceField::kNoObstacle) return CellCosts::kNoCost;  // whatever the radii
    if (sq <= inside) return CellCosts::kMaxCost;
    if (sq > reach) return CellCosts::kNoCost;
    if (sq == last_sq) return last_cost;
    const double d = std::sqrt(static_cast<double>(sq));
    const double c = std::round(static_cast<double>(CellCosts::kMaxCost) *
                                std::exp(-cost_scaling_factor * (d - radius_cells)));
    last_sq = sq;
    last_cost = static_cast<std::uint8_t>(std::clamp(c, 0.0, double{CellCosts::kMaxCost}));
    return last_cost;
  };
  std::vector<std::uint8_t> row(static_cast<std::size_t>(w));
  for (std::int32_t y = 0; y < h; ++y) {
    for (std::int32_t x = 0; x < w; ++x)
      row[static_cast<std::size_t>(x)] = cost_of(field.squared({x, y}));
    out.assign_row(y, row);
  }
  return out;
}

CellCosts inflation_costs(const Grid& grid, double radius_cells, double inflation_radius_cells,
                          double cost_scaling_factor) {
  return inflation_costs(distance_field(grid), radius_cells, inflation_radius_cells,
                         cost_scaling_factor);
}

CellCosts costs_from_occupancy(std::span<const std::int8_t> values, std::int32_t width,
                               std::int32_t height, const OccupancyCostOptions& options) {
  const int lo = options.free_threshold;
  const int hi = options.occupied_threshold;
  if (lo < 0 || hi > 100 || lo >= hi || options.unknown_cost > CellCosts::kMaxCost) {
    throw std::invalid_argument(
        "occupancy costs: need 0 <= free_threshold < occupied_threshold <= 100 and unknown_cost "
        "<= 252, got " +
        std::to_string(lo) + ", " + std::to_string(hi) + ", " +
        std::to_string(options.unknown_cost));
  }
  CellCosts out(width, height);  // throws for a bad size
  if (values.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw std::invalid_argument("occupancy costs: " + std::to_string(values.size()) +
                                " values for a " + std::to_string(width) + "x" +
                                std::to_string(height) + " grid");
  }
  // One entry per byte value (Nav2's costmap converts occupancy through such a table); 255 marks
  // a value outside −1..100.
  constexpr std::uint8_t kBad = 255;
  std::array<std::uint8_t, 256> table{};
  table.fill(kBad);
  for (int v = -1; v <= 100; ++v) {
    std::uint8_t c = 0;
    if (v < 0) {
      c = options.unknown_cost;
    } else if (v <= lo) {
      c = CellCosts::kNoCost;
    } else if (v >= hi) {
      c = CellCosts::kMaxCost;
    } else {
      // lo + 1 → 1 and hi − 1 → 252, linearly between.
      const int span = hi - lo - 2;
      c = static_cast<std::uint8_t>(span <= 0 ? 1 : 1 + (251 * (v - lo - 1) + span / 2) / span);
    }
    table[static_cast<std::uint8_t>(static_cast<std::int8_t>(v))] = c;
  }
  std::vector<std::uint8_t> row(static_cast<std::size_t>(width));
  for (std::int32_t y = 0; y < height; ++y) {
    const std::int8_t* in = values.data() + static_cast<std::size_t>(y) * width;
    for (std::int32_t x = 0; x < width; ++x) {
      const std::uint8_t c = table[static_cast<std::uint8_t>(in[x])];
      if (c == kBad) {
        throw std::invalid_argument("occupancy value " + std::to_string(in[x]) + " at index " +
                                    std::to_string(static_cast<std::size_t>(y) * width + x) +
                                    " is outside -1..100");
      }
      row[static_cast<std::size_t>(x)] = c;
    }
    out.assign_row(y, row);
  }
  return out;
}

}  // namespace rstar::core
