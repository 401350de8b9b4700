// A request acts only for its sender (issue 14): each attack of the issue run by a separate
// attacker process (attacker.cpp: the generated C types and Cyclone's C API, no rstar code but
// its participant) against a server in this process, while a robot (rstar::client::Client, a
// participant of its own) plans on a grid with a wall. Without the checks each of these tests
// fails: the robot receives a path through its wall, or its plan cancelled, or its map
// replaced, or no room for its map. Plain (domains 180..182, 186, 187) and with DDS Security
// (SecureTrust, 183..184). Domains 180..187; a partition unique to the process.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <future>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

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

constexpr std::uint32_t kDomain = 180;  // test_trust uses 180..187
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
/// A server on its own domain and partition and a robot. Plain: the server in this process (the
/// tests pause its workers and read its counters). Secure (SecureTrust): the server, the robot
/// and the attacker each have an identity of the development PKI (docker/security/
/// make-dev-pki.sh), the robot and the attacker the same "client" permissions (publish requests,
/// maps and cancels): an authenticated participant attacking another, which DDS Security alone
/// does not stop. Cyclone keeps one security configuration per domain in a process, so there the
/// server is the rstar-server binary and the tests read its ServerStatus.
struct Trust : ::testing::Test {
  bool secure() const { return secure_; }

  void start(std::uint32_t domain, ServerOptions o = {}) {
    domain_ = domain;
    o.domain = domain_;
    o.partitions = {partition_};
    o.workers = 1;
    o.status_period = 50ms;
    o.server_id = "trust-" + std::to_string(::getpid()) + "-" + std::to_string(domain_);
    if (secure()) {
      const auto pki = scratch_.path() / "pki";
      rstar::test::ChildProcess make({.argv = {"/bin/bash", RSTAR_PKI_SCRIPT, pki.string()},
                                      .stdin_from = "/dev/null",
                                      .stdout_to = scratch_.path() / "pki.out",
                                      .stderr_to = scratch_.path() / "pki.err"});
      ASSERT_TRUE(make.started()) << make.error();
      const auto done = make.wait_for(kWait);
      ASSERT_TRUE(done && done->shell_code() == 0) << make.err();
      client_identity_ = pki / "client";
      server_process_.emplace(rstar::test::ChildOptions{
          .argv = {RSTAR_SERVER_BINARY, "--domain", std::to_string(domain_), "--partition",
                   partition_, "--workers", "1", "--status-period-ms", "50", "--server-id",
                   o.server_id, "--security", (pki / "server").string(), "--log-level", "warn",
                   "--max-maps-per-client", std::to_string(o.max_maps_per_client)},
          .stdin_from = "/dev/null",
          .stdout_to = scratch_.path() / "server.out",
          .stderr_to = scratch_.path() / "server.err"});
      ASSERT_TRUE(server_process_->started()) << server_process_->error();
    } else {
      server_.emplace(o);
      server_->start();
    }
    client::ClientOptions c;
    c.domain = domain_;
    c.partitions = {partition_};
    c.security_dir = client_identity_;
    robot_.emplace(c);
    ASSERT_TRUE(robot_->wait_for_server(kPatience));
  }

  /// The server's status once `done(info)` holds (secure mode: read over DDS), or a failure.
  template <class Done>
  std::optional<client::ServerInfo> status_when(Done done) {
    const auto deadline = std::chrono::steady_clock::now() + kPatience;
    while (std::chrono::steady_clock::now() < deadline) {
      for (const client::ServerInfo& s : robot_->servers())
        if (done(s)) return s;
      std::this_thread::sleep_for(20ms);  // the poll interval of the wait
    }
    ADD_FAILURE() << "the server's status never showed what was waited for";
    return std::nullopt;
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
        child.wait_for(std::chrono::duration_cast<std::chrono::milliseconds>(4 * kPatience));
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

  bool secure_ = false;
  rstar::test::TempDir scratch_;
  std::optional<rstar::test::ChildProcess> server_process_;
  std::filesystem::path client_identity_;
  int children_ = 0;
  std::string partition_ = test::unique_partition();
  std::uint32_t domain_ = 0;
  std::optional<Server> server_;
  std::optional<client::Client> robot_;
};

// The issue's first attack: a participant reads the robot's writer GUID from discovery and sends
// requests with it and the robot's next ids, on an open grid of its own, while the workers are
// busy (paused here), so that they are still queued when the robot's own requests arrive. Each is
// refused to the attacker (forbidden, never planned, never answered to the robot), the
// attacker's honest request is served, and the robot's requests with those ids are planned on
// its own grid, not taken for duplicates of the forged ones.
TEST_F(Trust, ARequestWithAnotherParticipantsClientIdIsRefusedToItsSenderAndNeverPlanned) {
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
  const auto status = attack.wait_for(kWait * 4);
  ASSERT_TRUE(status && status->shell_code() == 0) << attack.err();
  const auto kv = parse(attack.out());
  EXPECT_EQ(as_int(kv, "forbidden"), kForged);
  EXPECT_EQ(as_int(kv, "ok"), 1);  // its own request, with its own id
  EXPECT_EQ(server_->counters().forbidden, static_cast<std::uint64_t>(kForged));
  EXPECT_EQ(server_->counters().duplicates, 0u);
  EXPECT_EQ(robot_->dropped_replies(), 0u);  // the robot saw no reply it did not ask for
}

// The issue's second attack: cancels with the robot's client id, sent before its requests (a
// cancel "in advance") and while they wait in the queue. None of them stops the robot's work;
// each is refused to the attacker and counted.
TEST_F(Trust, ACancelFromAnotherParticipantNeitherStopsNorPreCancelsTheRobotsRequests) {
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

// The issue's fourth attack and the map half of the first: another participant publishes the
// robot's map id (an open grid) and 200 maps of its own. The robot's map stays the robot's, the
// attacker holds no more than its quota, and the robot can still publish a new map.
TEST_F(Trust, AnotherParticipantNeitherReplacesTheRobotsMapNorHoldsEveryMapSlot) {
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

// The server-wide memory budget (issue 14, item 3): with room for a few inline grids besides a
// workspace, requests past it are answered busy, one that could never fit grid_too_large, and
// what was accepted is planned once the workers resume. The committed figure never passes the
// budget. (Domain 186.)
TEST(Budget, RequestsPastTheMemoryBudgetAreBusyAndOneThatNeverFitsIsTooLarge) {
  ServerOptions o;
  o.domain = kDomain + 6;
  const std::string partition = test::unique_partition();
  o.partitions = {partition};
  o.workers = 1;
  o.status_period = 50ms;
  o.server_id = "budget-" + std::to_string(::getpid());
  // An idle worker keeps 64 MiB; a 1000 x 1000 request reserves ~1 MiB of grid and a workspace
  // of 64 B per padded cell + 64 MiB (~128 MiB, counted once: one worker). 200 MiB leave room for
  // ~7 such grids queued.
  o.max_memory = std::uint64_t{200} << 20;
  Server server(o);
  server.start();
  client::ClientOptions c;
  c.domain = o.domain;
  c.partitions = {partition};
  client::Client robot(c);
  ASSERT_TRUE(robot.wait_for_server(kPatience));

  core::Grid grid(1000, 1000);
  client::Request r;
  r.query.start = {0, 0};
  r.query.goal = {999, 999};
  r.query.algorithm = core::Algorithm::astar;
  r.grid = grid;
  server.pause_workers(true);
  constexpr int kSent = 20;
  std::vector<std::future<client::Result>> results;
  for (int i = 0; i < kSent; ++i)
    results.push_back(robot.plan_async(r));
  ASSERT_TRUE(server.wait_until(
      [&](const ServerCounters& k) { return k.received == static_cast<std::uint64_t>(kSent); },
      kWait));
  const ServerCounters held = server.counters();
  EXPECT_LE(held.memory_in_use, held.memory_budget);
  EXPECT_EQ(held.memory_budget, o.max_memory);
  // Exactly as many as fit: the budget less what the idle worker keeps (64 MiB) and one
  // workspace reservation, in padded grids.
  const std::uint64_t grid_bytes = 1002u * 1002u;
  const std::uint64_t workspace = core::Engine::workspace_bound(1000, 1000);
  const std::uint64_t fit = (o.max_memory - (std::uint64_t{64} << 20) - workspace) / grid_bytes;
  ASSERT_GE(fit, 1u);
  ASSERT_LT(fit, static_cast<std::uint64_t>(kSent));
  EXPECT_EQ(held.queue_depth, fit);
  EXPECT_EQ(held.queue_depth + held.busy, static_cast<std::uint64_t>(kSent));
  server.pause_workers(false);
  int ok = 0, busy = 0;
  for (auto& f : results) {
    const client::Result res = f.get();
    if (res.status == client::Status::ok) {
      ++ok;
    } else {
      EXPECT_EQ(res.status, client::Status::busy) << res.message;
      EXPECT_NE(res.message.find("memory budget"), std::string::npos) << res.message;
      ++busy;
    }
  }
  EXPECT_EQ(ok, static_cast<int>(held.queue_depth));
  EXPECT_EQ(busy, static_cast<int>(held.busy));
  // Once they are done, the budget has room again.
  EXPECT_EQ(robot.plan(r).status, client::Status::ok);
  // A 4096 x 4096 grid needs over 1 GiB of workspace: never within 200 MiB.
  client::Request huge = r;
  huge.grid = core::Grid(4096, 4096);
  const client::Result too_large = robot.plan(huge);
  EXPECT_EQ(too_large.status, client::Status::grid_too_large) << too_large.message;
  EXPECT_NE(too_large.message.find("memory budget"), std::string::npos) << too_large.message;
  // Transit: this client's and the server's clocks are one host's.
  EXPECT_GT(too_large.transit.count(), 0);
  std::printf("a 4096 x 4096 inline grid: %lld us in transit, refused in %lld us end to end\n",
              static_cast<long long>(too_large.transit.count()),
              static_cast<long long>(too_large.latency.count()));
}

// Bounded work per request, seen from outside (issue 14, item 2): the issue's exhausting request
// (WA* with weight 1000 on a 4096 x 4096 grid with a long wall, timeout 3000 ms) against the
// rstar-server binary. Its reply comes by its timeout (the server's planning stops at the
// deadline: its queue wait plus its planning time stay within the timeout + 50 ms), and within a
// second of the reply the server's RSS is back within 64 MiB of what it was before. RSS is
// judged in release and ASan builds (the server started without ASan's quarantine, which keeps
// what is freed), and only printed under TSan (its shadow keeps it). Under ASan the bound is the
// release build's: the server's RSS, up to ~60 MB over right after the reply, was back at what
// it was before within 250 ms (tests/README.md, "RSS bounds"). (Domain 187.)
TEST(Bounded, TheExhaustingRequestOfTheIssueEndsByItsTimeoutAndLeavesNoMemoryBehind) {
  const std::string partition = test::unique_partition();
  const std::uint32_t domain = kDomain + 7;
  rstar::test::children_keep_no_quarantine();  // its RSS judged under ASan too
  rstar::test::ChildProcess server(
      {.argv = {RSTAR_SERVER_BINARY, "--domain", std::to_string(domain), "--partition", partition,
                "--workers", "1", "--log-level", "warn"}});
  ASSERT_TRUE(server.started()) << server.error();
  client::ClientOptions c;
  c.domain = domain;
  c.partitions = {partition};
  client::Client robot(c);
  ASSERT_TRUE(robot.wait_for_server(kPatience));

  constexpr int kSide = 4096;
  core::Grid grid(kSide, kSide);
  for (int y = 0; y < kSide - 1; ++y)  // a wall down the middle, a gap at the far end
    grid.set_blocked({kSide / 2, y}, true);
  client::Request r;
  r.query.start = {kSide / 2 - 50, 8};
  r.query.goal = {kSide / 2 + 50, 8};
  r.query.algorithm = core::Algorithm::wastar;
  r.query.weight = 1000;
  r.grid = grid;
  r.planning_timeout = 3000ms;
  // Warm: one small request first, so the process has its working size.
  client::Request small = r;
  small.grid = core::Grid(64, 64);
  small.query.start = {0, 0};
  small.query.goal = {63, 63};
  ASSERT_EQ(robot.plan(small).status, client::Status::ok);
  const long before_kb = rstar::test::rss_kb(server.pid());
  const client::Result big = robot.plan(r, 60s);
  ASSERT_TRUE(big.status == client::Status::ok || big.status == client::Status::timeout)
      << client::to_string(big.status) << ": " << big.message;
  // The server's own account: queue wait and planning within the timeout + 50 ms.
  EXPECT_LE(big.queue_wait.count() + big.telemetry.time_us, (3000 + 50) * 1000)
      << "queue wait " << big.queue_wait.count() << " us, planning " << big.telemetry.time_us
      << " us";
  long after_kb = rstar::test::rss_kb(server.pid());
  const auto deadline = std::chrono::steady_clock::now() + 1s;
  while (after_kb > before_kb + 64 * 1024 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);  // the poll interval of the wait
    after_kb = rstar::test::rss_kb(server.pid());
  }
  std::printf(
      "exhausting request: %s after %lld us planning, %lld us queued; server RSS %ld kB "
      "before, %ld kB within a second after\n",
      std::string(client::to_string(big.status)).c_str(),
      static_cast<long long>(big.telemetry.time_us), static_cast<long long>(big.queue_wait.count()),
      before_kb, after_kb);
  if (rstar::test::rss_is_judged()) {
    EXPECT_LE(after_kb, before_kb + 64 * 1024);
  }
  server.stop();
}

struct SecureTrust : Trust {
  SecureTrust() { secure_ = true; }
};

// The same attacks by an authenticated participant with the robot's own permissions, against a
// secure server: forged requests refused (its honest one served), cancels in advance refused,
// the robot's map id and the map slots kept. (Domains 183..185.)
TEST_F(SecureTrust, AnAuthenticatedParticipantCannotActForAnother) {
  start(kDomain + 3);
  constexpr int kForged = 20;
  const auto kv = run_attacker("impersonate", {"--count", std::to_string(kForged)});
  EXPECT_EQ(as_int(kv, "forbidden"), kForged);
  EXPECT_EQ(as_int(kv, "ok"), 1);
  // Cancels in advance for the robot's next ids.
  const auto early = run_attacker("cancel", {"--count", "10", "--seconds", "0"});
  EXPECT_EQ(as_int(early, "forbidden"), 10);
  for (int i = 0; i < 3; ++i)
    expect_own_plan(robot_->plan(robot_request()));
  const auto info = status_when([](const client::ServerInfo& s) { return s.forbidden >= 30; });
  ASSERT_TRUE(info);
  EXPECT_EQ(info->forbidden, 30u);
}

TEST_F(SecureTrust, AnAuthenticatedParticipantNeitherReplacesTheRobotsMapNorHoldsEveryMapSlot) {
  ServerOptions o;
  o.max_maps_per_client = 16;
  start(kDomain + 4, o);
  robot_->publish_map("robot-map", 1, walled_grid());
  ASSERT_TRUE(robot_->wait_for_maps(kPatience));
  constexpr int kJunk = 200;
  rstar::test::ChildProcess flood =
      attacker("maps", {"--count", std::to_string(kJunk), "--seconds", "600"});
  ASSERT_TRUE(
      status_when([&](const client::ServerInfo& s) { return s.maps_refused >= 1 + kJunk - 16; }));
  client::Request by_ref = robot_request();
  by_ref.grid = client::MapRef{"robot-map", 0};
  expect_own_plan(robot_->plan(by_ref));
  robot_->publish_map("robot-map-2", 1, walled_grid());
  ASSERT_TRUE(robot_->wait_for_maps(kPatience));
  by_ref.grid = client::MapRef{"robot-map-2", 0};
  expect_own_plan(robot_->plan(by_ref));
  ASSERT_FALSE(flood.poll()) << "the attacker must still be alive: " << flood.err();
  flood.kill();
}

}  // namespace
}  // namespace rstar::server
