#include "rstar/core/map_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "temp_dir.hpp"
#include "test_support.hpp"

namespace rstar::core {

// Readable failure messages for cells (found by argument-dependent lookup).
void PrintTo(const Cell& c, std::ostream* os) {
  *os << "(" << c.x << ", " << c.y << ")";
}

namespace {

namespace fs = std::filesystem;
using test::TempDir;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

/// The grid as rows of '.' and '@', for exact comparisons with readable failures.
std::vector<std::string> picture(const Grid& grid) {
  std::vector<std::string> rows;
  for (std::int32_t y = 0; y < grid.height(); ++y) {
    std::string row;
    for (std::int32_t x = 0; x < grid.width(); ++x)
      row += grid.is_free({x, y}) ? '.' : '@';
    rows.push_back(row);
  }
  return rows;
}

std::string map_text(int height, int width, const std::string& rows) {
  return "type octile\nheight " + std::to_string(height) + "\nwidth " + std::to_string(width) +
         "\nmap\n" + rows;
}

// ---- Moving AI .map
// ------------------------------------------------------------------------------

TEST(MovingAiMap, ParsesEveryCharacterToExactCells) {
  const Grid grid = parse_movingai_map(map_text(3, 4, ".@G.\nS.OT\nW...\n"));
  EXPECT_EQ(grid.width(), 4);
  EXPECT_EQ(grid.height(), 3);
  EXPECT_THAT(picture(grid), ::testing::ElementsAre(".@..", "..@@", "@..."));
  EXPECT_EQ(grid.blocked_count(), 4U);
  EXPECT_TRUE(grid.is_free({0, 0}));
  EXPECT_TRUE(grid.is_blocked({1, 0}));
  EXPECT_TRUE(grid.is_free({2, 0}));     // G
  EXPECT_TRUE(grid.is_free({0, 1}));     // S
  EXPECT_TRUE(grid.is_blocked({2, 1}));  // O
  EXPECT_TRUE(grid.is_blocked({3, 1}));  // T
  EXPECT_TRUE(grid.is_blocked({0, 2}));  // W
}

TEST(MovingAiMap, AcceptsCrlfAndMissingFinalNewline) {
  const std::string crlf = "type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n.@.\r\n@..";
  const Grid grid = parse_movingai_map(crlf);
  EXPECT_THAT(picture(grid), ::testing::ElementsAre(".@.", "@.."));
  EXPECT_EQ(parse_movingai_map(map_text(2, 3, ".@.\n@..")), grid);
  EXPECT_EQ(parse_movingai_map(map_text(2, 3, ".@.\r\n@..\r\n")), grid);
}

TEST(MovingAiMap, ToleratesTrailingBlankLinesAndWidthBeforeHeight) {
  const Grid grid = parse_movingai_map(map_text(2, 2, "@.\n.@\n\n\r\n"));
  EXPECT_THAT(picture(grid), ::testing::ElementsAre("@.", ".@"));
  const Grid swapped = parse_movingai_map("type octile\nwidth 3\nheight 1\nmap\n..@\n");
  EXPECT_EQ(swapped.width(), 3);
  EXPECT_EQ(swapped.height(), 1);
  EXPECT_THAT(picture(swapped), ::testing::ElementsAre("..@"));
}

TEST(MovingAiMap, FormatsExactlyAndRoundTrips) {
  Grid grid(4, 2);
  grid.set_blocked({0, 0}, true);
  grid.set_blocked({3, 1}, true);
  grid.set_blocked({2, 0}, true);
  const std::string text = format_movingai_map(grid);
  EXPECT_EQ(text, "type octile\nheight 2\nwidth 4\nmap\n@.@.\n...@\n");
  EXPECT_EQ(parse_movingai_map(text), grid);
}

TEST(MovingAiMap, WriteReadRoundTripThroughAFile) {
  TempDir dir;
  Grid grid(7, 5);
  for (std::int32_t i = 0; i < 5; ++i)
    grid.set_blocked({i + 1, i}, true);
  const fs::path file = dir.path() / "diag.map";
  write_movingai_map(grid, file);
  EXPECT_EQ(read_movingai_map(file), grid);
  EXPECT_EQ(read_grid(file), grid);
}

void expect_map_error(const std::string& text, const std::string& fact) {
  SCOPED_TRACE(text);
  EXPECT_THAT([&] { parse_movingai_map(text, "test.map"); },
              ThrowsMessage<MapFormatError>(HasSubstr(fact)));
}

TEST(MovingAiMap, RejectsMalformedHeaders) {
  expect_map_error("", "test.map:1: empty file");
  expect_map_error("typ octile\nheight 1\nwidth 1\nmap\n.\n", "test.map:1: expected 'type octile'");
  expect_map_error("type tile\nheight 1\nwidth 1\nmap\n.\n",
                   "test.map:1: unsupported map type 'tile'");
  expect_map_error("type octile\nheight 1\nwidth 1\n", "unexpected end of file in the header");
  expect_map_error("type octile\nheight 1\nwidth 1\nmapp\n.\n", "test.map:4: expected 'height H'");
  expect_map_error("type octile\nheight 1\nmap\n.\n", "test.map:3: missing 'width'");
  expect_map_error("type octile\nwidth 1\nmap\n.\n", "test.map:3: missing 'height'");
  expect_map_error("type octile\nheight 1\nheight 1\nwidth 1\nmap\n.\n",
                   "test.map:3: duplicate 'height'");
  expect_map_error("type octile\nheight x1\nwidth 1\nmap\n.\n",
                   "test.map:2: height is not an integer");
  expect_map_error("type octile\nheight -3\nwidth 1\nmap\n.\n",
                   "test.map:2: height -3 is outside 1..32768");
}

TEST(MovingAiMap, RejectsSizesOutsideTheGridLimits) {
  expect_map_error(map_text(0, 1, ""), "test.map:2: height 0 is outside 1..32768");
  expect_map_error(map_text(1, 0, ""), "test.map:3: width 0 is outside 1..32768");
  expect_map_error(map_text(1, Grid::kMaxSide + 1, "."),
                   "test.map:3: width 32769 is outside 1..32768");
  expect_map_error(map_text(Grid::kMaxSide + 1, 1, "."), "test.map:2: height 32769 is outside");
  // A maximal declared size with almost no data is refused from the text alone.
  expect_map_error(map_text(Grid::kMaxSide, Grid::kMaxSide, "..\n"),
                   "test.map:6: expected 32768 map rows, found 1");
}

TEST(MovingAiMap, RejectsRowsThatDoNotMatchTheHeader) {
  expect_map_error(map_text(3, 2, "..\n..\n"), "test.map:7: expected 3 map rows, found 2");
  expect_map_error(map_text(1, 2, "..\n..\n"),
                   "test.map:6: more than the declared height of 1 rows");
  expect_map_error(map_text(2, 3, "...\n..\n"),
                   "test.map:6: row 1 has 2 characters, expected the declared width 3");
  expect_map_error(map_text(2, 3, "....\n...\n"), "test.map:5: row 0 has 4 characters");
  expect_map_error(map_text(2, 3, "...\n\n...\n"), "test.map:6: row 1 has 0 characters");
}

TEST(MovingAiMap, RejectsBadCharactersWithLineAndColumn) {
  expect_map_error(map_text(2, 3, "...\n.x.\n"), "test.map:6: column 2: bad map character 'x'");
  expect_map_error(map_text(1, 3, "..\t\n"), "test.map:5: column 3: bad map character byte 0x09");
  expect_map_error(map_text(1, 3, ". .\n"), "column 2: bad map character byte 0x20");
}

TEST(MovingAiMap, MissingFileNamesTheFile) {
  TempDir dir;
  const fs::path file = dir.path() / "absent.map";
  EXPECT_THAT([&] { read_movingai_map(file); },
              ThrowsMessage<MapFormatError>(HasSubstr(file.string() + ": cannot open file")));
  EXPECT_THAT([&] { read_movingai_map(dir.path()); },
              ThrowsMessage<MapFormatError>(HasSubstr("is a directory")));
}

TEST(ReadGrid, RejectsUnknownExtensions) {
  EXPECT_THAT(
      [] { read_grid("maps/thing.png"); },
      ThrowsMessage<MapFormatError>(HasSubstr("maps/thing.png: unknown map format '.png'")));
  EXPECT_THAT([] { read_grid("maps/noext"); },
              ThrowsMessage<MapFormatError>(HasSubstr("unknown map format")));
}

TEST(ReadGrid, DispatchesOnUppercaseExtension) {
  TempDir dir;
  const fs::path file = dir.write("upper.MAP", map_text(1, 2, ".@\n"));
  EXPECT_THAT(picture(read_grid(file)), ::testing::ElementsAre(".@"));
}

// ---- Moving AI .map.scen
// -------------------------------------------------------------------------

TEST(MovingAiScen, ParsesExactFields) {
  const std::string text =
      "version 1\n"
      "0\tarena2.map\t281\t209\t99\t159\t101\t162\t3.82842712\r\n"
      "\n"
      "7\tmy map.map\t10\t12\t0\t11\t9\t0\t0";
  const auto problems = parse_movingai_scen(text);
  ASSERT_EQ(problems.size(), 2U);
  EXPECT_EQ(problems[0].bucket, 0);
  EXPECT_EQ(problems[0].map, "arena2.map");
  EXPECT_EQ(problems[0].map_width, 281);
  EXPECT_EQ(problems[0].map_height, 209);
  EXPECT_EQ(problems[0].start, (Cell{99, 159}));
  EXPECT_EQ(problems[0].goal, (Cell{101, 162}));
  EXPECT_DOUBLE_EQ(problems[0].optimal_length, 3.82842712);
  EXPECT_EQ(problems[1].bucket, 7);
  EXPECT_EQ(problems[1].map, "my map.map");
  EXPECT_EQ(problems[1].map_width, 10);
  EXPECT_EQ(problems[1].map_height, 12);
  EXPECT_EQ(problems[1].start, (Cell{0, 11}));
  EXPECT_EQ(problems[1].goal, (Cell{9, 0}));
  EXPECT_EQ(problems[1].optimal_length, 0.0);
}

TEST(MovingAiScen, AcceptsSpaceSeparatedLinesAndAnEmptyList) {
  const auto problems = parse_movingai_scen("version 1.0\n2 a.map 5 6 1 2 3 4 2.5\n");
  ASSERT_EQ(problems.size(), 1U);
  EXPECT_EQ(problems[0].map, "a.map");
  EXPECT_EQ(problems[0].goal, (Cell{3, 4}));
  EXPECT_EQ(problems[0].optimal_length, 2.5);
  EXPECT_TRUE(parse_movingai_scen("version 1\n").empty());
}

std::vector<ScenarioProblem> sample_problems() {
  return {{0, "a.map", 281, 209, {99, 159}, {101, 162}, 3.82842712},
          {3, "a.map", 281, 209, {0, 0}, {280, 208}, 1.0 / 3.0},
          {12, "b.map", 1, 1, {0, 0}, {0, 0}, 0.0}};
}

void expect_same(const std::vector<ScenarioProblem>& a, const std::vector<ScenarioProblem>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].bucket, b[i].bucket);
    EXPECT_EQ(a[i].map, b[i].map);
    EXPECT_EQ(a[i].map_width, b[i].map_width);
    EXPECT_EQ(a[i].map_height, b[i].map_height);
    EXPECT_EQ(a[i].start, b[i].start);
    EXPECT_EQ(a[i].goal, b[i].goal);
    EXPECT_EQ(a[i].optimal_length, b[i].optimal_length);  // shortest round-trip formatting
  }
}

TEST(MovingAiScen, FormatsExactlyAndRoundTrips) {
  const auto problems = sample_problems();
  const std::string text = format_movingai_scen(problems);
  EXPECT_EQ(text,
            "version 1\n"
            "0\ta.map\t281\t209\t99\t159\t101\t162\t3.82842712\n"
            "3\ta.map\t281\t209\t0\t0\t280\t208\t0.3333333333333333\n"
            "12\tb.map\t1\t1\t0\t0\t0\t0\t0\n");
  expect_same(parse_movingai_scen(text), problems);
}

TEST(MovingAiScen, WriteReadRoundTripThroughAFile) {
  TempDir dir;
  const fs::path file = dir.path() / "a.map.scen";
  write_movingai_scen(sample_problems(), file);
  expect_same(read_movingai_scen(file), sample_problems());
}

TEST(MovingAiScen, RefusesToFormatUnwritableMapNames) {
  std::vector<ScenarioProblem> problems = sample_problems();
  problems[1].map = "a\tb";
  EXPECT_THROW(format_movingai_scen(problems), std::invalid_argument);
}

void expect_scen_error(const std::string& text, const std::string& fact) {
  SCOPED_TRACE(text);
  EXPECT_THAT([&] { parse_movingai_scen(text, "t.scen"); },
              ThrowsMessage<MapFormatError>(HasSubstr(fact)));
}

TEST(MovingAiScen, RejectsMalformedLines) {
  expect_scen_error("", "t.scen:1: empty file");
  expect_scen_error("0\ta.map\t5\t5\t0\t0\t1\t1\t1\n", "t.scen:1: expected 'version 1'");
  expect_scen_error("version one\n", "t.scen:1: expected 'version 1'");
  expect_scen_error("version 1\n0\ta.map\t5\t5\t0\t0\t1\t1\n", "t.scen:2: expected 9 fields");
  expect_scen_error("version 1\n0\ta.map\t5\t5\t0\t0\t1\t1\t1\t9\n", "found 10");
  expect_scen_error("version 1\n0\ta.map\t5\tfive\t0\t0\t1\t1\t1\n",
                    "t.scen:2: height is not a non-negative integer: 'five'");
  expect_scen_error("version 1\n0\ta.map\t5\t5\t-1\t0\t1\t1\t1\n", "start_x is not a non-negative");
  expect_scen_error("version 1\n0\ta.map\t5\t5\t0\t0\t1\t1\tlong\n", "optimal length is not");
  expect_scen_error("version 1\n\n0\ta.map\t5\t5\t5\t0\t1\t1\t1\n",
                    "t.scen:3: start is outside the declared map size");
  expect_scen_error("version 1\n0\ta.map\t5\t5\t0\t0\t1\t5\t1\n", "goal is outside");
  expect_scen_error("version 1\n0\ta.map\t0\t5\t0\t0\t0\t0\t1\n",
                    "map size 0x5 is outside 1..32768");
  expect_scen_error("version 1\n0\t\t5\t5\t0\t0\t0\t0\t1\n", "empty map name");
}

// Found by fuzz_movingai_scen: a '\r' inside a tab-separated map name was read, and the writer then
// refused to write the problems back (a name it cannot hold).
TEST(MovingAiScen, RejectsACarriageReturnInsideAMapName) {
  expect_scen_error("version 1\n0\tmap\rname.map\t8\t8\t7\t7\t0\t0\t9.899\n",
                    "t.scen:2: map name 'map\rname.map' holds a carriage return");
  // At the end of a line it is the CRLF terminator, not part of the name.
  const auto problems = parse_movingai_scen("version 1\r\n0\ta.map\t8\t8\t7\t7\t0\t0\t9.5\r\n");
  ASSERT_EQ(problems.size(), 1U);
  EXPECT_EQ(problems[0].map, "a.map");
  EXPECT_EQ(parse_movingai_scen(format_movingai_scen(problems))[0].map, "a.map");
}

// ---- The real benchmark maps
// ---------------------------------------------------------------------

struct RealMap {
  const char* path;  ///< under movingai/, without .map
  std::int32_t width;
  std::int32_t height;
  std::size_t blocked;    ///< counted independently from the file
  std::size_t scenarios;  ///< problem lines in the .map.scen
};
// Dimensions, blocked counts and scenario counts taken from the files with a separate script.
constexpr RealMap kRealMaps[] = {
    {"dao/arena2", 281, 209, 34418, 910},
    {"maze/maze512-1-0", 512, 512, 131073, 12120},
    {"random/random512-10-0", 512, 512, 26244, 1780},
    {"room/8room_000", 512, 512, 55502, 2140},
    {"street/Berlin_0_256", 256, 256, 17389, 930},
    {"street/Berlin_0_512", 512, 512, 65477, 1870},
    {"street/Boston_0_512", 512, 512, 65419, 1890},
    {"street/Denver_2_256", 256, 256, 17387, 910},
    {"street/Paris_1_512", 512, 512, 65472, 1900},
};

TEST(RealMaps, EveryMovingAiMapAndScenarioReads) {
  const auto maps = test::maps_dir();
  if (!maps) GTEST_SKIP() << "needs ../shared/maps";
  for (const RealMap& m : kRealMaps) {
    SCOPED_TRACE(m.path);
    const fs::path map_file = *maps / "movingai" / (std::string(m.path) + ".map");
    const Grid grid = read_grid(map_file);
    EXPECT_EQ(grid.width(), m.width);
    EXPECT_EQ(grid.height(), m.height);
    EXPECT_EQ(grid.blocked_count(), m.blocked);

    const auto problems = read_movingai_scen(fs::path(map_file) += ".scen");
    EXPECT_EQ(problems.size(), m.scenarios);
    ASSERT_GT(problems.size(), 0U);
    for (const ScenarioProblem& p : problems) {
      EXPECT_EQ(p.map, map_file.filename().string());
      EXPECT_EQ(p.map_width, m.width);
      EXPECT_EQ(p.map_height, m.height);
      EXPECT_TRUE(grid.is_free(p.start)) << p.start.x << "," << p.start.y;
      EXPECT_TRUE(grid.is_free(p.goal)) << p.goal.x << "," << p.goal.y;
      EXPECT_GE(p.optimal_length, 0.0);
    }
  }
}

TEST(RealMaps, FormatRoundTripsARealMap) {
  const auto maps = test::maps_dir();
  if (!maps) GTEST_SKIP() << "needs ../shared/maps";
  const Grid grid = read_movingai_map(*maps / "movingai/dao/arena2.map");
  EXPECT_EQ(parse_movingai_map(format_movingai_map(grid)), grid);
}

TEST(RealMaps, DepotReadsWithTrinaryThresholds) {
  const auto maps = test::maps_dir();
  if (!maps) GTEST_SKIP() << "needs ../shared/maps";
  const RosMap map = read_ros_map(*maps / "ros/depot.yaml");
  EXPECT_EQ(map.metadata.image, *maps / "ros/depot.pgm");
  EXPECT_EQ(map.metadata.resolution, 0.05);
  EXPECT_EQ(map.metadata.origin_x, 0.0);
  EXPECT_EQ(map.metadata.origin_y, 0.0);
  EXPECT_EQ(map.metadata.origin_yaw, 0.0);
  EXPECT_FALSE(map.metadata.negate);
  EXPECT_EQ(map.metadata.occupied_thresh, 0.65);
  EXPECT_EQ(map.metadata.free_thresh, 0.25);
  EXPECT_EQ(map.metadata.mode, "trinary");
  EXPECT_EQ(map.grid.width(), 604);
  EXPECT_EQ(map.grid.height(), 307);
  ASSERT_EQ(map.occupancy.size(), 604U * 307U);
  // Counted independently from the PGM. With free_thresh 0.25 the grey 205 pixels (p = 0.196)
  // are free, so depot has no unknown cells.
  EXPECT_EQ(std::count(map.occupancy.begin(), map.occupancy.end(), 100), 5947);
  EXPECT_EQ(std::count(map.occupancy.begin(), map.occupancy.end(), 0), 179481);
  EXPECT_EQ(std::count(map.occupancy.begin(), map.occupancy.end(), -1), 0);
  EXPECT_EQ(map.grid.blocked_count(), 5947U);
  EXPECT_EQ(read_grid(*maps / "ros/depot.yaml"), map.grid);
  EXPECT_EQ(read_ros_occupancy(*maps / "ros/depot.yaml").values, map.occupancy);
}

TEST(RealMaps, WarehouseReadsWithTrinaryThresholds) {
  const auto maps = test::maps_dir();
  if (!maps) GTEST_SKIP() << "needs ../shared/maps";
  const RosMap map = read_ros_map(*maps / "ros/warehouse.yaml");
  EXPECT_EQ(map.metadata.resolution, 0.03);
  EXPECT_EQ(map.metadata.origin_x, -15.1);
  EXPECT_EQ(map.metadata.origin_y, -25.0);
  EXPECT_EQ(map.metadata.free_thresh, 0.1);
  EXPECT_EQ(map.grid.width(), 1006);
  EXPECT_EQ(map.grid.height(), 1674);
  EXPECT_EQ(std::count(map.occupancy.begin(), map.occupancy.end(), 100), 30951);
  EXPECT_EQ(std::count(map.occupancy.begin(), map.occupancy.end(), 0), 1422292);
  EXPECT_EQ(std::count(map.occupancy.begin(), map.occupancy.end(), -1), 230801);
  EXPECT_EQ(map.grid.blocked_count(), 30951U + 230801U);
  const RosMap unknown_free = read_ros_map(*maps / "ros/warehouse.yaml", {65, false});
  EXPECT_EQ(unknown_free.grid.blocked_count(), 30951U);
}

// ---- ROS map_server in a temporary folder
// ----------------------------------------------------------

std::string pgm(int width, int height, const std::vector<std::uint8_t>& pixels, int maxval = 255) {
  std::string out = "P5\n# written by map_io_test\n" + std::to_string(width) + " " +
                    std::to_string(height) + "\n# maxval next\n" + std::to_string(maxval) + "\n";
  out.append(pixels.begin(), pixels.end());
  return out;
}

std::string ros_yaml(const std::string& image, int negate, const std::string& mode = "trinary") {
  return "image: " + image + "\nmode: " + mode +
         "\nresolution: 0.05\norigin: [1.5, -2.0, 0.25]\nnegate: " + std::to_string(negate) +
         "\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
}

// Pixel values around both thresholds; p = (255 − v)/255.
//   0 → 1.000 occ   255 → 0.000 free   205 → 0.196078 unknown   206 → 0.192 free
//  89 → 0.651 occ    90 → 0.647 unknown  50 → 0.804 occ          49 → 0.808 occ
const std::vector<std::uint8_t> kPixels = {0, 255, 205, 206, 89, 90, 50, 49};

TEST(RosMap, TrinaryThresholdsAreExact) {
  TempDir dir;
  dir.write("tiny.pgm", pgm(4, 2, kPixels));
  const fs::path yaml = dir.write("tiny.yaml", ros_yaml("tiny.pgm", 0));
  const RosMap map = read_ros_map(yaml);
  EXPECT_EQ(map.metadata.image, dir.path() / "tiny.pgm");
  EXPECT_EQ(map.metadata.origin_x, 1.5);
  EXPECT_EQ(map.metadata.origin_y, -2.0);
  EXPECT_EQ(map.metadata.origin_yaw, 0.25);
  EXPECT_EQ(map.metadata.free_thresh, 0.196);
  EXPECT_THAT(map.occupancy, ::testing::ElementsAre(100, 0, -1, 0, 100, -1, 100, 100));
  // Row 0 is the image's top row; unknown is blocked by default.
  EXPECT_THAT(picture(map.grid), ::testing::ElementsAre("@.@.", "@@@@"));
  const RosMap unknown_free = read_ros_map(yaml, {65, false});
  EXPECT_THAT(picture(unknown_free.grid), ::testing::ElementsAre("@...", "@.@@"));
}

TEST(RosMap, NegateInvertsTheShade) {
  TempDir dir;
  dir.write("tiny.pgm", pgm(4, 2, kPixels));
  // With negate p = v/255: 0 → 0 free, 255 → 1 occ, 205 → 0.804 occ, 206 → 0.808 occ,
  // 89 → 0.349 unknown, 90 → 0.353 unknown, 50 → 0.196078 unknown, 49 → 0.192 free.
  const RosMap map = read_ros_map(dir.write("neg.yaml", ros_yaml("tiny.pgm", 1)));
  EXPECT_TRUE(map.metadata.negate);
  EXPECT_THAT(map.occupancy, ::testing::ElementsAre(0, 100, 100, 100, -1, -1, -1, 0));
  const RosMap yaml_bool =
      read_ros_map(dir.write("bool.yaml",
                             "image: tiny.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: true\n"
                             "occupied_thresh: 0.65\nfree_thresh: 0.196\n"));
  EXPECT_EQ(yaml_bool.occupancy, map.occupancy);
}

TEST(RosMap, SmallMaxvalScalesToTheFullRange) {
  TempDir dir;
  // maxval 15: p = (15 − v)/15, so 15 → free, 0 → occupied, 8 → 0.467 unknown.
  dir.write("m15.pgm", pgm(3, 1, {15, 0, 8}, 15));
  const RosMap map = read_ros_map(dir.write("m15.yaml", ros_yaml("m15.pgm", 0)));
  EXPECT_THAT(map.occupancy, ::testing::ElementsAre(0, 100, -1));
}

TEST(RosMap, AbsoluteImagePathAndModeDefault) {
  TempDir dir;
  const fs::path image = dir.write("abs.pgm", pgm(2, 1, {255, 0}));
  const fs::path sub = dir.path() / "sub";
  fs::create_directories(sub);
  const RosMap map = read_ros_map(dir.write(
      "sub/abs.yaml", "image: " + image.string() +
                          "\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
                          "free_thresh: 0.196\n"));
  EXPECT_EQ(map.metadata.image, image);
  EXPECT_EQ(map.metadata.mode, "trinary");
  EXPECT_THAT(map.occupancy, ::testing::ElementsAre(0, 100));
}

// ---- The scale and raw modes: values worked by hand from map_server's rules (map_io.hpp)

std::string yaml_with(const std::string& image, const std::string& mode, int negate,
                      const std::string& occupied, const std::string& free) {
  return "image: " + image + "\nmode: " + mode +
         "\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: " + std::to_string(negate) +
         "\noccupied_thresh: " + occupied + "\nfree_thresh: " + free + "\n";
}

// maxval 4 and thresholds 0.25 / 0.75: every p = (4 − v)/4 is exact in binary, so p lands on
// each threshold exactly. On occupied_thresh a pixel is not occupied (p > thresh is), and scale
// mode gives it ratio 1 → 100; on free_thresh it is not free, ratio 0 → 0; trinary gives −1.
TEST(RosMapModes, ThresholdsAtTheirEdgesInTrinaryAndScale) {
  TempDir dir;
  dir.write("edge.pgm", pgm(5, 1, {0, 1, 2, 3, 4}, 4));
  // negate 0: p = 1, 0.75, 0.5, 0.25, 0.
  EXPECT_THAT(
      read_ros_occupancy(dir.write("t.yaml", yaml_with("edge.pgm", "trinary", 0, "0.75", "0.25")))
          .values,
      ::testing::ElementsAre(100, -1, -1, -1, 0));
  EXPECT_THAT(
      read_ros_occupancy(dir.write("s.yaml", yaml_with("edge.pgm", "scale", 0, "0.75", "0.25")))
          .values,
      ::testing::ElementsAre(100, 100, 50, 0, 0));
  // negate 1: p = v/4 = 0, 0.25, 0.5, 0.75, 1.
  EXPECT_THAT(
      read_ros_occupancy(dir.write("tn.yaml", yaml_with("edge.pgm", "trinary", 1, "0.75", "0.25")))
          .values,
      ::testing::ElementsAre(0, -1, -1, -1, 100));
  EXPECT_THAT(
      read_ros_occupancy(dir.write("sn.yaml", yaml_with("edge.pgm", "scale", 1, "0.75", "0.25")))
          .values,
      ::testing::ElementsAre(0, 0, 50, 100, 100));
}

// maxval 255, thresholds 0.65 / 0.196, p = (255 − v)/255 and ratio = (p − 0.196)/0.454:
//   0 → p 1 occupied: 100           255 → p 0 free: 0
//   205 → p 0.196078, ratio 0.00017: rint(0.017) = 0      206 → p 0.19216 free: 0
//   89 → p 0.65098 occupied: 100    90 → p 0.647059, ratio 0.99352: rint(99.35) = 99
//   128 → p 0.498039, ratio 0.66528: rint(66.53) = 67 (99 · ratio truncated, ROS 1's, is 65)
//   200 → p 0.215686, ratio 0.04336: rint(4.34) = 4
// With negate p = v/255: 0 → 0; 255, 205, 206, 200 → occupied 100; 89 → p 0.34902, ratio
// 0.33705: 34; 90 → p 0.352941, ratio 0.34569: 35; 128 → p 0.501961, ratio 0.67392: 67.
TEST(RosMapModes, ScaleModeMapsTheBandOntoZeroToHundred) {
  TempDir dir;
  dir.write("band.pgm", pgm(4, 2, {0, 255, 205, 206, 89, 90, 128, 200}));
  const RosOccupancy plain =
      read_ros_occupancy(dir.write("s.yaml", yaml_with("band.pgm", "scale", 0, "0.65", "0.196")));
  EXPECT_EQ(plain.metadata.mode, "scale");
  EXPECT_EQ(plain.width, 4);
  EXPECT_EQ(plain.height, 2);
  // Row 0 is the image's top row.
  EXPECT_THAT(plain.values, ::testing::ElementsAre(100, 0, 0, 0, 100, 99, 67, 4));
  const RosOccupancy negated =
      read_ros_occupancy(dir.write("n.yaml", yaml_with("band.pgm", "scale", 1, "0.65", "0.196")));
  EXPECT_THAT(negated.values, ::testing::ElementsAre(0, 100, 100, 100, 34, 35, 67, 100));
}

// Rounding reaches both ends inside the band: thresholds 0.25 / 0.75, ratio = (p − 0.25)/0.5:
//   64 → p 0.749020 (below 0.75), ratio 0.99804: rint(99.80) = 100;  65 → p 0.745098: 99
//   191 → p 0.250980 (above 0.25), ratio 0.00196: rint(0.196) = 0;  190 → p 0.254902: 1
TEST(RosMapModes, ScaleModeRoundsToHundredJustBelowTheOccupiedThreshold) {
  TempDir dir;
  dir.write("ends.pgm", pgm(4, 1, {64, 65, 191, 190}));
  EXPECT_THAT(
      read_ros_occupancy(dir.write("s.yaml", yaml_with("ends.pgm", "scale", 0, "0.75", "0.25")))
          .values,
      ::testing::ElementsAre(100, 99, 0, 1));
  // The same pixels in trinary mode are all unknown.
  EXPECT_THAT(
      read_ros_occupancy(dir.write("t.yaml", yaml_with("ends.pgm", "trinary", 0, "0.75", "0.25")))
          .values,
      ::testing::ElementsAre(-1, -1, -1, -1));
}

// Raw mode: the pixel is the value when it is 0..100, else unknown; negate and the thresholds
// change nothing. With maxval 4 the pixel is first scaled to 8 bits: round(255 · v/4) = 0, 64,
// 128 (−1), 191 (−1), 255 (−1).
TEST(RosMapModes, RawModeIsThePixelItself) {
  TempDir dir;
  dir.write("raw.pgm", pgm(8, 1, {0, 1, 50, 99, 100, 101, 254, 255}));
  const std::vector<std::int8_t> expected = {0, 1, 50, 99, 100, -1, -1, -1};
  EXPECT_EQ(read_ros_occupancy(dir.write("r.yaml", yaml_with("raw.pgm", "raw", 0, "0.65", "0.196")))
                .values,
            expected);
  EXPECT_EQ(
      read_ros_occupancy(dir.write("rn.yaml", yaml_with("raw.pgm", "raw", 1, "0.9", "0.1"))).values,
      expected);
  dir.write("raw4.pgm", pgm(5, 1, {0, 1, 2, 3, 4}, 4));
  EXPECT_THAT(
      read_ros_occupancy(dir.write("r4.yaml", yaml_with("raw4.pgm", "raw", 0, "0.65", "0.196")))
          .values,
      ::testing::ElementsAre(0, 64, -1, -1, -1));
}

// The grid of a scale or raw map follows its values under the options, as any occupancy: with
// the default threshold 65 the values 67 and 99 block; with 100 only map_server's obstacles do.
TEST(RosMapModes, TheGridFollowsTheValuesUnderTheOptions) {
  TempDir dir;
  dir.write("band.pgm", pgm(4, 2, {0, 255, 205, 206, 89, 90, 128, 200}));
  const fs::path yaml = dir.write("s.yaml", yaml_with("band.pgm", "scale", 0, "0.65", "0.196"));
  const RosMap map = read_ros_map(yaml);
  EXPECT_EQ(map.occupancy, read_ros_occupancy(yaml).values);
  EXPECT_THAT(picture(map.grid), ::testing::ElementsAre("@...", "@@@."));
  EXPECT_THAT(picture(read_ros_map(yaml, {100, true}).grid),
              ::testing::ElementsAre("@...", "@..."));
  EXPECT_EQ(read_grid(yaml, {100, true}), read_ros_map(yaml, {100, true}).grid);
  // Raw: -1 follows unknown_is_blocked.
  dir.write("raw.pgm", pgm(4, 1, {0, 100, 101, 99}));
  const fs::path raw = dir.write("r.yaml", yaml_with("raw.pgm", "raw", 0, "0.65", "0.196"));
  EXPECT_THAT(picture(read_ros_map(raw, {100, true}).grid), ::testing::ElementsAre(".@@."));
  EXPECT_THAT(picture(read_ros_map(raw, {100, false}).grid), ::testing::ElementsAre(".@.."));
}

// The three entry points agree, and the values keep the metadata they were read with.
TEST(RosMapModes, ReadFromYamlMetadataOrBytesAlike) {
  TempDir dir;
  const std::string image = pgm(3, 2, {0, 128, 255, 90, 205, 64});
  dir.write("m.pgm", image);
  const fs::path yaml = dir.write("m.yaml", yaml_with("m.pgm", "scale", 0, "0.65", "0.196"));
  const RosOccupancy from_yaml = read_ros_occupancy(yaml);
  const RosOccupancy from_metadata = read_ros_occupancy(from_yaml.metadata);
  const RosOccupancy from_bytes = parse_ros_occupancy(from_yaml.metadata, image);
  EXPECT_EQ(from_yaml.metadata.image, dir.path() / "m.pgm");
  EXPECT_EQ(from_metadata.values, from_yaml.values);
  EXPECT_EQ(from_bytes.values, from_yaml.values);
  EXPECT_EQ(from_bytes.width, 3);
  EXPECT_EQ(from_bytes.height, 2);
  EXPECT_THAT([&] { read_ros_occupancy(dir.write("none.yaml", ros_yaml("nowhere.pgm", 0))); },
              ThrowsMessage<MapFormatError>(HasSubstr("nowhere.pgm' not found")));
  // Metadata built by hand is held to the YAML's rules: no division by an empty scale band, no
  // unknown mode read as trinary.
  RosMapMetadata bad = from_yaml.metadata;
  bad.free_thresh = bad.occupied_thresh;
  EXPECT_THAT([&] { parse_ros_occupancy(bad, image); },
              ThrowsMessage<MapFormatError>(HasSubstr("free < occupied in scale mode")));
  bad = from_yaml.metadata;
  bad.mode = "Scale";
  EXPECT_THAT([&] { parse_ros_occupancy(bad, image); },
              ThrowsMessage<MapFormatError>(HasSubstr("unknown mode")));
}

void expect_ros_error(const TempDir& dir, const std::string& yaml, const std::string& fact) {
  SCOPED_TRACE(yaml);
  const fs::path file = dir.write("case.yaml", yaml);
  EXPECT_THAT([&] { read_ros_map(file); }, ThrowsMessage<MapFormatError>(HasSubstr(fact)));
}

TEST(RosMap, RejectsMissingKeys) {
  TempDir dir;
  dir.write("tiny.pgm", pgm(4, 2, kPixels));
  const std::string full = ros_yaml("tiny.pgm", 0);
  for (const std::string key :
       {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"}) {
    std::string yaml;
    std::size_t pos = 0;
    while (pos < full.size()) {  // drop the key's line
      const std::size_t end = full.find('\n', pos);
      const std::string line = full.substr(pos, end - pos + 1);
      if (line.rfind(key + ":", 0) != 0) yaml += line;
      pos = end + 1;
    }
    expect_ros_error(dir, yaml, "case.yaml: missing required key '" + key + "'");
  }
}

TEST(RosMap, RejectsBadValuesAndModes) {
  TempDir dir;
  dir.write("tiny.pgm", pgm(4, 2, kPixels));
  expect_ros_error(dir,
                   "image: tiny.pgm\nmode: scale\nresolution: 1\norigin: [0,0,0]\nnegate: 0\n"
                   "occupied_thresh: 0.5\nfree_thresh: 0.5\n",
                   "case.yaml:7: 'free_thresh' must be below 'occupied_thresh' in scale mode");
  expect_ros_error(dir, ros_yaml("tiny.pgm", 0, "fancy"), "unknown mode 'fancy'");
  expect_ros_error(dir, ros_yaml("tiny.pgm", 2), "case.yaml:5: 'negate' must be 0 or 1");
  expect_ros_error(dir, "image: tiny.pgm\nresolution: fine\n",
                   "case.yaml:2: 'resolution' is not a number");
  expect_ros_error(dir,
                   "image: tiny.pgm\nresolution: -1\norigin: [0,0,0]\nnegate: 0\n"
                   "occupied_thresh: 0.65\nfree_thresh: 0.2\n",
                   "'resolution' must be positive");
  expect_ros_error(dir,
                   "image: tiny.pgm\nresolution: 1\norigin: [0,0]\nnegate: 0\n"
                   "occupied_thresh: 0.65\nfree_thresh: 0.2\n",
                   "case.yaml:3: 'origin' must be a list [x, y, yaw]");
  expect_ros_error(dir,
                   "image: tiny.pgm\nresolution: 1\norigin: [0,0,0]\nnegate: 0\n"
                   "occupied_thresh: 1.5\nfree_thresh: 0.2\n",
                   "'occupied_thresh' must be within 0..1");
  expect_ros_error(dir,
                   "image: tiny.pgm\nresolution: 1\norigin: [0,0,0]\nnegate: 0\n"
                   "occupied_thresh: 0.5\nfree_thresh: 0.6\n",
                   "'free_thresh' is greater than 'occupied_thresh'");
  expect_ros_error(dir, "image: [unclosed\n", "case.yaml:");
  expect_ros_error(dir, "- just\n- a list\n", "expected a YAML mapping");
  expect_ros_error(dir, ros_yaml("nowhere.pgm", 0), "case.yaml: image '");
  expect_ros_error(dir, ros_yaml("nowhere.pgm", 0), "nowhere.pgm' not found");
}

TEST(RosMap, MissingYamlFileNamesIt) {
  TempDir dir;
  EXPECT_THAT([&] { read_ros_map(dir.path() / "none.yaml"); },
              ThrowsMessage<MapFormatError>(HasSubstr("none.yaml: cannot open file")));
}

void expect_pgm_error(const TempDir& dir, const std::string& image_bytes, const std::string& fact) {
  SCOPED_TRACE(fact);
  dir.write("bad.pgm", image_bytes);
  const fs::path yaml = dir.write("bad.yaml", ros_yaml("bad.pgm", 0));
  EXPECT_THAT([&] { read_ros_map(yaml); }, ThrowsMessage<MapFormatError>(HasSubstr(fact)));
}

TEST(RosMap, RejectsBadPgmImages) {
  TempDir dir;
  std::string truncated = pgm(4, 2, kPixels);
  truncated.pop_back();
  expect_pgm_error(dir, truncated,
                   "bad.pgm: truncated PGM: expected 8 pixel bytes for 4x2, found 7");
  expect_pgm_error(dir, "P5\n4 2\n255", "truncated PGM: no pixel data");
  expect_pgm_error(dir, "P5\n4 ", "truncated PGM header: missing the height");
  expect_pgm_error(dir, "P5\n4 2\n", "truncated PGM header: missing the maxval");
  expect_pgm_error(dir, "P2\n2 1\n255\n0 255\n", "bad.pgm: ASCII PGM (P2) is not supported");
  expect_pgm_error(dir, "P6\n1 1\n255\nabc", "unsupported image type 'P6'");
  expect_pgm_error(dir, "\x89PNG\r\n", "not a PGM image");
  expect_pgm_error(dir, pgm(2, 1, {0, 0, 0, 0}, 65535),
                   "16-bit PGM (maxval 65535) is not supported");
  expect_pgm_error(dir, pgm(2, 1, {0, 0}, 0), "bad PGM maxval 0");
  expect_pgm_error(dir, pgm(0, 1, {}), "image size 0x1 is outside 1..32768");
  // A huge declared size is checked against the bytes present, not allocated.
  expect_pgm_error(dir, pgm(32768, 32768, {0, 1, 2}), "expected 1073741824 pixel bytes");
  expect_pgm_error(dir, pgm(40000, 1, {0}), "image size 40000x1 is outside");
  expect_pgm_error(dir, "P5\n4 x2\n255\n", "bad PGM header: expected the height, found 'x'");
  expect_pgm_error(dir, pgm(2, 1, {10, 200}, 100), "pixel 1 has value 200 above maxval 100");
}

// ---- Occupancy values --------------------------------------------------------------------------

TEST(Occupancy, DefaultThresholdIs65AndUnknownIsBlocked) {
  const std::vector<std::int8_t> values = {0, 64, 65, 100, -1, 30};
  const Grid grid = grid_from_occupancy(values, 3, 2);
  EXPECT_THAT(picture(grid), ::testing::ElementsAre("..@", "@@."));
}

TEST(Occupancy, UnknownFreeAndCustomThreshold) {
  const std::vector<std::int8_t> values = {0, 64, 65, 100, -1, 30};
  EXPECT_THAT(picture(grid_from_occupancy(values, 3, 2, {65, false})),
              ::testing::ElementsAre("..@", "@.."));
  EXPECT_THAT(picture(grid_from_occupancy(values, 3, 2, {30, true})),
              ::testing::ElementsAre(".@@", "@@@"));
  EXPECT_THAT(picture(grid_from_occupancy(values, 6, 1, {101, false})),
              ::testing::ElementsAre("......"));
}

TEST(Occupancy, RejectsBadSizesAndValues) {
  const std::vector<std::int8_t> six = {0, 0, 0, 0, 0, 0};
  EXPECT_THAT([&] { grid_from_occupancy(six, 2, 2); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("needs 4 values, got 6")));
  EXPECT_THAT([&] { grid_from_occupancy(six, 0, 6); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("outside 1..32768")));
  EXPECT_THROW(grid_from_occupancy(six, 6, Grid::kMaxSide + 1), std::invalid_argument);
  const std::vector<std::int8_t> high = {0, 101};
  EXPECT_THAT([&] { grid_from_occupancy(high, 2, 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("value 101 at index 1")));
  const std::vector<std::int8_t> low = {-2, 0};
  EXPECT_THAT([&] { grid_from_occupancy(low, 1, 2); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("value -2 at index 0")));
}

}  // namespace
}  // namespace rstar::core
