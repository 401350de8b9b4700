#include "rstar/core/testbed.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "rstar/core/map_io.hpp"
#include "test_support.hpp"

namespace rstar::core {

// Readable failure messages for cells (found by argument-dependent lookup).
void PrintTo(const Cell& c, std::ostream* os) {
  *os << "(" << c.x << ", " << c.y << ")";
}

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

/// Breadth-first reachability, 8-connected, a diagonal step needing both orthogonal cells free.
bool connected(const Grid& grid, Cell from, Cell to) {
  if (!grid.is_free(from) || !grid.is_free(to)) return false;
  const auto w = static_cast<std::size_t>(grid.width());
  std::vector<bool> seen(grid.cell_count(), false);
  std::deque<Cell> queue{from};
  seen[static_cast<std::size_t>(from.y) * w + static_cast<std::size_t>(from.x)] = true;
  while (!queue.empty()) {
    const Cell c = queue.front();
    queue.pop_front();
    if (c == to) return true;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const Cell n{c.x + dx, c.y + dy};
        if ((dx == 0 && dy == 0) || !grid.is_free(n)) continue;
        if (dx != 0 && dy != 0 &&
            (!grid.is_free({c.x + dx, c.y}) || !grid.is_free({c.x, c.y + dy}))) {
          continue;
        }
        const std::size_t id = static_cast<std::size_t>(n.y) * w + static_cast<std::size_t>(n.x);
        if (!seen[id]) {
          seen[id] = true;
          queue.push_back(n);
        }
      }
    }
  }
  return false;
}

/// FNV-1a (64-bit) over the size and one byte per cell, row-major.
std::uint64_t fnv1a(const Grid& grid) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto add = [&h](std::uint8_t byte) {
    h ^= byte;
    h *= 0x100000001b3ULL;
  };
  for (const std::int32_t side : {grid.width(), grid.height()}) {
    for (int shift = 0; shift < 32; shift += 8)
      add(static_cast<std::uint8_t>(side >> shift));
  }
  for (std::int32_t y = 0; y < grid.height(); ++y) {
    for (std::int32_t x = 0; x < grid.width(); ++x)
      add(grid.is_blocked({x, y}) ? 1 : 0);
  }
  return h;
}

void expect_valid_task(const TestbedTask& task, const TestbedOptions& options, double max_blocked) {
  const std::int32_t size = options.size;
  EXPECT_EQ(task.grid.width(), size);
  EXPECT_EQ(task.grid.height(), size);
  EXPECT_GE(task.grid.blocked_fraction(), options.min_blocked);
  EXPECT_LE(task.grid.blocked_fraction(), max_blocked);
  EXPECT_EQ(task.start.x, 0);
  EXPECT_EQ(task.goal.x, size - 1);
  EXPECT_TRUE(task.grid.is_free(task.start));
  EXPECT_TRUE(task.grid.is_free(task.goal));
  EXPECT_TRUE(connected(task.grid, task.start, task.goal));
}

class GeneratedTestbed : public ::testing::TestWithParam<TestbedType> {};

TEST_P(GeneratedTestbed, MeetsThePaperConditionsForSeveralSeeds) {
  const TestbedOptions options;
  int on_the_middle_row = 0;
  constexpr int kSeeds = 8;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    SCOPED_TRACE(seed);
    const TestbedTask task = generate_testbed(GetParam(), seed, options);
    expect_valid_task(task, options, 0.40);
    // The cells (0, 250) and (500, 250) are never covered by generated obstacles, so the
    // endpoints stay on the middle row unless that cell is cut off.
    EXPECT_LE(std::abs(task.start.y - 250), 50);
    EXPECT_LE(std::abs(task.goal.y - 250), 50);
    if (task.start.y == 250 && task.goal.y == 250) ++on_the_middle_row;
  }
  EXPECT_GE(on_the_middle_row, kSeeds - 2);
}

TEST_P(GeneratedTestbed, IsDeterministicPerSeed) {
  const TestbedTask a = generate_testbed(GetParam(), 42);
  const TestbedTask b = generate_testbed(GetParam(), 42);
  EXPECT_EQ(a.grid, b.grid);
  EXPECT_EQ(a.start, b.start);
  EXPECT_EQ(a.goal, b.goal);
  const TestbedTask c = generate_testbed(GetParam(), 43);
  EXPECT_NE(a.grid, c.grid);
}

TEST_P(GeneratedTestbed, SmallGridsOverManySeeds) {
  TestbedOptions options;
  options.size = 64;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    SCOPED_TRACE(seed);
    expect_valid_task(generate_testbed(GetParam(), seed, options), options, 0.40);
  }
}

TEST_P(GeneratedTestbed, HonoursAHigherDensity) {
  TestbedOptions options;
  options.min_blocked = 0.40;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    expect_valid_task(generate_testbed(GetParam(), seed, options), options, 0.45);
  }
}

INSTANTIATE_TEST_SUITE_P(RectAndTetris, GeneratedTestbed,
                         ::testing::Values(TestbedType::rect, TestbedType::tetris),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

// These constants pin cross-platform determinism: the generators use only rstar::core::Rng, so
// the same seed must give the same grid with every compiler, standard library and CPU. If a
// deliberate change to a generator moves them, record the new values and say so in the change.
TEST(TestbedGolden, RectSeed1) {
  const TestbedTask task = generate_testbed(TestbedType::rect, 1);
  EXPECT_EQ(fnv1a(task.grid), 0x86fd9c5d3c125508ULL);
  EXPECT_EQ(task.grid.blocked_count(), 75755U);
  EXPECT_EQ(task.start, (Cell{0, 250}));
  EXPECT_EQ(task.goal, (Cell{500, 250}));
}

TEST(TestbedGolden, TetrisSeed1) {
  const TestbedTask task = generate_testbed(TestbedType::tetris, 1);
  EXPECT_EQ(fnv1a(task.grid), 0x711d7b3fd63bab31ULL);
  EXPECT_EQ(task.grid.blocked_count(), 75366U);
  EXPECT_EQ(task.start, (Cell{0, 250}));
  EXPECT_EQ(task.goal, (Cell{500, 250}));
}

std::optional<TestbedOptions> city_options() {
  const auto maps = test::maps_dir();
  if (!maps) return std::nullopt;
  TestbedOptions options;
  options.city_maps = *maps / "movingai/street";
  return options;
}

TEST(CityTestbed, MeetsThePaperConditionsForSeveralSeeds) {
  const auto options = city_options();
  if (!options) GTEST_SKIP() << "needs ../shared/maps";
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE(seed);
    const TestbedTask task = generate_testbed(TestbedType::city, seed, *options);
    expect_valid_task(task, *options, 0.40);
    EXPECT_LE(std::abs(task.start.y - 250), 60);
    EXPECT_LE(std::abs(task.goal.y - 250), 60);
  }
}

TEST(CityTestbed, IsDeterministicPerSeed) {
  const auto options = city_options();
  if (!options) GTEST_SKIP() << "needs ../shared/maps";
  const TestbedTask a = generate_testbed(TestbedType::city, 7, *options);
  const TestbedTask b = generate_testbed(TestbedType::city, 7, *options);
  EXPECT_EQ(a.grid, b.grid);
  EXPECT_EQ(a.start, b.start);
  EXPECT_EQ(a.goal, b.goal);
  EXPECT_NE(generate_testbed(TestbedType::city, 8, *options).grid, a.grid);
}

TEST(CityTestbed, GoldenSeed1) {
  const auto options = city_options();
  if (!options) GTEST_SKIP() << "needs ../shared/maps";
  // Pins the map choice (maps sorted by name), crop, flip and top-up for the unmodified maps.
  const TestbedTask task = generate_testbed(TestbedType::city, 1, *options);
  EXPECT_EQ(fnv1a(task.grid), 0xbeb75a5254fba4edULL);
  EXPECT_EQ(task.grid.blocked_count(), 75306U);
  EXPECT_EQ(task.start, (Cell{0, 250}));
  EXPECT_EQ(task.goal, (Cell{500, 250}));
}

/// The grid `source` mapped to size × size by `pick` (destination coordinate → source
/// coordinate per axis), optionally flipped.
Grid transformed(const Grid& source, std::int32_t size, bool flip_x, bool flip_y,
                 std::int32_t (*pick_x)(std::int32_t, std::int32_t),
                 std::int32_t (*pick_y)(std::int32_t, std::int32_t), std::int32_t ox,
                 std::int32_t oy) {
  Grid out(size, size);
  for (std::int32_t y = 0; y < size; ++y) {
    for (std::int32_t x = 0; x < size; ++x) {
      const std::int32_t dx = flip_x ? size - 1 - x : x;
      const std::int32_t dy = flip_y ? size - 1 - y : y;
      if (source.is_blocked({pick_x(dx, ox), pick_y(dy, oy)})) out.set_blocked({x, y}, true);
    }
  }
  return out;
}

class CityFolder {
 public:
  explicit CityFolder(const std::string& map_text) {
    path_ = fs::temp_directory_path() /
            ("rstar_city_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::create_directories(path_);
    std::ofstream(path_ / "only.map") << map_text;
  }
  ~CityFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  CityFolder(const CityFolder&) = delete;
  CityFolder& operator=(const CityFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

TEST(CityTestbed, SmallerMapsAreResampledNearestNeighbour) {
  const std::string text = "type octile\nheight 4\nwidth 4\nmap\n....\n.@..\n...@\n@...\n";
  const CityFolder folder(text);
  const Grid source = parse_movingai_map(text);
  TestbedOptions options;
  options.size = 8;
  options.min_blocked = 0.0;  // no top-up: the grid is exactly the resampled map
  options.city_maps = folder.path();
  auto half = +[](std::int32_t d, std::int32_t) { return d * 4 / 8; };
  for (std::uint64_t seed = 0; seed < 16; ++seed) {
    SCOPED_TRACE(seed);
    const TestbedTask task = generate_testbed(TestbedType::city, seed, options);
    bool matched = false;
    for (const bool fx : {false, true}) {
      for (const bool fy : {false, true}) {
        matched = matched || task.grid == transformed(source, 8, fx, fy, half, half, 0, 0);
      }
    }
    EXPECT_TRUE(matched);
    EXPECT_EQ(task.grid.blocked_count(), 12U);
  }
}

TEST(CityTestbed, LargerMapsAreCroppedToAWindow) {
  std::string rows;
  for (int y = 0; y < 12; ++y) {
    for (int x = 0; x < 12; ++x)
      rows += (x * 7 + y * 5) % 11 == 0 ? '@' : '.';
    rows += '\n';
  }
  const std::string text = "type octile\nheight 12\nwidth 12\nmap\n" + rows;
  const CityFolder folder(text);
  const Grid source = parse_movingai_map(text);
  TestbedOptions options;
  options.size = 8;
  options.min_blocked = 0.0;
  options.city_maps = folder.path();
  auto shift = +[](std::int32_t d, std::int32_t offset) { return d + offset; };
  for (std::uint64_t seed = 0; seed < 16; ++seed) {
    SCOPED_TRACE(seed);
    const TestbedTask task = generate_testbed(TestbedType::city, seed, options);
    bool matched = false;
    for (std::int32_t oy = 0; oy <= 4; ++oy) {
      for (std::int32_t ox = 0; ox <= 4; ++ox) {
        for (const bool fx : {false, true}) {
          for (const bool fy : {false, true}) {
            matched = matched || task.grid == transformed(source, 8, fx, fy, shift, shift, ox, oy);
          }
        }
      }
    }
    EXPECT_TRUE(matched);
  }
}

TEST(CityTestbed, TopsUpToTheDensity) {
  const CityFolder folder("type octile\nheight 64\nwidth 64\nmap\n" + [] {
    std::string rows;
    for (int y = 0; y < 64; ++y)
      rows += std::string(64, '.') + "\n";
    return rows;
  }());
  TestbedOptions options;
  options.size = 64;
  options.city_maps = folder.path();
  const TestbedTask task = generate_testbed(TestbedType::city, 3, options);
  expect_valid_task(task, options, 0.35);
}

TEST(CityTestbed, MissingOrEmptyFolderThrows) {
  TestbedOptions options;
  options.city_maps = fs::temp_directory_path() / "rstar_no_such_folder_for_city_maps";
  EXPECT_THAT([&] { generate_testbed(TestbedType::city, 1, options); },
              ThrowsMessage<std::runtime_error>(HasSubstr("rstar_no_such_folder_for_city_maps")));

  const fs::path empty =
      fs::temp_directory_path() / ("rstar_empty_city_" + std::to_string(::getpid()));
  fs::create_directories(empty);
  options.city_maps = empty;
  EXPECT_THAT([&] { generate_testbed(TestbedType::city, 1, options); },
              ThrowsMessage<std::runtime_error>(HasSubstr("no Moving AI *.map files")));
  fs::remove_all(empty);
}

TEST(Testbed, TypeNamesRoundTrip) {
  for (const TestbedType t : {TestbedType::rect, TestbedType::tetris, TestbedType::city}) {
    EXPECT_EQ(parse_testbed_type(to_string(t)), t);
  }
  EXPECT_EQ(to_string(TestbedType::tetris), "tetris");
  EXPECT_THAT([] { parse_testbed_type("maze"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("unknown testbed type 'maze'")));
}

TEST(Testbed, RejectsBadOptions) {
  TestbedOptions options;
  options.size = 1;
  EXPECT_THROW(generate_testbed(TestbedType::rect, 1, options), std::invalid_argument);
  options.size = Grid::kMaxSide + 1;
  EXPECT_THROW(generate_testbed(TestbedType::rect, 1, options), std::invalid_argument);
  options = {};
  options.min_blocked = 1.0;
  EXPECT_THROW(generate_testbed(TestbedType::tetris, 1, options), std::invalid_argument);
  options.min_blocked = -0.1;
  EXPECT_THROW(generate_testbed(TestbedType::tetris, 1, options), std::invalid_argument);
}

TEST(Testbed, ZeroDensityIsAnEmptyGridWithMiddleEndpoints) {
  TestbedOptions options;
  options.min_blocked = 0.0;
  const TestbedTask task = generate_testbed(TestbedType::rect, 5, options);
  EXPECT_EQ(task.grid.blocked_count(), 0U);
  EXPECT_EQ(task.start, (Cell{0, 250}));
  EXPECT_EQ(task.goal, (Cell{500, 250}));
}

}  // namespace
}  // namespace rstar::core
