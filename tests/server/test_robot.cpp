// Robot-ready requests (issue 16) through the server in-process, over real Cyclone DDS on
// loopback: poses through a rotated origin, poses outside the grid, goal tolerance (a blocked
// goal, nothing within it, a nearest candidate in a disconnected pocket), smoothing, a request
// with only today's members, and the same plan in-process (core::Engine + the server's robot
// part) and over DDS. Expected cells and poses are computed here by hand from the frame's
// definition (nav_msgs/OccupancyGrid), not with core::MapFrame; paths are checked by a checker
// of this file's own. Each test has its own domain (76..83, 85..88).

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "robot.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/testbed.hpp"
#include "rstar/server/server.hpp"
#include "rstar/wire/convert.hpp"
#include "server_test_util.hpp"

namespace rstar::server {
namespace {

using namespace std::chrono_literals;
using test::TestClient;
using ::testing::HasSubstr;
using wire::StatusCode;

constexpr std::uint32_t kDomain = 76;  // test_robot uses 76..83, 85..88

/// A server and a client that has matched it.
struct Harness {
  explicit Harness(std::uint32_t domain)
      : partition(test::unique_partition()),
        server([&] {
          ServerOptions o;
          o.domain = domain;
          o.partitions = {partition};
          o.workers = 1;
          o.status_period = 50ms;
          o.server_id = "robot-" + std::to_string(::getpid()) + "-" + std::to_string(domain);
          return o;
        }()),
        client(domain, partition) {
    server.start();
    connected = client.connect();
  }
  std::optional<wire::PlanReplyMsg> plan(wire::PlanRequestMsg msg) {
    msg.client_id = client.id();
    msg.request_id = ++next_id;
    client.send(msg);
    return client.reply_to(msg.request_id);
  }

  std::string partition;
  Server server;
  TestClient client;
  bool connected = false;
  std::uint64_t next_id = 0;
};

/// An inline grid: `blocked` cells 100, the rest 0.
wire::OccupancyGridMsg grid_msg(std::int32_t w, std::int32_t h, double resolution,
                                core::Pose2D origin, const std::vector<core::Cell>& blocked) {
  wire::OccupancyGridMsg g;
  g.width = w;
  g.height = h;
  g.resolution = static_cast<float>(resolution);
  g.origin_x = origin.x;
  g.origin_y = origin.y;
  g.origin_yaw = origin.yaw;
  g.data.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
  for (const core::Cell c : blocked)
    g.data[static_cast<std::size_t>(c.y) * static_cast<std::size_t>(w) +
           static_cast<std::size_t>(c.x)] = 100;
  return g;
}

bool is_blocked(const wire::OccupancyGridMsg& g, core::Cell c) {
  return g.data[static_cast<std::size_t>(c.y) * static_cast<std::size_t>(g.width) +
                static_cast<std::size_t>(c.x)] >= 65;
}

/// This file's path checker: consecutive cells 8-adjacent, all free and inside, no diagonal step
/// past a blocked orthogonal neighbour (no corner cutting), from `start` to `goal`. Empty when
/// valid.
std::string path_problem(const wire::OccupancyGridMsg& g, const std::vector<core::Cell>& path,
                         core::Cell start, core::Cell goal) {
  if (path.empty()) return "empty";
  if (path.front() != start) return "does not start at the start";
  if (path.back() != goal) return "does not end at the goal";
  for (std::size_t i = 0; i < path.size(); ++i) {
    const core::Cell c = path[i];
    if (c.x < 0 || c.y < 0 || c.x >= g.width || c.y >= g.height) return "leaves the grid";
    if (is_blocked(g, c)) return "crosses a blocked cell at " + std::to_string(i);
    if (i == 0) continue;
    const core::Cell p = path[i - 1];
    const int dx = c.x - p.x;
    const int dy = c.y - p.y;
    if (std::abs(dx) > 1 || std::abs(dy) > 1 || (dx == 0 && dy == 0)) return "a jump";
    if (dx != 0 && dy != 0 && (is_blocked(g, {p.x + dx, p.y}) || is_blocked(g, {p.x, p.y + dy})))
      return "cuts a corner at " + std::to_string(i);
  }
  return {};
}

wire::PlanRequestMsg astar_request(wire::OccupancyGridMsg grid) {
  wire::PlanRequestMsg msg;
  msg.grid = std::move(grid);
  msg.algorithm = core::Algorithm::astar;
  return msg;
}

// The rotated frame of the pose tests: 10 x 6 cells of 0.5 m, origin (1, 2) with yaw π/2. The
// grid's x axis is the map's +y and its y axis the map's −x, so cell (c, r) is centred at map
// (1 − (r + 0.5)·0.5, 2 + (c + 0.5)·0.5), and map (x, y) lies in cell (⌊(y − 2)/0.5⌋,
// ⌊(1 − x)/0.5⌋).
constexpr double kRes = 0.5;
const core::Pose2D kOrigin{1.0, 2.0, std::numbers::pi / 2};
core::Pose2D centre(core::Cell c) {
  return {1.0 - (c.y + 0.5) * kRes, 2.0 + (c.x + 0.5) * kRes, 0};
}
const std::vector<core::Cell> kWall = {{5, 0}, {5, 1}, {5, 2}, {5, 3}};  // open at rows 4, 5

TEST(RobotDds, PosesThroughARotatedOriginPlanBetweenTheirCellsAndComeBackAsPoses) {
  Harness h(kDomain);
  ASSERT_TRUE(h.connected);
  wire::PlanRequestMsg msg = astar_request(grid_msg(10, 6, kRes, kOrigin, kWall));
  msg.use_poses = true;
  msg.start_pose = {0.2, 2.8, 0.3};   // grid (0.8, 0.8): cell (1, 1)
  msg.goal_pose = {-1.3, 6.1, -2.0};  // grid (4.1, 2.3): cell (8, 4)
  const auto reply = h.plan(msg);
  ASSERT_TRUE(reply);
  ASSERT_EQ(reply->status, StatusCode::ok) << reply->message;
  EXPECT_EQ(reply->start_used, (core::Cell{1, 1}));
  EXPECT_EQ(reply->goal_used, (core::Cell{8, 4}));
  const auto& grid = std::get<wire::OccupancyGridMsg>(msg.grid);
  EXPECT_EQ(path_problem(grid, reply->path, {1, 1}, {8, 4}), "");
  ASSERT_EQ(reply->poses.size(), reply->path.size());
  for (std::size_t i = 0; i < reply->path.size(); ++i) {
    SCOPED_TRACE("pose " + std::to_string(i));
    const core::Pose2D want = centre(reply->path[i]);
    EXPECT_NEAR(reply->poses[i].x, want.x, 1e-9);
    EXPECT_NEAR(reply->poses[i].y, want.y, 1e-9);
    if (i + 1 < reply->path.size()) {
      const core::Pose2D next = centre(reply->path[i + 1]);
      EXPECT_NEAR(reply->poses[i].yaw, std::atan2(next.y - want.y, next.x - want.x), 1e-9);
    }
  }
  EXPECT_DOUBLE_EQ(reply->poses.back().yaw, -2.0);  // the goal pose's yaw
  EXPECT_DOUBLE_EQ(reply->planned_length, reply->telemetry.length);
  EXPECT_EQ(reply->smoothing_us, 0);
  EXPECT_EQ(reply->note, "");
}

TEST(RobotDds, APoseOutsideTheGridIsInvalidAndTheMessageGivesTheExtent) {
  Harness h(kDomain + 1);
  ASSERT_TRUE(h.connected);
  wire::PlanRequestMsg msg = astar_request(grid_msg(10, 6, kRes, kOrigin, kWall));
  msg.use_poses = true;
  msg.start_pose = {5.0, 5.0, 0};  // grid (3, -4): outside
  msg.goal_pose = {-1.3, 6.1, 0};
  auto reply = h.plan(msg);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, StatusCode::start_invalid);
  // The map-frame box of the four corners: x −2..1, y 2..7.
  EXPECT_THAT(reply->message, HasSubstr("outside the grid"));
  EXPECT_THAT(reply->message, HasSubstr("x -2.00..1.00, y 2.00..7.00"));
  EXPECT_TRUE(reply->poses.empty());

  msg.start_pose = {0.2, 2.8, 0};
  msg.goal_pose = {-1.3, 7.0, 0};  // grid (5, 2.3): on the far edge, outside
  reply = h.plan(msg);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, StatusCode::goal_invalid);
  EXPECT_THAT(reply->message, HasSubstr("x -2.00..1.00, y 2.00..7.00"));

  // Without a resolution there is no frame: refused before planning, saying what is missing.
  msg.grid = grid_msg(10, 6, 0, {}, kWall);
  reply = h.plan(msg);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, StatusCode::invalid_params);
  EXPECT_THAT(reply->message, HasSubstr("resolution"));
}

// The tolerance grid: 12 x 7 cells of 1 m at the origin. The goal (6, 3) is blocked; its one
// free cell at distance 1, (7, 3), is a pocket walled in on all sides; every other free cell is
// at least 2 away, and (6, 1), (4, 3) and (6, 5) are reachable at exactly 2.
const std::vector<core::Cell> kBlock = {{5, 2}, {5, 3}, {5, 4}, {6, 2}, {6, 3}, {6, 4},
                                        {7, 2}, {7, 4}, {8, 2}, {8, 3}, {8, 4}};

TEST(RobotDds, ABlockedGoalWithinTheToleranceMovesPastAPocketToTheNextReachableCandidate) {
  Harness h(kDomain + 2);
  ASSERT_TRUE(h.connected);
  wire::PlanRequestMsg msg = astar_request(grid_msg(12, 7, 1.0, {}, kBlock));
  msg.start = {0, 0};
  msg.goal = {6, 3};
  msg.goal_tolerance = 2.5;
  const auto reply = h.plan(msg);
  ASSERT_TRUE(reply);
  ASSERT_EQ(reply->status, StatusCode::ok) << reply->message;
  EXPECT_NE(reply->goal_used, (core::Cell{7, 3}));  // the pocket cannot be reached
  EXPECT_DOUBLE_EQ(std::hypot(reply->goal_used.x - 6, reply->goal_used.y - 3), 2.0);
  const auto& grid = std::get<wire::OccupancyGridMsg>(msg.grid);
  EXPECT_EQ(path_problem(grid, reply->path, {0, 0}, reply->goal_used), "");
  EXPECT_THAT(reply->note, HasSubstr("is blocked; planned to"));
  EXPECT_THAT(reply->note, HasSubstr("2.00 m away"));
  EXPECT_THAT(reply->note, HasSubstr("not connected"));

  // Tolerance 1.5 m holds only the pocket: no_path, and the message says why.
  msg.goal_tolerance = 1.5;
  auto r = h.plan(msg);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, StatusCode::no_path) << r->message;

  // Tolerance 0.5 m holds no free cell: goal_invalid.
  msg.goal_tolerance = 0.5;
  r = h.plan(msg);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, StatusCode::goal_invalid) << r->message;

  // A blocked goal with no tolerance stays goal_invalid, as before.
  msg.goal_tolerance = 0;
  r = h.plan(msg);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, StatusCode::goal_invalid) << r->message;
}

TEST(RobotDds, ABlockedGoalNextToFreeCellsPlansToTheNearestAndSaysSo) {
  Harness h(kDomain + 3);
  ASSERT_TRUE(h.connected);
  // 8 x 5 cells of 0.5 m; the goal pose's cell (6, 2) is blocked, (6, 1) above it is free.
  wire::PlanRequestMsg msg = astar_request(grid_msg(8, 5, kRes, {}, {{6, 2}, {5, 2}, {7, 2}}));
  msg.use_poses = true;
  msg.start_pose = {0.25, 0.25, 0};
  msg.goal_pose = {3.25, 1.2, 0};  // cell (6, 2)
  msg.goal_tolerance = 0.6;
  const auto reply = h.plan(msg);
  ASSERT_TRUE(reply);
  ASSERT_EQ(reply->status, StatusCode::ok) << reply->message;
  // The nearest free cell centres: (6, 1) at (3.25, 0.75), 0.45 m; (6, 3) at 0.55 m.
  EXPECT_EQ(reply->goal_used, (core::Cell{6, 1}));
  EXPECT_THAT(reply->note, HasSubstr("goal (3.25, 1.20) is blocked; planned to (3.25, 0.75)"));
  EXPECT_THAT(reply->note, HasSubstr("0.45 m away"));
}

TEST(RobotDds, SmoothingGivesAValidShorterDensePathAndReportsItsTime) {
  Harness h(kDomain + 4);
  ASSERT_TRUE(h.connected);
  core::TestbedOptions o;
  o.size = 301;
  const core::TestbedTask task = core::generate_testbed(core::TestbedType::rect, 5, o);
  wire::OccupancyGridMsg grid = wire::to_occupancy(task.grid);
  grid.resolution = 0.05f;
  wire::PlanRequestMsg msg;
  msg.grid = grid;
  msg.start = task.start;
  msg.goal = task.goal;
  msg.seed = 7;
  msg.smooth = true;
  const auto reply = h.plan(msg);
  ASSERT_TRUE(reply);
  ASSERT_EQ(reply->status, StatusCode::ok) << reply->message;
  EXPECT_EQ(path_problem(grid, reply->path, task.start, task.goal), "");
  EXPECT_LE(reply->telemetry.length, reply->planned_length + 1e-9);
  EXPECT_LT(reply->telemetry.length, reply->planned_length);  // a 301² rect bed has corners
  EXPECT_GT(reply->smoothing_us, 0);
  EXPECT_EQ(reply->poses.size(), reply->path.size());
  // telemetry.cost is the cost of what the robot drives, the smoothed segments: 10 per cell of
  // length without cell costs, no more than the plan's 10 / 14 moves would cost at 10 √2 a
  // diagonal.
  EXPECT_NEAR(reply->telemetry.cost, 10 * reply->telemetry.length, 1e-9);
  EXPECT_LE(reply->telemetry.cost, 10 * reply->planned_length + 1e-9);

  // The same request in-process: core::Engine and the server's robot part give the same path.
  const auto job = wire::to_job(msg);
  ASSERT_TRUE(job.ok()) << job.problem().message;
  core::Engine engine;
  const RobotPlan local = plan_for_robot(engine, job->grid, job->query, job->robot, {});
  ASSERT_EQ(local.result.status, core::Status::ok);
  EXPECT_EQ(local.result.path, reply->path);
  EXPECT_EQ(local.planned_length, reply->planned_length);
  EXPECT_EQ(local.result.telemetry.length, reply->telemetry.length);
  EXPECT_EQ(local.poses, reply->poses);
}

TEST(RobotDds, ARequestWithOnlyTodaysMembersPlansAsBefore) {
  Harness h(kDomain + 5);
  ASSERT_TRUE(h.connected);
  core::TestbedOptions o;
  o.size = 101;
  const core::TestbedTask task = core::generate_testbed(core::TestbedType::rect, 9, o);
  // What an older client's sample reads as: every robot member zero (tests/wire/test_truncated).
  wire::PlanRequestMsg msg;
  msg.grid = wire::to_occupancy(task.grid);
  msg.start = task.start;
  msg.goal = task.goal;
  msg.seed = 11;
  const auto reply = h.plan(msg);
  ASSERT_TRUE(reply);
  ASSERT_EQ(reply->status, StatusCode::ok) << reply->message;
  core::Engine engine;
  const core::PlanResult expected = engine.plan(task.grid, wire::to_job(msg)->query);
  EXPECT_EQ(reply->path, expected.path);
  EXPECT_EQ(reply->telemetry.length, expected.telemetry.length);
  EXPECT_EQ(reply->telemetry.expansions, expected.telemetry.expansions);
  EXPECT_EQ(reply->start_used, task.start);
  EXPECT_EQ(reply->goal_used, task.goal);
  EXPECT_EQ(reply->planned_length, expected.telemetry.length);
  EXPECT_TRUE(reply->poses.empty());  // no resolution: no poses
  EXPECT_EQ(reply->note, "");
}

TEST(RobotDds, TheRobotMembersBoundsAreChecked) {
  Harness h(kDomain + 6);
  ASSERT_TRUE(h.connected);
  wire::PlanRequestMsg msg = astar_request(grid_msg(10, 6, kRes, kOrigin, kWall));
  msg.start = {0, 0};
  msg.goal = {9, 5};
  // Out of bounds: over 1000 cells' worth of radius, a negative tolerance, a non-finite pose.
  msg.robot_radius = 1000 * kRes + 1;
  auto reply = h.plan(msg);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, StatusCode::invalid_params);
  EXPECT_THAT(reply->message, HasSubstr("robot_radius"));
  msg.robot_radius = 0;
  msg.goal_tolerance = -1;
  reply = h.plan(msg);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, StatusCode::invalid_params);
  EXPECT_THAT(reply->message, HasSubstr("goal_tolerance"));
  msg.goal_tolerance = 0;
  msg.use_poses = true;
  msg.goal_pose.x = std::nan("");
  reply = h.plan(msg);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, StatusCode::malformed);
  EXPECT_THAT(reply->message, HasSubstr("goal_pose"));
}

/// The squared distance from cell c's centre to the nearest blocked cell's, by brute force.
long nearest_obstacle_sq(const wire::OccupancyGridMsg& g, core::Cell c) {
  long best = -1;
  for (std::int32_t y = 0; y < g.height; ++y)
    for (std::int32_t x = 0; x < g.width; ++x)
      if (is_blocked(g, {x, y})) {
        const long d =
            static_cast<long>(x - c.x) * (x - c.x) + static_cast<long>(y - c.y) * (y - c.y);
        if (best < 0 || d < best) best = d;
      }
  return best;
}

/// A 60 x 40 grid of 0.1 m cells with rectangles, for the footprint tests.
wire::OccupancyGridMsg footprint_grid() {
  std::vector<core::Cell> blocked;
  const auto rect = [&](int x0, int y0, int x1, int y1) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        blocked.push_back({x, y});
  };
  rect(10, 0, 13, 25);   // a wall from the top, open below row 25
  rect(25, 14, 28, 39);  // a wall from the bottom, open above row 14
  rect(40, 5, 44, 9);    // a block
  rect(40, 22, 44, 30);  // another
  return grid_msg(60, 40, 0.1, {0, 0, 0}, blocked);
}

// A robot radius of 0.25 m (2.5 cells) blocks every cell within 2.5 cells of an obstacle: the
// path keeps every cell's centre more than 2.5 cells from every blocked cell's (checked by brute
// force here), where the point robot's path passes the walls' ends next to them. Poses and the
// smoothed path keep off them too. (Domain 83.)
TEST(RobotDds, ARobotRadiusKeepsEveryPathCellThatFarFromEveryObstacle) {
  Harness h(kDomain + 7);
  ASSERT_TRUE(h.connected);
  const wire::OccupancyGridMsg g = footprint_grid();
  wire::PlanRequestMsg msg = astar_request(g);
  msg.start = {3, 5};
  msg.goal = {56, 35};
  const auto point = h.plan(msg);
  ASSERT_TRUE(point);
  ASSERT_EQ(point->status, StatusCode::ok) << point->message;
  long closest_point = 1L << 30;
  for (const core::Cell c : point->path)
    closest_point = std::min(closest_point, nearest_obstacle_sq(g, c));
  EXPECT_LE(closest_point, 2) << "the point robot's path should pass next to a wall";

  for (const bool smooth : {false, true}) {
    msg.robot_radius = 0.25;
    msg.smooth = smooth;
    const auto reply = h.plan(msg);
    ASSERT_TRUE(reply);
    ASSERT_EQ(reply->status, StatusCode::ok) << reply->message;
    EXPECT_EQ(path_problem(g, reply->path, msg.start, msg.goal), "");
    for (const core::Cell c : reply->path)
      ASSERT_GT(nearest_obstacle_sq(g, c), 6) << "(" << c.x << "," << c.y << ") smooth " << smooth;
    EXPECT_EQ(reply->poses.size(), reply->path.size());
    if (smooth) {
      EXPECT_LE(reply->telemetry.length, reply->planned_length);
    }
  }
}

// An inflation cost in the manner of Nav2's inflation layer keeps a path to the middle of a
// corridor: a 60 x 11 corridor walled on rows 0 and 10, start and goal by the upper wall. A*
// without costs runs along row 2; with an inflation radius of 5 m and scaling 1 per metre (1 m
// cells) every cell from x = 10 to 49 is on the centre row 5. Octile costs: with the paper's 10 /
// 14 a move's extra cost, round(10 · 2 · c / 252), is 0 for every cell cost c below 7, and the
// rows next to the centre would cost the same. (Domain 86.)
TEST(RobotDds, AnInflationCostKeepsThePathToTheMiddleOfACorridor) {
  Harness h(kDomain + 10);
  ASSERT_TRUE(h.connected);
  std::vector<core::Cell> walls;
  for (int x = 0; x < 60; ++x) {
    walls.push_back({x, 0});
    walls.push_back({x, 10});
  }
  wire::PlanRequestMsg msg = astar_request(grid_msg(60, 11, 1.0, {0, 0, 0}, walls));
  msg.costs.octile = true;
  msg.start = {2, 2};
  msg.goal = {57, 2};
  const auto plain = h.plan(msg);
  ASSERT_TRUE(plain);
  ASSERT_EQ(plain->status, StatusCode::ok) << plain->message;
  for (const core::Cell c : plain->path)
    EXPECT_EQ(c.y, 2);
  msg.inflation_radius = 5;
  msg.cost_scaling_factor = 1;
  const auto kept = h.plan(msg);
  ASSERT_TRUE(kept);
  ASSERT_EQ(kept->status, StatusCode::ok) << kept->message;
  int in_middle = 0;
  for (const core::Cell c : kept->path) {
    if (c.x >= 10 && c.x <= 49) {
      EXPECT_EQ(c.y, 5) << "at x " << c.x;
      ++in_middle;
    }
  }
  EXPECT_EQ(in_middle, 40);
  EXPECT_GT(kept->telemetry.cost, plain->telemetry.cost);
}

// A map held by reference has its footprint built once per (version, radius, inflation): the
// next requests with the same parameters reuse it, another radius builds another, and a new
// version of the map builds afresh. (Domain 85.)
TEST(RobotDds, AHeldMapsFootprintIsBuiltOncePerVersionAndParameters) {
  Harness h(kDomain + 9);
  ASSERT_TRUE(h.connected);
  wire::MapMsg map;
  map.map_id = "robot-footprint";
  map.version = 1;
  map.grid = footprint_grid();
  h.client.publish(map);
  ASSERT_TRUE(h.server.wait_until([](const ServerCounters& c) { return c.maps == 1; },
                                  std::chrono::milliseconds(30'000)));
  wire::PlanRequestMsg msg;
  msg.grid = wire::MapRefMsg{map.map_id, 0};
  msg.algorithm = core::Algorithm::astar;
  msg.start = {3, 5};
  msg.goal = {56, 35};
  msg.robot_radius = 0.25;
  std::vector<core::Cell> first;
  for (int i = 0; i < 3; ++i) {
    const auto reply = h.plan(msg);
    ASSERT_TRUE(reply);
    ASSERT_EQ(reply->status, StatusCode::ok) << reply->message;
    if (i == 0) first = reply->path;
    EXPECT_EQ(reply->path, first);
  }
  ServerCounters c = h.server.counters();
  EXPECT_EQ(c.footprints_built, 1u);
  EXPECT_EQ(c.footprints_reused, 2u);
  msg.robot_radius = 0.15;
  auto reply = h.plan(msg);
  ASSERT_TRUE(reply);
  ASSERT_EQ(reply->status, StatusCode::ok) << reply->message;
  c = h.server.counters();
  EXPECT_EQ(c.footprints_built, 2u);
  map.version = 2;
  h.client.publish(map);
  ASSERT_TRUE(h.client.maps_delivered());
  msg.robot_radius = 0.25;
  msg.grid = wire::MapRefMsg{map.map_id, 2};
  reply = h.plan(msg);
  ASSERT_TRUE(reply);
  ASSERT_EQ(reply->status, StatusCode::ok) << reply->message;
  c = h.server.counters();
  EXPECT_EQ(c.footprints_built, 3u);
  EXPECT_EQ(reply->path, first);
}

/// A 30 x 9 corridor walled on rows 0 and 8 with a band of mud: occupancy 50 (free, below the
/// default threshold 65) on rows 1..5 from x = 5 to 24; rows 6 and 7 are clean.
wire::OccupancyGridMsg mud_grid() {
  std::vector<core::Cell> walls;
  for (int x = 0; x < 30; ++x) {
    walls.push_back({x, 0});
    walls.push_back({x, 8});
  }
  wire::OccupancyGridMsg g = grid_msg(30, 9, 0.1, {0, 0, 0}, walls);
  for (int y = 1; y <= 5; ++y)
    for (int x = 5; x <= 24; ++x)
      g.data[static_cast<std::size_t>(y * 30 + x)] = 50;
  return g;
}

std::int8_t value_at(const wire::OccupancyGridMsg& g, core::Cell c) {
  return g.data[static_cast<std::size_t>(c.y) * static_cast<std::size_t>(g.width) +
                static_cast<std::size_t>(c.x)];
}

// Costmap mode: occupancy values between free and the occupied threshold are traversal costs.
// Without it the mud is free and A* runs straight through it along row 2; with it the path goes
// round by the clean rows, valid and never on mud between x = 6 and 23 (core's tests hold A*
// under cell costs to an independent Dijkstra). The same request in-process (the server's robot
// part) gives the same path. A grid whose values are only 0 and 100 plans in costmap mode as
// without. (Domain 87.)
TEST(RobotDds, CostmapModeTakesTheValuesBetweenFreeAndOccupiedAsCosts) {
  Harness h(kDomain + 11);
  ASSERT_TRUE(h.connected);
  const wire::OccupancyGridMsg g = mud_grid();
  wire::PlanRequestMsg msg = astar_request(g);
  msg.costs.octile = true;
  msg.start = {1, 2};
  msg.goal = {28, 2};
  const auto plain = h.plan(msg);
  ASSERT_TRUE(plain);
  ASSERT_EQ(plain->status, StatusCode::ok) << plain->message;
  for (const core::Cell c : plain->path)
    EXPECT_EQ(c.y, 2);
  EXPECT_NEAR(plain->telemetry.cost, 27.0, 1e-9);  // 27 straight moves of 1, no cell costs

  msg.costmap = true;
  const auto around = h.plan(msg);
  ASSERT_TRUE(around);
  ASSERT_EQ(around->status, StatusCode::ok) << around->message;
  EXPECT_EQ(path_problem(g, around->path, msg.start, msg.goal), "");
  for (const core::Cell c : around->path)
    if (c.x >= 6 && c.x <= 23) {
      EXPECT_EQ(value_at(g, c), 0) << "on mud at " << c.x << "," << c.y;
    }
  EXPECT_GT(around->telemetry.length, plain->telemetry.length);

  core::Engine engine;
  const auto job = wire::to_job(msg);
  ASSERT_TRUE(job) << job.problem().message;
  ASSERT_NE(job->occupancy_costs, nullptr);
  const RobotPlan local =
      plan_for_robot(engine, job->grid, job->query, job->robot, {}, nullptr, job->occupancy_costs);
  EXPECT_EQ(local.result.path, around->path);
  EXPECT_EQ(local.result.telemetry.cost, around->telemetry.cost);

  // Only 0 and 100: no costs, the same plan as without.
  wire::PlanRequestMsg trinary = msg;
  std::get<wire::OccupancyGridMsg>(trinary.grid).data = grid_msg(30, 9, 0.1, {0, 0, 0}, {}).data;
  EXPECT_EQ(wire::to_job(trinary)->occupancy_costs, nullptr);
  const auto free_costmap = h.plan(trinary);
  ASSERT_TRUE(free_costmap);
  ASSERT_EQ(free_costmap->status, StatusCode::ok) << free_costmap->message;
  EXPECT_EQ(free_costmap->path, plain->path);
}

// A costmap held by reference keeps its values' costs with it (test_units counts their bytes)
// and plans as the same costmap inline; with an inflation cost as well, the inflation's layer is
// raised to the values' costs (the reply's cost is its path's under that layer, built here) and
// kept in the footprint cache like any other footprint: built once, then reused; the same
// inflation without costmap mode is another entry. (Domain 88.)
TEST(RobotDds, AHeldCostmapPlansAsInlineAndItsCombinedLayerIsKept) {
  Harness h(kDomain + 12);
  ASSERT_TRUE(h.connected);
  wire::MapMsg map;
  map.map_id = "robot-costmap";
  map.version = 1;
  map.grid = mud_grid();
  h.client.publish(map);
  ASSERT_TRUE(h.server.wait_until([](const ServerCounters& c) { return c.maps == 1; },
                                  std::chrono::milliseconds(30'000)));

  wire::PlanRequestMsg inline_msg = astar_request(map.grid);
  inline_msg.costs.octile = true;
  inline_msg.start = {1, 2};
  inline_msg.goal = {28, 2};
  inline_msg.costmap = true;
  wire::PlanRequestMsg held_msg = inline_msg;
  held_msg.grid = wire::MapRefMsg{map.map_id, 0};
  const auto in = h.plan(inline_msg);
  const auto held = h.plan(held_msg);
  ASSERT_TRUE(in && held);
  ASSERT_EQ(in->status, StatusCode::ok) << in->message;
  ASSERT_EQ(held->status, StatusCode::ok) << held->message;
  EXPECT_EQ(held->path, in->path);
  EXPECT_EQ(held->telemetry.cost, in->telemetry.cost);

  held_msg.inflation_radius = 0.3;
  held_msg.cost_scaling_factor = 5;
  std::vector<core::Cell> first;
  double held_cost = 0;
  for (int i = 0; i < 2; ++i) {
    const auto reply = h.plan(held_msg);
    ASSERT_TRUE(reply);
    ASSERT_EQ(reply->status, StatusCode::ok) << reply->message;
    EXPECT_EQ(path_problem(map.grid, reply->path, held_msg.start, held_msg.goal), "");
    for (const core::Cell c : reply->path)
      if (c.x >= 6 && c.x <= 23) {
        EXPECT_EQ(value_at(map.grid, c), 0) << c.x << "," << c.y;
      }
    if (i == 0) {
      first = reply->path;
      held_cost = reply->telemetry.cost;
    }
    EXPECT_EQ(reply->path, first);
  }
  ServerCounters c = h.server.counters();
  EXPECT_EQ(c.footprints_built, 1u);
  EXPECT_EQ(c.footprints_reused, 1u);
  // The reply's cost is its path's under the combined layer built here from core's builders (the
  // inflation's, 0.3 m and 5 per metre at 0.1 m per cell, raised to the values'), and neither
  // layer's alone: the server combined both.
  const auto mud_job = wire::to_job(inline_msg);
  ASSERT_TRUE(mud_job) << mud_job.problem().message;
  constexpr double kMudRes = 0.1;  // mud_grid's, as the server reads the float
  core::CellCosts combined = core::inflation_costs(*mud_job->grid, 0, 0.3 / kMudRes, 5 * kMudRes);
  combined.raise_to(*mud_job->occupancy_costs);
  core::Query priced = mud_job->query;
  priced.cell_costs = &combined;
  EXPECT_NEAR(core::cost_of_path(priced, first), held_cost, 1e-9);
  // Not the values' layer alone (the clean rows by the wall cost the inflation's there); nor the
  // inflation's alone, which leaves the middle row 4 free of cost, through the mud: the path
  // keeps off the mud (above).
  priced.cell_costs = mud_job->occupancy_costs.get();
  EXPECT_NE(core::cost_of_path(priced, first), held_cost);

  // The same inflation without costmap mode is another footprint (the key holds the mode): built
  // afresh, and its path crosses the mud.
  held_msg.costmap = false;
  const auto plain = h.plan(held_msg);
  ASSERT_TRUE(plain);
  ASSERT_EQ(plain->status, StatusCode::ok) << plain->message;
  c = h.server.counters();
  EXPECT_EQ(c.footprints_built, 2u);
  EXPECT_TRUE(std::any_of(plain->path.begin(), plain->path.end(),
                          [&](core::Cell p) { return value_at(map.grid, p) == 50; }));
}

}  // namespace
}  // namespace rstar::server
