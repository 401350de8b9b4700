#include "rstar/core/testbed.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "rstar/core/map_io.hpp"
#include "rstar/core/rng.hpp"

namespace rstar::core {
namespace {

namespace fs = std::filesystem;

constexpr std::array<std::string_view, 3> kTypeNames = {"rect", "tetris", "city"};

/// Attempts per task before giving up; a failed attempt (no connected start/goal pair) is rare.
constexpr int kMaxAttempts = 32;

// Obstacle size ranges, in cells, for the paper's 501 × 501. On small grids the upper ends are
// capped (rectangles at size/8, tetromino squares at size/16) so one obstacle stays small
// against the grid and the density does not overshoot.
constexpr std::int32_t kRectMinSide = 3;
constexpr std::int32_t kRectMaxSide = 40;
constexpr std::int32_t kTetrisMinScale = 4;
constexpr std::int32_t kTetrisMaxScale = 12;
constexpr std::int32_t kTopUpMinSide = 2;
constexpr std::int32_t kTopUpMaxSide = 8;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Attempt 0 uses the seed itself; later attempts a seed derived from (seed, attempt).
std::uint64_t attempt_seed(std::uint64_t seed, int attempt) {
  if (attempt == 0) return seed;
  return splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(attempt)));
}

/// The preferred start (0, size/2) and goal (size-1, size/2); generated obstacles never cover them.
struct Anchors {
  Cell start;
  Cell goal;
  /// True when the rectangle [x0, x0+w) × [y0, y0+h) holds an anchor.
  bool hit(std::int32_t x0, std::int32_t y0, std::int32_t w, std::int32_t h) const {
    auto inside = [&](Cell c) { return c.x >= x0 && c.x < x0 + w && c.y >= y0 && c.y < y0 + h; };
    return inside(start) || inside(goal);
  }
};

/// Blocks the part of [x0, x0+w) × [y0, y0+h) that lies inside the grid.
void fill_rect(Grid& grid, std::int32_t x0, std::int32_t y0, std::int32_t w, std::int32_t h) {
  const std::int32_t xa = std::max(x0, 0);
  const std::int32_t ya = std::max(y0, 0);
  const std::int32_t xb = std::min(x0 + w, grid.width());
  const std::int32_t yb = std::min(y0 + h, grid.height());
  for (std::int32_t y = ya; y < yb; ++y) {
    for (std::int32_t x = xa; x < xb; ++x)
      grid.set_blocked({x, y}, true);
  }
}

/// Upper bound on obstacle placements per attempt, so an unreachable density ends the attempt.
std::size_t placement_budget(const Grid& grid) {
  return grid.cell_count() + 1024;
}

/// Adds rectangles with sides uniform in [lo, hi] at uniform positions (clipped at the border,
/// so the density is uniform up to the edges) until `target` cells are blocked.
bool add_rectangles(Grid& grid, Rng& rng, std::size_t target, std::int32_t lo, std::int32_t hi,
                    const Anchors& anchors) {
  const std::int32_t size = grid.width();
  hi = std::clamp(size / 8, 1, hi);
  lo = std::min(lo, hi);
  std::size_t budget = placement_budget(grid);
  while (grid.blocked_count() < target) {
    if (budget-- == 0) return false;
    const std::int32_t w = rng.between(lo, hi);
    const std::int32_t h = rng.between(lo, hi);
    const std::int32_t x0 = rng.between(1 - w, size - 1);
    const std::int32_t y0 = rng.between(1 - h, size - 1);
    if (anchors.hit(x0, y0, w, h)) continue;
    fill_rect(grid, x0, y0, w, h);
  }
  return true;
}

struct Tetromino {
  std::array<Cell, 4> squares;
};
// I O T S Z J L in unit squares, x right, y down.
constexpr std::array<Tetromino, 7> kTetrominoes = {{
    {{{{0, 0}, {1, 0}, {2, 0}, {3, 0}}}},
    {{{{0, 0}, {1, 0}, {0, 1}, {1, 1}}}},
    {{{{0, 0}, {1, 0}, {2, 0}, {1, 1}}}},
    {{{{1, 0}, {2, 0}, {0, 1}, {1, 1}}}},
    {{{{0, 0}, {1, 0}, {1, 1}, {2, 1}}}},
    {{{{0, 0}, {0, 1}, {1, 1}, {2, 1}}}},
    {{{{2, 0}, {0, 1}, {1, 1}, {2, 1}}}},
}};

/// The piece turned by quarter_turns × 90°, shifted so its smallest x and y are 0.
Tetromino rotated(Tetromino piece, std::uint32_t quarter_turns) {
  for (std::uint32_t t = 0; t < quarter_turns; ++t) {
    for (Cell& c : piece.squares)
      c = {-c.y, c.x};
  }
  std::int32_t min_x = piece.squares[0].x;
  std::int32_t min_y = piece.squares[0].y;
  for (const Cell& c : piece.squares) {
    min_x = std::min(min_x, c.x);
    min_y = std::min(min_y, c.y);
  }
  for (Cell& c : piece.squares)
    c = {c.x - min_x, c.y - min_y};
  return piece;
}

bool add_tetrominoes(Grid& grid, Rng& rng, std::size_t target, const Anchors& anchors) {
  const std::int32_t size = grid.width();
  const std::int32_t hi = std::clamp(size / 16, 1, kTetrisMaxScale);
  const std::int32_t lo = std::min(kTetrisMinScale, hi);
  std::size_t budget = placement_budget(grid);
  while (grid.blocked_count() < target) {
    if (budget-- == 0) return false;
    // Two draws as two statements: as arguments of one call their order is unspecified (GCC drew
    // the rotation first, clang the shape, so the same seed gave another grid). GCC's order is
    // kept, so the golden testbeds stay what they were.
    const auto turns = rng.below(4);
    const auto shape = rng.below(7);
    const Tetromino piece = rotated(kTetrominoes[shape], turns);
    const std::int32_t s = rng.between(lo, hi);
    std::int32_t units_w = 0;
    std::int32_t units_h = 0;
    for (const Cell& c : piece.squares) {
      units_w = std::max(units_w, c.x + 1);
      units_h = std::max(units_h, c.y + 1);
    }
    const std::int32_t x0 = rng.between(1 - units_w * s, size - 1);
    const std::int32_t y0 = rng.between(1 - units_h * s, size - 1);
    bool hit = false;
    for (const Cell& c : piece.squares)
      hit = hit || anchors.hit(x0 + c.x * s, y0 + c.y * s, s, s);
    if (hit) continue;
    for (const Cell& c : piece.squares)
      fill_rect(grid, x0 + c.x * s, y0 + c.y * s, s, s);
  }
  return true;
}

std::vector<fs::path> list_city_maps(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw std::runtime_error("city testbed: street map folder '" + folder.string() +
                             "' does not exist (set TestbedOptions::city_maps)");
  }
  std::vector<fs::path> maps;
  try {
    for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
      if (entry.is_regular_file() && entry.path().extension() == ".map")
        maps.push_back(entry.path());
    }
  } catch (const fs::filesystem_error& e) {
    throw std::runtime_error("city testbed: cannot list '" + folder.string() + "': " + e.what());
  }
  if (maps.empty()) {
    throw std::runtime_error("city testbed: no Moving AI *.map files in '" + folder.string() + "'");
  }
  std::sort(maps.begin(), maps.end(), [](const fs::path& a, const fs::path& b) {
    return a.filename().string() < b.filename().string();
  });
  return maps;
}

/// Maps a destination coordinate to the source along one axis: a random window when the source
/// is at least as long, nearest-neighbour resampling when it is shorter.
struct AxisMap {
  std::int32_t source_len = 0;
  std::int32_t size = 0;
  std::int32_t offset = 0;
  bool flip = false;

  std::int32_t operator()(std::int32_t d) const {
    if (flip) d = size - 1 - d;
    if (source_len >= size) return offset + d;
    return static_cast<std::int32_t>(static_cast<std::int64_t>(d) * source_len / size);
  }
};

AxisMap make_axis(Rng& rng, std::int32_t source_len, std::int32_t size) {
  AxisMap axis{source_len, size, 0, false};
  if (source_len > size) axis.offset = static_cast<std::int32_t>(rng.below(source_len - size + 1));
  axis.flip = rng.below(2) == 1;
  return axis;
}

Grid city_base(Rng& rng, std::int32_t size, const std::vector<fs::path>& maps) {
  const Grid source = read_movingai_map(maps[rng.below(static_cast<std::uint32_t>(maps.size()))]);
  const AxisMap ax = make_axis(rng, source.width(), size);
  const AxisMap ay = make_axis(rng, source.height(), size);
  Grid grid(size, size);
  for (std::int32_t y = 0; y < size; ++y) {
    const std::int32_t sy = ay(y);
    for (std::int32_t x = 0; x < size; ++x) {
      if (source.is_blocked({ax(x), sy})) grid.set_blocked({x, y}, true);
    }
  }
  return grid;
}

/// Connected-component search over the padded buffer, 8-connected without corner cutting.
/// Components are labelled only from left-edge cells, at most size ≤ Grid::kMaxSide of them, so
/// 16-bit labels suffice; blocked cells (and the border) carry kWall.
class Components {
  static_assert(Grid::kMaxSide < 0xffff, "a label per left-edge cell must fit 16 bits");

 public:
  explicit Components(const Grid& grid)
      : grid_(grid),
        label_(grid.padded_size()),
        stack_(new std::uint32_t[grid.cell_count()]),
        pw_(grid.padded_width()) {
    const std::uint8_t* d = grid.padded_data();
    for (std::size_t i = 0; i < label_.size(); ++i)
      label_[i] = d[i] == Grid::kFree ? 0 : kWall;
  }

  /// Labels the component of `seed` (a free, unlabelled cell) with a fresh label and returns it.
  std::uint16_t fill(std::uint32_t seed) {
    const auto label = static_cast<std::uint16_t>(++labels_);
    std::uint16_t* l = label_.data();
    std::uint32_t* stack = stack_.get();
    std::size_t top = 0;  // a cell is pushed once, when labelled, so cell_count() bounds this
    l[seed] = label;
    stack[top++] = seed;
    const std::uint32_t pw = pw_;
    while (top > 0) {
      const std::uint32_t i = stack[--top];
      auto visit = [&](std::uint32_t n) {
        if (l[n] == 0) {
          l[n] = label;
          stack[top++] = n;
        }
      };
      const bool left = l[i - 1] != kWall;
      const bool right = l[i + 1] != kWall;
      const bool up = l[i - pw] != kWall;
      const bool down = l[i + pw] != kWall;
      if (left) visit(i - 1);
      if (right) visit(i + 1);
      if (up) visit(i - pw);
      if (down) visit(i + pw);
      if (left && up) visit(i - pw - 1);
      if (right && up) visit(i - pw + 1);
      if (left && down) visit(i + pw - 1);
      if (right && down) visit(i + pw + 1);
    }
    return label;
  }
  /// 0 for a free cell not yet reached, kWall for a blocked one.
  std::uint16_t label(Cell c) const { return label_[grid_.raw_index(c)]; }

  static constexpr std::uint16_t kWall = 0xffff;

 private:
  const Grid& grid_;
  std::vector<std::uint16_t> label_;
  std::unique_ptr<std::uint32_t[]> stack_;
  std::uint32_t pw_;
  std::uint32_t labels_ = 0;
};

/// Rows of an edge in order of preference: size/2, then alternately one above and one below.
std::vector<std::int32_t> edge_order(std::int32_t size) {
  std::vector<std::int32_t> order;
  order.reserve(static_cast<std::size_t>(size));
  const std::int32_t mid = size / 2;
  for (std::int32_t d = 0; static_cast<std::int32_t>(order.size()) < size; ++d) {
    if (mid - d >= 0) order.push_back(mid - d);
    if (d > 0 && mid + d < size) order.push_back(mid + d);
  }
  return order;
}

/// The left-edge cell nearest (0, size/2) whose component reaches the right edge, and the
/// right-edge cell nearest (size-1, size/2) in that component; ties go to the smaller y.
std::optional<std::pair<Cell, Cell>> pick_endpoints(const Grid& grid) {
  const std::int32_t size = grid.width();
  const std::vector<std::int32_t> order = edge_order(size);
  Components components(grid);
  for (const std::int32_t sy : order) {
    const Cell start{0, sy};
    if (components.label(start) != 0) continue;  // blocked, or a component already tried
    const std::uint16_t label = components.fill(grid.raw_index(start));
    for (const std::int32_t gy : order) {
      const Cell goal{size - 1, gy};
      if (components.label(goal) == label) return std::pair{start, goal};
    }
  }
  return std::nullopt;
}

}  // namespace

std::string_view to_string(TestbedType t) {
  return kTypeNames.at(static_cast<std::size_t>(t));
}

TestbedType parse_testbed_type(std::string_view s) {
  for (std::size_t i = 0; i < kTypeNames.size(); ++i) {
    if (kTypeNames[i] == s) return static_cast<TestbedType>(i);
  }
  throw std::invalid_argument("unknown testbed type '" + std::string(s) +
                              "' (expected rect, tetris or city)");
}

TestbedTask generate_testbed(TestbedType type, std::uint64_t seed, const TestbedOptions& options) {
  const std::int32_t size = options.size;
  if (size < 2 || size > Grid::kMaxSide) {
    throw std::invalid_argument("testbed size " + std::to_string(size) + " is outside 2.." +
                                std::to_string(Grid::kMaxSide));
  }
  if (!(options.min_blocked >= 0.0 && options.min_blocked < 1.0)) {
    throw std::invalid_argument("testbed min_blocked " + std::to_string(options.min_blocked) +
                                " is outside [0, 1)");
  }
  const std::size_t cells = static_cast<std::size_t>(size) * static_cast<std::size_t>(size);
  const auto target =
      static_cast<std::size_t>(std::ceil(options.min_blocked * static_cast<double>(cells)));
  const Anchors anchors{{0, size / 2}, {size - 1, size / 2}};

  std::vector<fs::path> city_maps;
  if (type == TestbedType::city) city_maps = list_city_maps(options.city_maps);

  for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
    Rng rng(attempt_seed(seed, attempt));
    Grid grid;
    bool dense_enough = false;
    switch (type) {
      case TestbedType::rect:
        grid = Grid(size, size);
        dense_enough = add_rectangles(grid, rng, target, kRectMinSide, kRectMaxSide, anchors);
        break;
      case TestbedType::tetris:
        grid = Grid(size, size);
        dense_enough = add_tetrominoes(grid, rng, target, anchors);
        break;
      case TestbedType::city:
        grid = city_base(rng, size, city_maps);
        dense_enough = add_rectangles(grid, rng, target, kTopUpMinSide, kTopUpMaxSide, anchors);
        break;
    }
    if (!dense_enough) continue;
    if (const auto endpoints = pick_endpoints(grid)) {
      return TestbedTask{std::move(grid), endpoints->first, endpoints->second};
    }
  }
  throw std::runtime_error(
      "testbed " + std::string(to_string(type)) + " seed " + std::to_string(seed) +
      ": no grid reached min_blocked with a connected start and goal in " +
      std::to_string(kMaxAttempts) + " attempts (size " + std::to_string(size) + ", min_blocked " +
      std::to_string(options.min_blocked) + ")");
}

}  // namespace rstar::core
