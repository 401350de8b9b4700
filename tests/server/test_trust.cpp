// A request acts only for its sender (issue 14): each attack of the issue run by a separate
// attacker process (attacker.cpp: the generated C types and Cyclone's C API, no rstar code but
// its participant) against a server in this process, while a robot (rstar::client::Client, a
// participant of its own) plans on a grid with a wall. Without the checks each of these tests
// fails: the robot receives a path through its wall, or its plan cancelled, or its map
// replaced, or no room for its map. Each runs plain and in secure mode (DDS Security with the
// development PKI). Domains 180..185; a partition unique to the process.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <future>
#include <map>
#include <optional>
#include <sstream>
#include <string>

#include "child_process.hpp"
#include "rstar/client/client.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/server/server.hpp"
#include "server_test_util.hpp"
#include "temp_dir.hpp"

namespace rstar::server {
namespace {

using namespace std::chrono_literals;
using test::kPatience;

constexpr std::uint32_t kDomain = 180;  // test_trust uses 180..185
constexpr auto kWait = std::chrono::duration_cast<std::chrono::milliseconds>(kPatience);

/// 64 x 64 with a wall across column 32 but for a gap at the top row: a path from (0,32) to
/// (63,32) must go through (32,0); on an open grid (the attacker's) it goes straight across.
core::Grid walled_grid() {
  core::Grid g(64, 64);
  for (int y = 1; y < 64; ++y)
    g.set_blocked({32, y}, true);
  return g;
}

client::Request robot_request(std::uint64_t id = 0) {
  client::Request r;
  r.query.start = {0, 32};
  r.query.goal = {63, 32};
  r.query.algorithm = core::Algorithm::astar;
  r.grid = walled_grid();
  r.id = id;
  return r;
}

/// key=value lines of the attacker's output.
std::map<std::string, std::string> parse(const std::string& out) {
  std::map<std::string, std::string> kv;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (const auto eq = line.find('='); eq != std::string::npos)
      kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return kv;
}

int as_int(const std::map<std::string, std::string>& kv, const std::string& key) {
  const auto it = kv.find(key);
  return it == kv.end() ? -1 : std::stoi(it->second);
}

/// Plain (false) or secure (true): in secure mode the server, the robot and the attacker each
/// have an identity of the development PKI (docker/security/make-dev-pki.sh), the robot and the
/// attacker the same "client" permissions (publish requests, maps and cancels): an
/// authenticated participant attacking another is what DDS Security alone does not stop.
struct Trust : ::testing::TestWithParam<bool> {
  bool secure() const { return GetParam(); }

  void start(std::uint32_t domain, ServerOptions o = {}) {
    domain_ = domain + (secure() ? 3 : 0);
    o.domain = domain_;
    if (secure()) {
      const auto pki = scratch_.path() / "pki";
      rstar::test::ChildProcess make({.argv = {"/bin/bash", RSTAR_PKI_SCRIPT, pki.string()},
                                      .stdin_from = "/dev/null",
                                      .stdout_to = scratch_.path() / "pki.out",
                                      .stderr_to = scratch_.path() / "pki.err"});
      ASSERT_TRUE(make.started()) << make.error();
      const auto done = make.wait_for(kWait);
      ASSERT_TRUE(done && done->shell_code() == 0) << make.err();
      o.security_dir = pki / "server";
      client_identity_ = pki / "client";
    }
    o.partitions = {partition_};
    o.workers = 1;
    o.status_period = 50ms;
    o.server_id = "trust-" + std::to_string(::getpid()) + "-" + std::to_string(domain);
    server_.emplace(o);
    server_->start();
    client::ClientOptions c;
    c.domain = domain;
    c.partitions = {partition_};
    c.security_dir = client_identity_;
    robot_.emplace(c);
    ASSERT_TRUE(robot_->wait_for_server(kPatience));
  }

  rstar::test::ChildProcess attacker(const std::string& mode, std::vector<std::string> extra = {}) {
    std::vector<std::string> argv = {RSTAR_ATTACKER,          mode,          "--domain",
                                     std::to_string(domain_), "--partition", partition_};
    if (secure()) argv.insert(argv.end(), {"--security", client_identity_.string()});
    argv.insert(argv.end(), extra.begin(), extra.end());
    const std::string tag = std::to_string(++children_);
    rstar::test::ChildProcess child({.argv = argv,
                                     .stdin_from = "/dev/null",
                                     .stdout_to = scratch_.path() / ("attacker" + tag + ".out"),
                                     .stderr_to = scratch_.path() / ("attacker" + tag + ".err")});
    EXPECT_TRUE(child.started()) << child.error();
    return child;
  }

  /// Runs an attacker to its end: its key=value output.
  std::map<std::string, std::string> run_attacker(const std::string& mode,
                                                  std::vector<std::string> extra = {}) {
    rstar::test::ChildProcess child = attacker(mode, std::move(extra));
    const auto status =
        child.wait_for(std::chrono::duration_cast<std::chrono::milliseconds>(2 * kPatience));
    EXPECT_TRUE(status && status->shell_code() == 0) << child.err();
    return parse(child.out());
  }

  /// The robot's plan is its own: ok, on its own grid (round the wall, not through it).
  void expect_own_plan(const client::Result& r) {
    ASSERT_EQ(r.status, client::Status::ok) << r.message;
    const core::Grid grid = walled_grid();
    EXPECT_EQ(
        core::check_path(grid, r.path, {0, 32}, {63, 32}, core::DiagonalRule::no_corner_cutting),
        "");
    EXPECT_NE(std::find(r.path.begin(), r.path.end(), core::Cell{32, 0}), r.path.end());
  }

  rstar::test::TempDir scratch_;
  std::filesystem::path client_identity_;
  int children_ = 0;
  std::string partition_ = test::unique_partition();
  std::uint32_t domain_ = 0;
  std::optional<Server> server_;
  std::optional<client::Client> robot_;
};

// The first attack: a participant reads the robot's writer GUID from discovery and sends
// requests with it and the robot's next ids, on an open grid of its own, while the workers are
// busy (paused here), so that they are still queued when the robot's own requests arrive. Each is
// refused to the attacker (forbidden, never planned, never answered to the robot), the
// attacker's honest request is served, and the robot's requests with those ids are planned on
// its own grid, not taken for duplicates of the forged ones.
TEST_P(Trust, ARequestWithAnotherParticipantsClientIdIsRefusedToItsSenderAndNeverPlanned) {
  start(kDomain);
  constexpr int kForged = 20;
  server_->pause_workers(true);
  rstar::test::ChildProcess attack = attacker("impersonate", {"--count", std::to_string(kForged)});
  ASSERT_TRUE(server_->wait_until(
      [&](const ServerCounters& c) { return c.received >= kForged + 1; }, kWait));
  std::vector<std::future<client::Result>> robot;
  for (int i = 0; i < 3; ++i)
    robot.push_back(robot_->plan_async(robot_request()));
  ASSERT_TRUE(server_->wait_until(
      [&](const ServerCounters& c) { return c.received >= kForged + 4; }, kWait));
  server_->pause_workers(false);
  for (auto& f : robot) {
    const client::Result r = f.get();
    expect_own_plan(r);
    EXPECT_LE(r.request_id, static_cast<std::uint64_t>(kForged));  // ids the attacker used
  }
  const auto status = attack.wait_for(kWait * 2);
  ASSERT_TRUE(status && status->shell_code() == 0) << attack.err();
  const auto kv = parse(attack.out());
  EXPECT_EQ(as_int(kv, "forbidden"), kForged);
  EXPECT_EQ(as_int(kv, "ok"), 1);  // its own request, with its own id
  EXPECT_EQ(server_->counters().forbidden, static_cast<std::uint64_t>(kForged));
  EXPECT_EQ(server_->counters().duplicates, 0u);
  EXPECT_EQ(robot_->dropped_replies(), 0u);  // the robot saw no reply it did not ask for
}

// The second attack: cancels with the robot's client id, sent before its requests (a
// cancel "in advance") and while they wait in the queue. None of them stops the robot's work;
// each is refused to the attacker and counted.
TEST_P(Trust, ACancelFromAnotherParticipantNeitherStopsNorPreCancelsTheRobotsRequests) {
  start(kDomain + 1);
  // In advance: ids 1..10 cancelled before the robot sends anything.
  const auto early = run_attacker("cancel", {"--count", "10", "--seconds", "0"});
  EXPECT_EQ(as_int(early, "sent"), 10);
  EXPECT_EQ(as_int(early, "forbidden"), 10);
  for (int i = 0; i < 3; ++i)
    expect_own_plan(robot_->plan(robot_request()));
  // Queued: the robot's next two requests wait while ids 1..10 are cancelled again.
  server_->pause_workers(true);
  std::vector<std::future<client::Result>> robot;
  for (int i = 0; i < 2; ++i)
    robot.push_back(robot_->plan_async(robot_request()));
  ASSERT_TRUE(
      server_->wait_until([](const ServerCounters& c) { return c.queue_depth == 2; }, kWait));
  const auto late = run_attacker("cancel", {"--count", "10", "--seconds", "0"});
  EXPECT_EQ(as_int(late, "forbidden"), 10);
  EXPECT_EQ(server_->counters().queue_depth, 2u);
  server_->pause_workers(false);
  for (auto& f : robot)
    expect_own_plan(f.get());
  EXPECT_EQ(server_->counters().cancelled, 0u);
  EXPECT_EQ(server_->counters().forbidden, 20u);
}

// The fourth attack and the map half of the first: another participant publishes the
// robot's map id (an open grid) and 200 maps of its own. The robot's map stays the robot's, the
// attacker holds no more than its quota, and the robot can still publish a new map.
TEST_P(Trust, AnotherParticipantNeitherReplacesTheRobotsMapNorHoldsEveryMapSlot) {
  ServerOptions o;
  o.max_maps_per_client = 16;
  start(kDomain + 2, o);
  robot_->publish_map("robot-map", 1, walled_grid());
  ASSERT_TRUE(robot_->wait_for_maps(kPatience));
  ASSERT_TRUE(server_->wait_until([](const ServerCounters& c) { return c.maps >= 1; }, kWait));
  constexpr int kJunk = 200;
  rstar::test::ChildProcess flood =
      attacker("maps", {"--count", std::to_string(kJunk), "--seconds", "600"});
  // Its robot-map sample and the junk beyond its quota are refused.
  ASSERT_TRUE(server_->wait_until(
      [&](const ServerCounters& c) { return c.maps_refused >= 1 + kJunk - 16; }, kWait))
      << "maps refused " << server_->counters().maps_refused;
  EXPECT_EQ(server_->counters().maps, 1u + 16u);
  client::Request by_ref = robot_request();
  by_ref.grid = client::MapRef{"robot-map", 0};
  expect_own_plan(robot_->plan(by_ref));
  // Room for the robot's next map, while the attacker is still there holding its own.
  robot_->publish_map("robot-map-2", 1, walled_grid());
  ASSERT_TRUE(server_->wait_until([](const ServerCounters& c) { return c.maps >= 18; }, kWait));
  by_ref.grid = client::MapRef{"robot-map-2", 0};
  expect_own_plan(robot_->plan(by_ref));
  ASSERT_FALSE(flood.poll()) << "the attacker must still be alive: " << flood.err();
  flood.kill();
}

INSTANTIATE_TEST_SUITE_P(PlainAndSecure, Trust, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? "Secure" : "Plain";
                         });

}  // namespace
}  // namespace rstar::server
