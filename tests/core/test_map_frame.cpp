// MapFrame against hand-computed cases: every expected number below is worked out in the comment
// beside it, not by the code under test.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "rstar/core/map_frame.hpp"
#include "rstar/core/map_io.hpp"

namespace rstar::core {
namespace {

constexpr double kPi = std::numbers::pi;

void expect_pose(const Pose2D& p, double x, double y, double yaw, double tol = 1e-9) {
  EXPECT_NEAR(p.x, x, tol);
  EXPECT_NEAR(p.y, y, tol);
  EXPECT_NEAR(p.yaw, yaw, tol);
}

void expect_cell(std::optional<Cell> got, Cell want) {
  ASSERT_TRUE(got.has_value()) << "expected (" << want.x << ", " << want.y << ")";
  EXPECT_EQ(got->x, want.x);
  EXPECT_EQ(got->y, want.y);
}

TEST(MapFrame, IdentityOrigin) {
  // 4 × 3 cells of 0.5 m: the grid covers [0, 2) × [0, 1.5).
  const MapFrame f({0, 0, 0}, 0.5, 4, 3);
  expect_cell(f.cell_at(0.3, 0.2), {0, 0});
  expect_cell(f.cell_at(1.9, 1.4), {3, 2});      // 1.9 / 0.5 = 3.8, 1.4 / 0.5 = 2.8
  expect_pose(f.centre({1, 2}), 0.75, 1.25, 0);  // (1.5 · 0.5, 2.5 · 0.5)
  expect_pose(f.centre({0, 0}), 0.25, 0.25, 0);
}

TEST(MapFrame, PointsOnCellBoundariesBelongToTheCellAbove) {
  const MapFrame f({0, 0, 0}, 0.5, 4, 3);
  expect_cell(f.cell_at(0.5, 0.0), {1, 0});  // on the line between columns 0 and 1
  expect_cell(f.cell_at(1.0, 0.5), {2, 1});  // a corner shared by four cells
  expect_cell(f.cell_at(0.0, 0.0), {0, 0});  // the origin itself is inside
  expect_cell(f.cell_at(1.5, 1.0), {3, 2});  // the last cell's lower-left corner
  EXPECT_FALSE(f.cell_at(2.0, 0.1));         // the far edge x = 4 · 0.5 is outside
  EXPECT_FALSE(f.cell_at(0.1, 1.5));         // and y = 3 · 0.5
}

TEST(MapFrame, OutsideOnEverySide) {
  const MapFrame f({0, 0, 0}, 0.5, 4, 3);
  EXPECT_FALSE(f.cell_at(-0.01, 0.7));  // left
  EXPECT_FALSE(f.cell_at(2.01, 0.7));   // right
  EXPECT_FALSE(f.cell_at(1.0, -0.01));  // below
  EXPECT_FALSE(f.cell_at(1.0, 1.51));   // above
  EXPECT_FALSE(f.cell_at(-1, -1));      // diagonal corners
  EXPECT_FALSE(f.cell_at(3, 3));
  EXPECT_FALSE(f.cell_at(std::nan(""), 0.5));
  EXPECT_FALSE(f.cell_at(0.5, INFINITY));
}

TEST(MapFrame, TranslatedOrigin) {
  // Origin (-10, 5), 0.1 m cells, 100 × 50: the grid covers [-10, 0) × [5, 10).
  const MapFrame f({-10, 5, 0}, 0.1, 100, 50);
  expect_cell(f.cell_at(-9.95, 5.05), {0, 0});
  // (-5 + 10) / 0.1 = 50 and (7.5 - 5) / 0.1 = 25, both exactly on boundaries (in binary 5 / 0.1
  // rounds to 49.999…: the snap keeps it in cell 50).
  expect_cell(f.cell_at(-5.0, 7.5), {50, 25});
  expect_cell(f.cell_at(-0.01, 9.99), {99, 49});
  expect_pose(f.centre({3, 4}), -10 + 0.35, 5 + 0.45, 0);
  EXPECT_FALSE(f.cell_at(0.0, 7));
  EXPECT_FALSE(f.cell_at(-10.01, 7));
  EXPECT_FALSE(f.cell_at(-5, 4.99));
  EXPECT_FALSE(f.cell_at(-5, 10.0));
}

TEST(MapFrame, QuarterTurnOrigin) {
  // Origin (2, 1) with yaw π/2, 1 m cells, 3 × 2: the grid's x axis is the map's +y and its y axis
  // the map's −x, so grid point (gx, gy) is map point (2 − gy, 1 + gx).
  const MapFrame f({2, 1, kPi / 2}, 1.0, 3, 2);
  expect_pose(f.centre({0, 0}), 1.5, 1.5, kPi / 2);  // grid (0.5, 0.5)
  expect_pose(f.centre({2, 1}), 0.5, 3.5, kPi / 2);  // grid (2.5, 1.5)
  // Map (1.2, 3.9): gx = 3.9 − 1 = 2.9, gy = 2 − 1.2 = 0.8 → cell (2, 0).
  expect_cell(f.cell_at(1.2, 3.9), {2, 0});
  // Map (0.1, 1.1): gx = 0.1, gy = 1.9 → cell (0, 1).
  expect_cell(f.cell_at(0.1, 1.1), {0, 1});
  // On boundaries: map (1, 2) is grid (1, 1), the corner of four cells → (1, 1).
  expect_cell(f.cell_at(1.0, 2.0), {1, 1});
  // Outside on every side of the grid frame: gy < 0 (map x > 2), gy ≥ 2 (map x ≤ 0),
  // gx < 0 (map y < 1), gx ≥ 3 (map y ≥ 4).
  EXPECT_FALSE(f.cell_at(2.5, 2.0));
  EXPECT_FALSE(f.cell_at(-0.5, 2.0));
  EXPECT_FALSE(f.cell_at(1.0, 0.5));
  EXPECT_FALSE(f.cell_at(1.0, 4.5));
  // Corners in the map frame: grid (0,0) → (2,1), (3,0) → (2,4), (0,2) → (0,1), (3,2) → (0,4).
  const MapExtent e = f.extent();
  EXPECT_NEAR(e.min_x, 0, 1e-12);
  EXPECT_NEAR(e.max_x, 2, 1e-12);
  EXPECT_NEAR(e.min_y, 1, 1e-12);
  EXPECT_NEAR(e.max_y, 4, 1e-12);
}

TEST(MapFrame, RotatedByPointThree) {
  // Origin (1, 2) with yaw 0.3, 0.5 m cells, 10 × 10. cos 0.3 = 0.955336489125606,
  // sin 0.3 = 0.295520206661340; map = origin + (c·gx − s·gy, s·gx + c·gy).
  const MapFrame f({1, 2, 0.3}, 0.5, 10, 10);
  // Cell (3, 1): grid centre (1.75, 0.75);
  // x = 1 + 0.955336489125606·1.75 − 0.295520206661340·0.75 = 1 + 1.671838855969811 − 0.221640155
  //   = 2.450198700973805, y = 2 + 0.517160361657345 + 0.716502366844205 = 3.233662728501550.
  expect_pose(f.centre({3, 1}), 2.450198700973805, 3.233662728501550, 0.3);
  // Grid point (1.6, 0.9) lies in cell (3, 1): x = 1 + 1.528538382600970 − 0.265968185995206
  // = 2.262570196605764, y = 2 + 0.472832330658144 + 0.859802840213045 = 3.332635170871189.
  expect_cell(f.cell_at(2.262570196605764, 3.332635170871189), {3, 1});
  // Grid point (−0.1, 2) is left of the grid: x = 1 − 0.095533648912561 − 0.591040413322680
  // = 0.313425937764759, y = 2 − 0.029552020666134 + 1.910672978251212 = 3.881120957585078.
  EXPECT_FALSE(f.cell_at(0.313425937764759, 3.881120957585078));
  // Grid point (4.9, 4.9) is the last cell (9, 9): x = 1 + 4.681148796715469 − 1.448049012640566
  // = 4.233099784074903, y = 2 + 1.448049012640566 + 4.681148796715469 = 8.129197809356035.
  expect_cell(f.cell_at(4.233099784074903, 8.129197809356035), {9, 9});
  // Grid point (5.05, 2) is past the right edge: x = 1 + 4.824449270084310 − 0.591040413322680
  // = 5.233408856761631, y = 2 + 1.492377043639766 + 1.910672978251212 = 5.403050021890978.
  EXPECT_FALSE(f.cell_at(5.233408856761631, 5.403050021890978));
}

TEST(MapFrame, ImageRowsRunDownFromTheTop) {
  // RowOrder::image: row 0 is the row farthest from the origin. Origin (−1, −2), 0.05 m, 4 × 3.
  const MapFrame f({-1, -2, 0}, 0.05, 4, 3, RowOrder::image);
  // Cell (0, 2) is the bottom row, at the origin: centre (−1 + 0.025, −2 + 0.025).
  expect_pose(f.centre({0, 2}), -0.975, -1.975, 0);
  // Cell (0, 0) is the top row: grid y = (3 − 0 − 0.5) · 0.05 = 0.125.
  expect_pose(f.centre({0, 0}), -0.975, -1.875, 0);
  expect_cell(f.cell_at(-0.99, -1.99), {0, 2});
  expect_cell(f.cell_at(-0.81, -1.86), {3, 0});
}

TEST(MapFrame, RosMapOriginIsTheLowerLeftPixel) {
  // A 4 × 3 image whose only occupied pixel (0 = black) is the bottom-left one. map_server puts the
  // image's bottom row at the YAML's origin, so the map point just inside the origin must be the
  // blocked cell of the grid read_ros_map makes.
  RosMapMetadata meta;
  meta.image = "tiny.pgm";
  meta.resolution = 0.05;
  meta.origin_x = -1;
  meta.origin_y = -2;
  std::string pgm = "P5\n4 3\n255\n";
  std::string pixels(12, static_cast<char>(254));
  pixels[2 * 4 + 0] = 0;  // image row 2 (the bottom), column 0
  pgm += pixels;
  const RosMap map = parse_ros_map(meta, pgm);
  ASSERT_EQ(map.grid.blocked_count(), 1u);
  const MapFrame f = MapFrame::for_ros_map(meta, map.grid.width(), map.grid.height());
  const auto at_origin = f.cell_at(-1 + 0.01, -2 + 0.01);
  ASSERT_TRUE(at_origin);
  EXPECT_TRUE(map.grid.is_blocked(*at_origin));
  expect_cell(at_origin, {0, 2});
  // The top-right pixel is free and at the far corner: (−1 + 0.19, −2 + 0.14).
  const auto far = f.cell_at(-1 + 0.19, -2 + 0.14);
  expect_cell(far, {3, 0});
  EXPECT_TRUE(map.grid.is_free(*far));
}

TEST(MapFrame, RoundTripEveryCellOfRandomFrames) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-100, 100);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  std::uniform_real_distribution<double> res(0.01, 2.0);
  std::uniform_int_distribution<int> side(1, 40);
  for (int k = 0; k < 200; ++k) {
    const MapFrame f({pos(rng), pos(rng), yaw(rng)}, res(rng), side(rng), side(rng),
                     k % 2 == 0 ? RowOrder::occupancy_grid : RowOrder::image);
    for (std::int32_t y = 0; y < f.height(); ++y) {
      for (std::int32_t x = 0; x < f.width(); ++x) {
        const Pose2D p = f.centre({x, y});
        const auto back = f.cell_at(p);
        ASSERT_TRUE(back) << "frame " << k << " cell " << x << "," << y;
        ASSERT_EQ(back->x, x);
        ASSERT_EQ(back->y, y);
      }
    }
    // One cell past each side is outside.
    for (const Cell c : {Cell{-1, 0}, Cell{f.width(), 0}, Cell{0, -1}, Cell{0, f.height()}}) {
      EXPECT_FALSE(f.cell_at(f.centre(c))) << "frame " << k;
    }
  }
}

TEST(MapFrame, SegmentYawsOfAHandMadePath) {
  const MapFrame f({0, 0, 0}, 1.0, 5, 5);
  const std::vector<Cell> path = {{0, 0}, {1, 0}, {1, 1}, {0, 2}, {0, 2}, {2, 2}};
  const auto poses = f.poses(path);
  ASSERT_EQ(poses.size(), path.size());
  expect_pose(poses[0], 0.5, 0.5, 0);            // east
  expect_pose(poses[1], 1.5, 0.5, kPi / 2);      // north
  expect_pose(poses[2], 1.5, 1.5, 3 * kPi / 4);  // north-west: atan2(1, −1)
  expect_pose(poses[3], 0.5, 2.5, 3 * kPi / 4);  // repeated cell: the previous yaw
  expect_pose(poses[4], 0.5, 2.5, 0);            // east, two cells
  expect_pose(poses[5], 2.5, 2.5, 0);            // last: the previous segment's yaw
  const auto with_goal = f.poses(path, 1.25);
  EXPECT_NEAR(with_goal.back().yaw, 1.25, 1e-12);
  EXPECT_NEAR(with_goal[4].yaw, 0, 1e-12);
  // A one-cell path takes the goal's yaw, else the grid's.
  const std::vector<Cell> one = {{2, 2}};
  EXPECT_NEAR(f.poses(one, -0.5)[0].yaw, -0.5, 1e-12);
  EXPECT_NEAR(f.poses(one)[0].yaw, 0, 1e-12);
  EXPECT_TRUE(f.poses(std::vector<Cell>{}).empty());
}

TEST(MapFrame, SegmentYawsAreInTheMapFrame) {
  // Yaw π/2: a step along +x of the grid is a step along +y of the map (yaw π/2); a step along +y
  // of the grid is along −x of the map (yaw π).
  const MapFrame f({0, 0, kPi / 2}, 0.5, 5, 5);
  const std::vector<Cell> path = {{0, 0}, {1, 0}, {1, 1}};
  const auto poses = f.poses(path);
  EXPECT_NEAR(poses[0].yaw, kPi / 2, 1e-12);
  EXPECT_NEAR(std::abs(poses[1].yaw), kPi, 1e-12);
  EXPECT_NEAR(std::abs(poses[2].yaw), kPi, 1e-12);
}

TEST(MapFrame, PosesAlongWaypointsAreEvenlySpaced) {
  // 0.5 m cells at the origin. Waypoints (0,0) → (4,0) → (4,3): centres (0.25, 0.25), (2.25, 0.25),
  // (2.25, 1.75); segments of 2 m and 1.5 m. At 0.6 m spacing: ceil(2 / 0.6) = 4 pieces of 0.5 m
  // and ceil(1.5 / 0.6) = 3 pieces of 0.5 m, so 4 + 3 + 1 poses.
  const MapFrame f({0, 0, 0}, 0.5, 10, 10);
  const std::vector<Cell> wp = {{0, 0}, {4, 0}, {4, 3}};
  const auto p = f.poses_along(wp, 0.6);
  ASSERT_EQ(p.size(), 8u);
  expect_pose(p[0], 0.25, 0.25, 0);
  expect_pose(p[1], 0.75, 0.25, 0);
  expect_pose(p[3], 1.75, 0.25, 0);
  expect_pose(p[4], 2.25, 0.25, kPi / 2);
  expect_pose(p[5], 2.25, 0.75, kPi / 2);
  expect_pose(p[7], 2.25, 1.75, kPi / 2);
  EXPECT_NEAR(f.poses_along(wp, 0.5, 0.2).back().yaw, 0.2, 1e-12);
  EXPECT_EQ(f.poses_along(wp, 0.5).size(), 8u);  // exactly 0.5 m: no extra piece
  EXPECT_EQ(f.poses_along(wp, 10).size(), 3u);   // the waypoints alone
  EXPECT_THROW(f.poses_along(wp, 0), std::invalid_argument);
  EXPECT_THROW(f.poses_along(wp, std::nan("")), std::invalid_argument);
  EXPECT_THROW(f.poses_along(wp, 1e-12), std::invalid_argument);
}

TEST(MapFrame, ValidatesItsArguments) {
  EXPECT_THROW(MapFrame({0, 0, 0}, 0, 3, 3), std::invalid_argument);
  EXPECT_THROW(MapFrame({0, 0, 0}, -1, 3, 3), std::invalid_argument);
  EXPECT_THROW(MapFrame({0, 0, 0}, std::nan(""), 3, 3), std::invalid_argument);
  EXPECT_THROW(MapFrame({0, 0, 0}, INFINITY, 3, 3), std::invalid_argument);
  EXPECT_THROW(MapFrame({INFINITY, 0, 0}, 1, 3, 3), std::invalid_argument);
  EXPECT_THROW(MapFrame({0, std::nan(""), 0}, 1, 3, 3), std::invalid_argument);
  EXPECT_THROW(MapFrame({0, 0, INFINITY}, 1, 3, 3), std::invalid_argument);
  EXPECT_THROW(MapFrame({0, 0, 0}, 1, 0, 3), std::invalid_argument);
  EXPECT_NO_THROW(MapFrame({0, 0, 0}, 1e-3, 3, 3));
}

TEST(MapFrame, DescribesItsExtentForErrors) {
  // 100 × 50 cells of 0.1 m at the origin: x 0..10, y 0..5.
  const MapFrame f({0, 0, 0}, 0.1, 100, 50);
  EXPECT_EQ(f.outside_message(12.3, -4.0),
            "pose (12.30, -4.00) is outside the grid: it spans x 0.00..10.00, y 0.00..5.00 in the "
            "map frame (origin yaw 0.00 rad)");
  const MapFrame r({2, 1, kPi / 2}, 1.0, 3, 2);
  EXPECT_NE(r.describe_extent().find("x 0.00..2.00, y 1.00..4.00"), std::string::npos)
      << r.describe_extent();
  EXPECT_NE(r.describe_extent().find("origin yaw 1.57 rad"), std::string::npos);
}

}  // namespace
}  // namespace rstar::core
