// rstar::client against an in-process rstar::server on real Cyclone DDS over loopback: the same
// answers as planning locally, grids inline and by reference, many clients and requests at once,
// deadlines, cancels, busy servers and clean destruction.

#include <gtest/gtest.h>

#include <algorithm>
#include <future>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "client_dds_util.hpp"
#include "rstar/client/client.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/testbed.hpp"

namespace rstar::client {
namespace {

using namespace std::chrono_literals;
using test::client_options;
using test::eventually;
using test::kPatience;
using test::server_options;
using test::start_server;
using test::unique_partition;

constexpr std::uint32_t kDomain = 60;  // test_client uses 60..74 (180..189 are test_trust's)
constexpr auto kWait = std::chrono::duration_cast<std::chrono::milliseconds>(kPatience);

core::TestbedTask testbed(std::int32_t size, std::uint64_t seed) {
  core::TestbedOptions o;
  o.size = size;
  return core::generate_testbed(core::TestbedType::rect, seed, o);
}

core::Query query_for(const core::TestbedTask& task, core::Algorithm algorithm,
                      core::RStarVariant variant, std::uint64_t seed) {
  core::Query q;
  q.start = task.start;
  q.goal = task.goal;
  q.algorithm = algorithm;
  q.variant = variant;
  q.seed = seed;
  return q;
}

void expect_same_answer(const core::PlanResult& local, const Result& remote) {
  ASSERT_TRUE(to_core(remote.status).has_value())
      << to_string(remote.status) << ": " << remote.message;
  EXPECT_EQ(*to_core(remote.status), local.status) << remote.message;
  EXPECT_EQ(remote.message, local.message);
  EXPECT_EQ(remote.path, local.path);
  test::expect_same_telemetry(remote.telemetry, local.telemetry);
}

struct Planner {
  const char* name;
  core::Algorithm algorithm;
  core::RStarVariant variant;
};

class SameAnswer : public ::testing::TestWithParam<Planner> {};

TEST_P(SameAnswer, OverDdsAsLocallyForTheSameRequestAndSeed) {
  const Planner planner = GetParam();
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kDomain, partition));
  Client client(client_options(kDomain, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));

  core::Engine engine;
  for (const std::uint64_t grid_seed : {1u, 2u}) {
    const core::TestbedTask task = testbed(grid_seed == 1 ? 501 : 101, grid_seed);
    for (const std::uint64_t seed : {1u, 7u, 123u}) {
      SCOPED_TRACE("grid seed " + std::to_string(grid_seed) + ", seed " + std::to_string(seed));
      const core::Query q = query_for(task, planner.algorithm, planner.variant, seed);
      const core::PlanResult local = engine.plan(task.grid, q);
      ASSERT_EQ(local.status, core::Status::ok);

      Request as_grid;
      as_grid.query = q;
      as_grid.grid = task.grid;
      const Result remote = client.plan(as_grid, kWait);
      expect_same_answer(local, remote);
      EXPECT_EQ(remote.server_id, server->id());
      EXPECT_GE(remote.latency, std::chrono::microseconds(remote.telemetry.time_us));
      EXPECT_GE(remote.queue_wait.count(), 0);

      // The same grid as occupancy values, unknown cells blocked.
      Request as_values = as_grid;
      OccupancyGrid values = to_occupancy(task.grid);
      std::replace(values.data.begin(), values.data.end(), std::int8_t{100}, std::int8_t{-1});
      as_values.grid = std::move(values);
      expect_same_answer(local, client.plan(as_values, kWait));
    }
  }
  EXPECT_EQ(client.pending(), 0u);
  EXPECT_EQ(client.dropped_replies(), 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Planners, SameAnswer,
    ::testing::Values(Planner{"astar", core::Algorithm::astar, core::RStarVariant::tail_safe},
                      Planner{"wastar", core::Algorithm::wastar, core::RStarVariant::tail_safe},
                      Planner{"rstar_tail_safe", core::Algorithm::rstar,
                              core::RStarVariant::tail_safe},
                      Planner{"rstar_paper", core::Algorithm::rstar, core::RStarVariant::paper}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(Client, PlanningOutcomesOtherThanOkComeBackAsTheyDoLocally) {
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kDomain + 1, partition));
  Client client(client_options(kDomain + 1, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  core::Grid wall(5, 5);
  for (std::int32_t y = 0; y < 5; ++y)
    wall.set_blocked({2, y}, true);
  core::Engine engine;
  for (const core::Cell goal : {core::Cell{4, 4}, core::Cell{2, 2}, core::Cell{9, 9}}) {
    Request r;
    r.query.start = {0, 0};
    r.query.goal = goal;
    r.query.algorithm = core::Algorithm::astar;
    r.grid = wall;
    const Result remote = client.plan(r, kWait);
    const core::PlanResult local = engine.plan(wall, r.query);
    EXPECT_NE(local.status, core::Status::ok);
    expect_same_answer(local, remote);
  }
}

TEST(Client, MapByReferencePlansAsInline) {
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kDomain + 2, partition));
  Client client(client_options(kDomain + 2, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  const core::TestbedTask task = testbed(501, 3);
  client.publish_map("lab", 1, task.grid);

  Request by_ref;
  by_ref.query = query_for(task, core::Algorithm::rstar, core::RStarVariant::tail_safe, 5);
  by_ref.grid = MapRef{"lab", 1};
  const Result r = test::plan_when_map_arrived(client, by_ref);
  Request inline_grid = by_ref;
  inline_grid.grid = task.grid;
  const Result expected = client.plan(inline_grid, kWait);
  ASSERT_EQ(r.status, Status::ok) << r.message;
  EXPECT_EQ(r.path, expected.path);
  test::expect_same_telemetry(r.telemetry, expected.telemetry);

  // Version 0 is the newest; a version the server does not hold is unknown_map.
  by_ref.grid = MapRef{"lab", 0};
  EXPECT_EQ(client.plan(by_ref, kWait).status, Status::ok);
  by_ref.grid = MapRef{"lab", 2};
  const Result missing = client.plan(by_ref, kWait);
  EXPECT_EQ(missing.status, Status::unknown_map);
  EXPECT_FALSE(missing.message.empty());
  EXPECT_FALSE(is_retryable(missing.status));
  EXPECT_FALSE(to_core(missing.status).has_value());
}

TEST(Client, AServerStartedAfterTheMapWasPublishedPlansOnIt) {
  const std::string partition = unique_partition();
  Client client(client_options(kDomain + 3, partition));
  const core::TestbedTask task = testbed(101, 4);
  client.publish_map("yard", 3, task.grid);

  const auto server = start_server(server_options(kDomain + 3, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  Request r;
  r.query = query_for(task, core::Algorithm::astar, core::RStarVariant::tail_safe, 1);
  r.grid = MapRef{"yard", 3};
  const Result result = test::plan_when_map_arrived(client, r);
  ASSERT_EQ(result.status, Status::ok) << result.message;
  core::Engine engine;
  EXPECT_EQ(result.path, engine.plan(task.grid, r.query).path);

  client.withdraw_map("yard");
  ASSERT_TRUE(eventually([&] { return server->counters().maps == 0; }));
  EXPECT_EQ(client.plan(r, kWait).status, Status::unknown_map);
}

// The map topic holds 64 instances (wire::qos::map()). A withdrawn map must give its place back in
// the client's writer and the server's reader, or a client that publishes maps in turn (the
// experiment's --remote) could never publish its 65th. Domain 74 (the experiment's remote tests use
// 227), a partition of its own.
TEST(Client, WithdrawnMapsGiveTheirPlaceBackSoAClientCanPublishMoreThan64InTurn) {
  constexpr std::uint32_t kMapsDomain = 74;
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kMapsDomain, partition));
  Client client(client_options(kMapsDomain, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  const core::TestbedTask task = testbed(33, 5);
  core::Engine engine;
  Request r;
  r.query = query_for(task, core::Algorithm::astar, core::RStarVariant::tail_safe, 1);
  const std::vector<core::Cell> expected = engine.plan(task.grid, r.query).path;
  for (int i = 0; i < 80; ++i) {
    SCOPED_TRACE("map " + std::to_string(i));
    const std::string id = "turn-" + std::to_string(i);
    client.publish_map(id, 1, task.grid);
    r.grid = MapRef{id, 1};
    const Result result = test::plan_when_map_arrived(client, r);
    ASSERT_EQ(result.status, Status::ok) << to_string(result.status) << ": " << result.message;
    EXPECT_EQ(result.path, expected);
    client.withdraw_map(id);
    ASSERT_TRUE(eventually([&] { return server->counters().maps == 0; }));
  }
}

TEST(Client, EightClientsWithFiftyRequestsEachGetExactlyTheirOwnReplies) {
  constexpr int kClients = 8;
  constexpr int kRequests = 50;
  const std::string partition = unique_partition();
  server::ServerOptions so = server_options(kDomain + 4, partition);
  so.queue_capacity = kClients * kRequests;
  const auto server = start_server(so);

  // Half the clients on their own participants, half sharing one.
  Participant shared(kDomain + 4);
  std::vector<std::unique_ptr<Client>> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.push_back(
        c % 2 == 0 ? std::make_unique<Client>(client_options(kDomain + 4, partition))
                   : std::make_unique<Client>(shared, client_options(kDomain + 4, partition)));
  }
  for (auto& c : clients)
    ASSERT_TRUE(c->wait_for_server(kWait));

  const core::TestbedTask task = testbed(64, 5);
  std::vector<core::Cell> goals;
  for (std::int32_t y = 0; y < 64 && goals.size() < kRequests; ++y) {
    for (std::int32_t x = 32; x < 64 && goals.size() < kRequests; x += 3) {
      if (task.grid.is_free({x, y})) goals.push_back({x, y});
    }
  }
  ASSERT_EQ(goals.size(), static_cast<std::size_t>(kRequests));

  // Every client sends from its own thread, all at once.
  struct Sent {
    core::Cell goal;
    std::uint64_t id;
    std::future<Result> result;
  };
  std::vector<std::vector<Sent>> sent(kClients);
  std::vector<std::thread> senders;
  for (int c = 0; c < kClients; ++c) {
    senders.emplace_back([&, c] {
      for (int i = 0; i < kRequests; ++i) {
        Request r;
        r.query.start = task.start;
        r.query.goal = goals[static_cast<std::size_t>((i + 7 * c) % kRequests)];
        r.query.algorithm = core::Algorithm::astar;
        r.grid = task.grid;
        r.id = clients[static_cast<std::size_t>(c)]->new_request_id();
        const std::uint64_t id = r.id;
        sent[static_cast<std::size_t>(c)].push_back(
            {r.query.goal, id,
             clients[static_cast<std::size_t>(c)]->plan_async(std::move(r), kWait)});
      }
    });
  }
  for (auto& t : senders)
    t.join();

  core::Engine engine;
  std::map<std::pair<std::int32_t, std::int32_t>, core::PlanResult> expected;
  for (int c = 0; c < kClients; ++c) {
    std::set<std::uint64_t> ids;
    for (Sent& s : sent[static_cast<std::size_t>(c)]) {
      const Result r = s.result.get();
      ASSERT_EQ(r.status, Status::ok) << to_string(r.status) << ": " << r.message;
      EXPECT_EQ(r.request_id, s.id);
      EXPECT_TRUE(ids.insert(r.request_id).second);
      // The reply is the answer to this request, not to a neighbour's.
      auto key = std::make_pair(s.goal.x, s.goal.y);
      if (!expected.contains(key)) {
        core::Query q;
        q.start = task.start;
        q.goal = s.goal;
        q.algorithm = core::Algorithm::astar;
        expected.emplace(key, engine.plan(task.grid, q));
      }
      EXPECT_EQ(r.path, expected.at(key).path);
    }
    EXPECT_EQ(clients[static_cast<std::size_t>(c)]->pending(), 0u);
  }
  // Each reply once: every one the server sent reached only the client waiting for it.
  // The server counts a reply after writing it, so its count may trail the client by a moment.
  const auto all = static_cast<std::uint64_t>(kClients * kRequests);
  EXPECT_TRUE(eventually([&] { return server->counters().replied >= all; }));
  EXPECT_EQ(server->counters().replied, all);
  for (auto& c : clients)
    EXPECT_EQ(c->dropped_replies(), 0u);
}

TEST(Client, WithoutAServerARequestEndsNoServerWithinItsDeadline) {
  Client client(client_options(kDomain + 5, unique_partition()));
  EXPECT_FALSE(client.wait_for_server(50ms));
  EXPECT_EQ(client.matched_servers(), 0u);
  Request r;
  r.grid = core::Grid(8, 8);
  r.query.goal = {7, 7};
  const auto start = std::chrono::steady_clock::now();
  const Result result = client.plan(r, 300ms);
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(result.status, Status::no_server);
  EXPECT_NE(result.message.find("no rstar server"), std::string::npos) << result.message;
  EXPECT_TRUE(is_retryable(result.status));
  EXPECT_GE(took, 300ms);
  EXPECT_LT(took, kPatience);
  EXPECT_GE(result.latency, 300ms);
  EXPECT_EQ(client.pending(), 0u);
  EXPECT_TRUE(client.servers().empty());
}

TEST(Client, ARequestSentBeforeTheServerStartsIsSentWhenItAppears) {
  const std::string partition = unique_partition();
  Client client(client_options(kDomain + 6, partition));
  Request r;
  r.grid = core::Grid(8, 8);
  r.query.goal = {7, 7};
  r.query.algorithm = core::Algorithm::astar;
  std::future<Result> early = client.plan_async(r, kWait);
  EXPECT_EQ(client.pending(), 1u);
  const auto server = start_server(server_options(kDomain + 6, partition));
  const Result result = early.get();
  EXPECT_EQ(result.status, Status::ok) << result.message;
  EXPECT_EQ(result.path.size(), 8u);
  EXPECT_EQ(client.pending(), 0u);
}

TEST(Client, ATimedOutRequestLeavesNothingBehindAndItsLateReplyIsDropped) {
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kDomain + 7, partition));
  server->pause_workers(true);
  Client client(client_options(kDomain + 7, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  Request r;
  r.grid = core::Grid(8, 8);
  r.query.goal = {7, 7};
  r.planning_timeout = 60s;
  const Result result = client.plan(r, 200ms);
  EXPECT_EQ(result.status, Status::lost);
  EXPECT_NE(result.message.find("no reply within 200 ms"), std::string::npos) << result.message;
  EXPECT_GE(result.latency, 200ms);
  EXPECT_EQ(client.pending(), 0u);
  // The client cancelled it on the server, whose cancelled reply comes too late and is dropped.
  ASSERT_TRUE(eventually([&] { return client.dropped_replies() == 1; }));
  EXPECT_EQ(server->counters().cancelled, 1u);
  EXPECT_EQ(client.pending(), 0u);
}

TEST(Client, CancelEndsAQueuedRequestCancelled) {
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kDomain + 8, partition));
  server->pause_workers(true);
  Client client(client_options(kDomain + 8, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  Request r;
  r.grid = core::Grid(8, 8);
  r.query.goal = {7, 7};
  r.id = client.new_request_id();
  std::future<Result> f = client.plan_async(r, kWait);
  ASSERT_TRUE(eventually([&] { return server->counters().queue_depth == 1; }));
  client.cancel(r.id);
  const Result result = f.get();
  EXPECT_EQ(result.status, Status::cancelled);
  EXPECT_EQ(result.request_id, r.id);
  EXPECT_EQ(result.server_id, server->id());
  // The same id may be used again once it is no longer in flight; not while it is.
  // (The workers stay paused until the duplicate was refused: a fast reply would free the id.)
  std::future<Result> again = client.plan_async(r, kWait);
  EXPECT_THROW((void)client.plan_async(r, kWait), std::invalid_argument);
  server->pause_workers(false);
  EXPECT_EQ(again.get().status, Status::ok);
  client.cancel(12345);  // not in flight: nothing happens
}

TEST(Client, AFullQueueAnswersBusy) {
  const std::string partition = unique_partition();
  server::ServerOptions so = server_options(kDomain + 9, partition, 1);
  so.queue_capacity = 1;
  const auto server = start_server(so);
  server->pause_workers(true);
  Client client(client_options(kDomain + 9, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  Request r;
  r.grid = core::Grid(8, 8);
  r.query.goal = {7, 7};
  std::future<Result> queued = client.plan_async(r, kWait);
  ASSERT_TRUE(eventually([&] { return server->counters().queue_depth == 1; }));
  const Result busy = client.plan(r, kWait);
  EXPECT_EQ(busy.status, Status::busy);
  EXPECT_TRUE(is_retryable(busy.status));
  server->pause_workers(false);
  EXPECT_EQ(queued.get().status, Status::ok);
}

// A server that takes no request for a while (its intake stalls; here it is paused) lets its
// reader and then the client's writer fill, and the next writes time out. With no other server to
// take them they are written to the same one again, within the client's write patience (5 s), so
// that every request is planned once it takes requests again, none ends BUSY.
TEST(Client, WritesThatTimeOutOnTheOnlyServerAreTriedAgainRatherThanEndedBusy) {
  const std::string partition = unique_partition();
  server::ServerOptions so = server_options(kDomain + 13, partition, 1);
  so.queue_capacity = 512;
  const auto server = start_server(so);
  Client client(client_options(kDomain + 13, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  Request r;
  r.grid = core::Grid(8, 8);
  r.query.goal = {7, 7};
  ASSERT_EQ(client.plan(r, kWait).status, Status::ok);  // the route to the server is in use

  server->pause_intake(true);
  // The reader holds 32, the writer 32 more: the rest block, time out after 1 s, and are tried
  // again; intake resumes once the client has written one again (a fixed pause raced the 5 s
  // patience on a loaded machine).
  constexpr int kRequests = 80;
  std::thread resume([&] {
    EXPECT_TRUE(eventually([&] { return client.rewritten_requests() > 0; }))
        << "no write timed out while intake was paused";
    server->pause_intake(false);
  });
  std::vector<std::future<Result>> results;
  for (int i = 0; i < kRequests; ++i)
    results.push_back(client.plan_async(r, kWait));
  resume.join();
  int ok = 0;
  for (auto& f : results) {
    const Result got = f.get();
    EXPECT_EQ(got.status, Status::ok) << got.message;
    ok += got.ok() ? 1 : 0;
  }
  EXPECT_EQ(ok, kRequests);
  EXPECT_EQ(server->counters().received, kRequests + 1u) << "each request written once";
}

TEST(Client, DestroyingTheClientCompletesItsOutstandingRequests) {
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kDomain + 10, partition));
  server->pause_workers(true);
  std::vector<std::future<Result>> futures;
  {
    Client client(client_options(kDomain + 10, partition));
    ASSERT_TRUE(client.wait_for_server(kWait));
    Request r;
    r.grid = core::Grid(8, 8);
    r.query.goal = {7, 7};
    for (int i = 0; i < 3; ++i)
      futures.push_back(client.plan_async(r, kWait));
    ASSERT_TRUE(eventually([&] { return server->counters().queue_depth == 3; }));
  }
  for (auto& f : futures) {
    ASSERT_EQ(f.wait_for(0s), std::future_status::ready);
    const Result r = f.get();
    EXPECT_EQ(r.status, Status::cancelled);
    EXPECT_NE(r.message.find("destroyed"), std::string::npos);
  }
  // And the servers were told: the queued requests go away.
  EXPECT_TRUE(eventually([&] { return server->counters().cancelled == 3; }));
}

TEST(Client, ServersListsTheRunningServerWithItsFigures) {
  const std::string partition = unique_partition();
  server::ServerOptions so = server_options(kDomain + 11, partition, 2);
  so.queue_capacity = 17;
  so.max_cells = 1'000'000;
  so.server_id = "test-server-a";
  auto server = start_server(so);
  Client client(client_options(kDomain + 11, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  EXPECT_EQ(client.matched_servers(), 1u);
  const std::vector<ServerInfo> servers = client.servers(kWait);
  ASSERT_EQ(servers.size(), 1u);
  EXPECT_EQ(servers[0].id, "test-server-a");
  EXPECT_EQ(servers[0].workers, 2u);
  EXPECT_EQ(servers[0].queue_capacity, 17u);
  EXPECT_EQ(servers[0].max_cells, 1'000'000u);
  EXPECT_GT(servers[0].pid, 0u);
  EXPECT_FALSE(servers[0].version.empty());
  EXPECT_GT(servers[0].updated_ns, 0);

  // A stopped server leaves the list.
  server->request_stop();
  server->wait();
  server.reset();
  ASSERT_TRUE(eventually([&] { return client.servers().empty(); }));
}

TEST(Client, WhatTheWireCannotCarryIsRefusedBeforeSending) {
  Client client(client_options(kDomain + 12, unique_partition()));
  Request r;
  r.query.goal = {1, 1};
  OccupancyGrid huge;
  huge.width = 4097;
  huge.height = 4096;
  r.grid = huge;
  EXPECT_EQ(client.plan(r, 1s).status, Status::grid_too_large);
  r.grid = MapRef{std::string(300, 'm'), 0};
  EXPECT_EQ(client.plan(r, 1s).status, Status::malformed);
  r.grid = core::Grid();
  EXPECT_EQ(client.plan(r, 1s).status, Status::malformed);
  r.grid = core::Grid(4, 4);
  r.query.costs = core::CostModel{10, 14, 2};
  EXPECT_THROW((void)client.plan(r, 1s), std::invalid_argument);
  EXPECT_THROW(client.publish_map("", 1, core::Grid(2, 2)), std::invalid_argument);
  EXPECT_THROW(client.publish_map("m", 0, core::Grid(2, 2)), std::invalid_argument);
  EXPECT_EQ(client.pending(), 0u);
}

TEST(Client, StatusNamesAndRetryability) {
  EXPECT_EQ(to_string(Status::ok), "ok");
  EXPECT_EQ(to_string(Status::internal), "internal");
  EXPECT_EQ(to_string(Status::no_server), "no_server");
  EXPECT_EQ(to_string(Status::lost), "lost");
  EXPECT_EQ(to_core(Status::invalid_params), core::Status::invalid_params);
  EXPECT_EQ(to_core(Status::busy), std::nullopt);
  EXPECT_TRUE(is_retryable(Status::shutting_down));
  EXPECT_FALSE(is_retryable(Status::malformed));
  const OccupancyGrid values = to_occupancy(testbed(31, 1).grid);
  EXPECT_EQ(values.data.size(), 31u * 31u);
  EXPECT_TRUE(std::all_of(values.data.begin(), values.data.end(),
                          [](std::int8_t v) { return v == 0 || v == 100; }));
}

}  // namespace
}  // namespace rstar::client
