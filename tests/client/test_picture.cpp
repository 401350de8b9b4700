// What `plan --png` draws for a robot (issue 16), checked on the decoded PNG: the footprint band
// where a brute-force distance check puts it, the inflation cost shaded monotonically with the
// distance to the nearest obstacle, the smoothed path over the raw one, and rings on the cells
// asked for. Without DDS: the layers are built from a request as it would go out
// (cli/plan_picture.hpp); tests/client_dds checks the same against a server's reply.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cli/plan_picture.hpp"
#include "common/picture.hpp"
#include "common/robot_options.hpp"
#include "png_pixels.hpp"
#include "rstar/core/map_frame.hpp"
#include "temp_dir.hpp"

namespace rstar::cli {
namespace {

using test::Pixel;
using test::PngPixels;

Pixel pixel(Rgb c) {
  return {c.r, c.g, c.b};
}

/// The image-order grid the tests draw: obstacles in the middle, on an edge and in a corner.
core::Grid lab_grid() {
  core::Grid grid(24, 16);
  for (std::int32_t x = 5; x <= 6; ++x)
    for (std::int32_t y = 4; y <= 5; ++y)
      grid.set_blocked({x, y}, true);
  grid.set_blocked({16, 10}, true);
  grid.set_blocked({23, 0}, true);
  grid.set_blocked({0, 15}, true);
  return grid;
}

/// The brute-force squared distance (cells², centre to centre) from c to the nearest blocked
/// cell; max() without one.
std::int64_t nearest_obstacle_squared(const core::Grid& grid, core::Cell c) {
  std::int64_t best = std::numeric_limits<std::int64_t>::max();
  for (std::int32_t y = 0; y < grid.height(); ++y) {
    for (std::int32_t x = 0; x < grid.width(); ++x) {
      if (!grid.is_blocked({x, y})) continue;
      const std::int64_t dx = x - c.x;
      const std::int64_t dy = y - c.y;
      best = std::min(best, dx * dx + dy * dy);
    }
  }
  return best;
}

/// A request for `grid` as plan sends it for a ROS map with robot options: rows flipped into
/// OccupancyGrid order, with the resolution; start and goal given as cells (image order here).
client::Request ros_request(const core::Grid& grid, double resolution, core::Cell start,
                            core::Cell goal, const client::RobotOptions& robot) {
  core::RosMapMetadata metadata;
  metadata.resolution = resolution;
  metadata.origin_x = -1.25;
  metadata.origin_y = 0.5;
  client::Request request;
  request.grid = ros_grid_for_wire(grid, metadata);
  request.query.start = flip_row(start, grid.height());
  request.query.goal = flip_row(goal, grid.height());
  request.robot = robot;
  return request;
}

/// Draws and writes the picture, and reads the PNG back.
PngPixels drawn(const core::Grid& grid, core::Cell start, core::Cell goal,
                const core::PlanResult& result, const RobotLayers& layers,
                const test::TempDir& dir) {
  const std::string file = (dir.path() / "picture.png").string();
  draw_plan(grid, start, goal, result, &layers).write_png(file);
  return PngPixels(file);
}

/// The pixel at the centre of a cell.
Pixel centre_of(const PngPixels& png, const core::Grid& grid, core::Cell c) {
  const PictureLayout layout = picture_layout(grid);
  return png.at(layout.margin + c.x * layout.scale + layout.scale / 2,
                layout.margin + c.y * layout.scale + layout.scale / 2);
}

// 0.115 m at 0.05 m per cell is a radius of 2.3 cells: squared distances up to 5 are in the band,
// 8 and beyond are not (no squared distance lies near 2.3² = 5.29, so the wire's float resolution
// cannot move a cell across the edge).
TEST(RobotPicture, TheBandHasItsColourExactlyWhereABruteForceDistanceCheckPutsIt) {
  const core::Grid grid = lab_grid();
  const core::Cell start{1, 1};
  const core::Cell goal{22, 14};
  client::RobotOptions robot;
  robot.robot_radius = 0.115;
  const RobotPicture picture =
      robot_picture(ros_request(grid, 0.05, start, goal, robot), {}, {}, true);
  EXPECT_TRUE(picture.raw_path_problem.empty());
  ASSERT_TRUE(picture.layers.inflated.has_value());
  EXPECT_TRUE(picture.layers.costs.empty());  // no inflation asked for
  EXPECT_EQ(picture.layers.start_asked, start);
  EXPECT_EQ(picture.layers.goal_asked, goal);

  const test::TempDir dir;
  const PngPixels png = drawn(grid, start, goal, core::PlanResult{}, picture.layers, dir);
  std::size_t band = 0;
  for (std::int32_t y = 0; y < grid.height(); ++y) {
    for (std::int32_t x = 0; x < grid.width(); ++x) {
      const core::Cell c{x, y};
      if (c == start || c == goal) continue;  // under the markers
      SCOPED_TRACE("cell " + std::to_string(x) + "," + std::to_string(y));
      const std::int64_t d2 = nearest_obstacle_squared(grid, c);
      const Pixel p = centre_of(png, grid, c);
      if (d2 == 0) {
        EXPECT_EQ(p, pixel(kBlockedColour));
      } else if (static_cast<double>(d2) <= 2.3 * 2.3) {
        EXPECT_EQ(p, pixel(kBandColour));
        ++band;
      } else {
        EXPECT_EQ(p, pixel(kFreeColour));
      }
    }
  }
  // The 2×2 block's band alone: 4·4 cells beside it within 2 + its 4 corners' (1,1), (1,2),
  // (2,1) neighbours = 16 + 12; the rest is elsewhere. Only that there is a band is asserted.
  EXPECT_GT(band, 28u);
}

// With an inflation of 0.29 m (5.8 cells) and Nav2's scaling 10 per metre (0.5 per cell) beyond
// the 2.3-cell band, every open cell's colour is a shade that never gets lighter as the cell
// gets nearer an obstacle, is never the band's, is white beyond 5.8 cells and not white within.
TEST(RobotPicture, TheInflationCostIsAShadeThatDeepensMonotonicallyTowardsObstacles) {
  const core::Grid grid = lab_grid();
  const core::Cell start{1, 1};
  const core::Cell goal{22, 14};
  client::RobotOptions robot;
  robot.robot_radius = 0.115;
  robot.inflation_radius = 0.29;
  robot.cost_scaling_factor = 10;
  const RobotPicture picture =
      robot_picture(ros_request(grid, 0.05, start, goal, robot), {}, {}, true);
  ASSERT_FALSE(picture.layers.costs.empty());
  const test::TempDir dir;
  const PngPixels png = drawn(grid, start, goal, core::PlanResult{}, picture.layers, dir);

  struct Seen {
    std::int64_t d2;
    Pixel p;
  };
  std::vector<Seen> open;
  for (std::int32_t y = 0; y < grid.height(); ++y) {
    for (std::int32_t x = 0; x < grid.width(); ++x) {
      const core::Cell c{x, y};
      if (c == start || c == goal) continue;
      const std::int64_t d2 = nearest_obstacle_squared(grid, c);
      const Pixel p = centre_of(png, grid, c);
      SCOPED_TRACE("cell " + std::to_string(x) + "," + std::to_string(y));
      if (d2 == 0) {
        EXPECT_EQ(p, pixel(kBlockedColour));
      } else if (static_cast<double>(d2) <= 2.3 * 2.3) {
        EXPECT_EQ(p, pixel(kBandColour));
      } else {
        EXPECT_NE(p, pixel(kBandColour));
        if (static_cast<double>(d2) > 5.8 * 5.8) {
          EXPECT_EQ(p, pixel(kFreeColour));
        } else {
          EXPECT_NE(p, pixel(kFreeColour));  // 252·e^(−0.5·3.5) ≈ 44 at the far edge
        }
        open.push_back({d2, p});
      }
    }
  }
  std::sort(open.begin(), open.end(), [](const Seen& a, const Seen& b) { return a.d2 < b.d2; });
  ASSERT_GT(open.size(), 100u);
  std::size_t shades = 1;
  for (std::size_t i = 1; i < open.size(); ++i) {
    const Seen& nearer = open[i - 1];
    const Seen& farther = open[i];
    SCOPED_TRACE("squared distances " + std::to_string(nearer.d2) + " and " +
                 std::to_string(farther.d2));
    if (nearer.d2 == farther.d2) {
      EXPECT_EQ(nearer.p, farther.p);
      continue;
    }
    // The band's colour is darker than white in every channel: farther is lighter or the same.
    EXPECT_LE(nearer.p.r, farther.p.r);
    EXPECT_LE(nearer.p.g, farther.p.g);
    EXPECT_LE(nearer.p.b, farther.p.b);
    if (!(nearer.p == farther.p)) ++shades;
  }
  EXPECT_GE(shades, 5u);  // a gradient, not one tint
}

// The smoothed path is drawn over the raw one in another colour, and a cell asked for that is not
// the start (goal) drawn gets a ring of the start's (goal's) colour, hollow.
TEST(RobotPicture, TheSmoothedPathIsDrawnOverTheRawOneAndTheCellsAskedForAreRinged) {
  const core::Grid grid(12, 8);
  // Raw: right along row 1, then down column 9; smoothed: the diagonal and down (hand-made).
  RobotLayers layers;
  for (std::int32_t x = 1; x <= 9; ++x)
    layers.raw_path.push_back({x, 1});
  for (std::int32_t y = 2; y <= 6; ++y)
    layers.raw_path.push_back({9, y});
  core::PlanResult result;
  result.status = core::Status::ok;
  for (std::int32_t i = 0; i <= 5; ++i)
    result.path.push_back({1 + i, 1 + i});
  for (std::int32_t x = 7; x <= 9; ++x)
    result.path.push_back({x, 6});
  const core::Cell start{1, 1};
  const core::Cell goal{9, 6};
  layers.start_asked = core::Cell{0, 0};
  layers.goal_asked = core::Cell{11, 7};
  const test::TempDir dir;
  const PngPixels png = drawn(grid, start, goal, result, layers, dir);

  auto on = [](const std::vector<core::Cell>& path, core::Cell c) {
    return std::find(path.begin(), path.end(), c) != path.end();
  };
  std::size_t raw_only = 0;
  for (std::int32_t y = 0; y < grid.height(); ++y) {
    for (std::int32_t x = 0; x < grid.width(); ++x) {
      const core::Cell c{x, y};
      if (c == start || c == goal || c == *layers.start_asked || c == *layers.goal_asked) continue;
      SCOPED_TRACE("cell " + std::to_string(x) + "," + std::to_string(y));
      const Pixel p = centre_of(png, grid, c);
      if (on(result.path, c)) {
        EXPECT_EQ(p, pixel(kPathColour));
      } else if (on(layers.raw_path, c)) {
        EXPECT_EQ(p, pixel(kRawPathColour));
        ++raw_only;
      } else {
        EXPECT_EQ(p, pixel(kFreeColour));
      }
    }
  }
  EXPECT_EQ(raw_only, 12u);  // (2..9, 1) and (9, 2..5)
  EXPECT_EQ(centre_of(png, grid, start), pixel(kStartColour));
  EXPECT_EQ(centre_of(png, grid, goal), pixel(kGoalColour));

  // A ring: its colour a little inside the marker's radius, the cell's centre not.
  const PictureLayout layout = picture_layout(grid);
  const auto ring_pixel = [&](core::Cell c, int side) {
    const double cx = layout.margin + (c.x + 0.5) * layout.scale;
    const double cy = layout.margin + (c.y + 0.5) * layout.scale;
    return png.at(static_cast<int>(std::floor(cx + side * (layout.marker_radius - 1.5))),
                  static_cast<int>(cy));
  };
  EXPECT_EQ(ring_pixel(*layers.start_asked, -1), pixel(kStartColour));
  EXPECT_EQ(ring_pixel(*layers.goal_asked, +1), pixel(kGoalColour));
  EXPECT_EQ(centre_of(png, grid, *layers.start_asked), pixel(kFreeColour));
  EXPECT_EQ(centre_of(png, grid, *layers.goal_asked), pixel(kFreeColour));
}

// The raw path is drawn only when smoothing it as the server does gives the reply's path: a
// reply path that is not its smoothing (here the raw L itself, which has a shortcut on an open
// grid) leaves it out and says why.
// In costmap mode the shade is the server's layer: the values' own costs (a value between free
// and the threshold costs, 0 and 100 do not), raised to the inflation's where that is higher.
TEST(RobotPicture, InCostmapModeTheShadeIsTheValuesCostsRaisedToTheInflations) {
  client::OccupancyGrid g;
  g.width = 12;
  g.height = 5;
  g.resolution = 0.1f;
  g.data.assign(60, 0);
  g.data[2 * 12 + 9] = 50;   // (9, 2): a cost, far from the obstacle
  g.data[2 * 12 + 1] = 100;  // (1, 2): the obstacle
  client::Request request;
  request.grid = g;
  request.query.start = {0, 0};
  request.query.goal = {11, 4};
  request.robot.costmap = true;
  RobotPicture picture = robot_picture(request, {}, {}, false);
  ASSERT_FALSE(picture.layers.costs.empty());
  EXPECT_GT(picture.layers.costs.at({9, 2}), 0);
  EXPECT_EQ(picture.layers.costs.at({5, 2}), 0);
  const std::uint8_t value_cost = picture.layers.costs.at({9, 2});

  request.robot.inflation_radius = 0.3;  // 3 cells, scaling 1 per cell
  request.robot.cost_scaling_factor = 10;
  picture = robot_picture(request, {}, {}, false);
  EXPECT_EQ(picture.layers.costs.at({9, 2}), value_cost);  // beyond the inflation: the value's
  EXPECT_GT(picture.layers.costs.at({3, 2}), 0);           // within it: the inflation's
  request.robot.costmap = false;
  picture = robot_picture(request, {}, {}, false);
  EXPECT_EQ(picture.layers.costs.at({9, 2}), 0);
}

TEST(RobotPicture, ARawPathThatDoesNotSmoothToTheRepliesPathIsNotDrawn) {
  const core::Grid grid(12, 8);
  std::vector<core::Cell> l_path;  // wire order: the picture flips nothing here
  for (std::int32_t x = 1; x <= 9; ++x)
    l_path.push_back({x, 1});
  for (std::int32_t y = 2; y <= 6; ++y)
    l_path.push_back({9, y});
  client::Request request;
  request.grid = grid;
  request.query.start = l_path.front();
  request.query.goal = l_path.back();
  request.robot.smooth = true;
  const RobotPicture picture = robot_picture(request, l_path, l_path, false);
  EXPECT_TRUE(picture.layers.raw_path.empty());
  EXPECT_NE(picture.raw_path_problem.find("does not smooth to the reply's path"), std::string::npos)
      << picture.raw_path_problem;
  EXPECT_FALSE(picture.layers.inflated.has_value());  // no radius: no band

  // And without a second plan's path there is nothing to draw either, said so.
  const RobotPicture none = robot_picture(request, l_path, {}, false);
  EXPECT_TRUE(none.layers.raw_path.empty());
  EXPECT_FALSE(none.raw_path_problem.empty());
}

// The server reads the wire's float resolution as the decimal it was written from; the picture
// converts metres with that value, so a cell exactly at the inflation radius has its cost (Nav2:
// d ≤ the inflation radius), which with the float widened (0.100000001) it would not.
TEST(RobotPicture, MetresBecomeCellsWithTheResolutionTheServerReads) {
  EXPECT_EQ(core::decimal_resolution(0.05f), 0.05);
  EXPECT_EQ(core::decimal_resolution(0.1f), 0.1);
  EXPECT_EQ(core::decimal_resolution(0.025f), 0.025);
  const float odd = std::nextafter(0.1f, 1.0f);  // needs all 9 digits
  EXPECT_EQ(static_cast<float>(core::decimal_resolution(odd)), odd);
  EXPECT_NE(core::decimal_resolution(odd), 0.1);

  core::Grid grid(16, 3);
  grid.set_blocked({0, 1}, true);
  const core::Cell start{15, 0};
  const core::Cell goal{15, 2};
  client::RobotOptions robot;
  robot.inflation_radius = 0.5;  // 5 cells of 0.1 m
  robot.cost_scaling_factor = 1;
  const RobotPicture picture =
      robot_picture(ros_request(grid, 0.1, start, goal, robot), {}, {}, true);
  const test::TempDir dir;
  const PngPixels png = drawn(grid, start, goal, core::PlanResult{}, picture.layers, dir);
  EXPECT_NE(centre_of(png, grid, {5, 1}), pixel(kFreeColour));  // 5 cells away
  EXPECT_EQ(centre_of(png, grid, {5, 0}), pixel(kFreeColour));  // √26
  EXPECT_EQ(centre_of(png, grid, {6, 1}), pixel(kFreeColour));
  EXPECT_NE(centre_of(png, grid, {1, 1}), pixel(kFreeColour));
}

}  // namespace
}  // namespace rstar::cli
