// Robot-ready requests (issue 16) through the server in-process, over real Cyclone DDS on
// loopback: poses through a rotated origin, poses outside the grid, goal tolerance (a blocked
// goal, nothing within it, a nearest candidate in a disconnected pocket), smoothing, a request
// with only today's members, and the same plan in-process (core::Engine + the server's robot
// part) and over DDS. Expected cells and poses are computed here by hand from the frame's
// definition (nav_msgs/OccupancyGrid), not with core::MapFrame; paths are checked by a checker
// of this file's own. Each test has its own domain (76..83).

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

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

constexpr std::uint32_t kDomain = 76;  // test_robot uses 76..83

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

  // The same request in-process: core::Engine and the server's robot part give the same path.
  const auto job = wire::to_job(msg);
  ASSERT_TRUE(job.ok()) << job.problem().message;
  core::Engine engine;
  const RobotPlan local = plan_for_robot(engine, *job->grid, job->query, job->robot, {});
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

TEST(RobotDds, FootprintInflationAndCostmapAreRefusedUntilTheServerPlansThem) {
  Harness h(kDomain + 6);
  ASSERT_TRUE(h.connected);
  wire::PlanRequestMsg msg = astar_request(grid_msg(10, 6, kRes, kOrigin, kWall));
  msg.start = {0, 0};
  msg.goal = {9, 5};
  for (int which = 0; which < 3; ++which) {
    msg.robot_radius = which == 0 ? 0.5 : 0;
    msg.inflation_radius = which == 1 ? 0.5 : 0;
    msg.costmap = which == 2;
    const auto reply = h.plan(msg);
    ASSERT_TRUE(reply);
    EXPECT_EQ(reply->status, StatusCode::invalid_params);
    EXPECT_EQ(reply->message, kNotSupportedYet);
  }
  // Out of bounds: over 1000 cells' worth of radius, a negative tolerance, a non-finite pose.
  msg.costmap = false;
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

}  // namespace
}  // namespace rstar::server
