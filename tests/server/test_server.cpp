// The server in-process, driven through the wire endpoints on real Cyclone DDS over loopback.
// Each test has its own domain (140..164) and a partition unique to its process. Waits are
// bounded and event-driven (reply / status waitsets, Server::wait_until); nothing sleeps but the
// client that is slow on purpose.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "rstar/core/planner.hpp"
#include "rstar/core/testbed.hpp"
#include "rstar/server/server.hpp"
#include "rstar/wire/convert.hpp"
#include "server_test_util.hpp"

namespace rstar::server {
namespace {

using namespace std::chrono_literals;
using test::kPatience;
using test::TestClient;
using ::testing::HasSubstr;
using wire::StatusCode;

constexpr std::uint32_t kDomain = 140;  // test_server uses 140..164
constexpr auto kWait = std::chrono::duration_cast<std::chrono::milliseconds>(kPatience);

ServerOptions options_for(std::uint32_t domain, const std::string& partition) {
  ServerOptions o;
  o.domain = domain;
  o.partitions = {partition};
  o.workers = 1;
  o.status_period = 50ms;
  if (domain != 0)
    o.server_id = "test-" + std::to_string(::getpid()) + "-" + std::to_string(domain);
  return o;
}

/// A server and a client that has matched it.
struct Harness {
  Harness(std::uint32_t domain, ServerOptions options)
      : partition(test::unique_partition()),
        server([&] {
          options.domain = domain;
          options.partitions = {partition};
          if (options.server_id.empty()) {
            options.server_id = "test-" + std::to_string(::getpid()) + "-" + std::to_string(domain);
          }
          return options;
        }()),
        client(domain, partition) {
    server.start();
    connected = client.connect();
  }
  explicit Harness(std::uint32_t domain)
      : Harness(domain, options_for(domain, test::unique_partition())) {}

  std::string partition;
  Server server;
  TestClient client;
  bool connected = false;
};

/// What core::Engine says for the same request, as the server would build it.
core::PlanResult engine_result(const wire::PlanRequestMsg& request) {
  const auto job = wire::to_job(request);
  EXPECT_TRUE(job.ok()) << job.problem().message;
  core::Engine engine;
  return engine.plan(*job->grid, job->query);
}

void expect_same_plan(const wire::PlanReplyMsg& reply, const core::PlanResult& expected) {
  EXPECT_EQ(reply.status, wire::to_wire(expected.status)) << reply.message;
  EXPECT_EQ(reply.path, expected.path);
  const core::Telemetry& a = reply.telemetry;
  const core::Telemetry& b = expected.telemetry;
  EXPECT_EQ(a.cells, b.cells);
  EXPECT_EQ(a.expansions, b.expansions);
  EXPECT_EQ(a.local_searches, b.local_searches);
  EXPECT_EQ(a.avoid_labels, b.avoid_labels);
  EXPECT_EQ(a.local_expansions, b.local_expansions);
  EXPECT_EQ(a.local_peak_cells, b.local_peak_cells);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.length, b.length);
  EXPECT_EQ(a.weight, b.weight);
  EXPECT_EQ(a.rstar.k, b.rstar.k);
  EXPECT_EQ(a.rstar.delta, b.rstar.delta);
  EXPECT_EQ(a.rstar.radius_cells, b.rstar.radius_cells);
  EXPECT_EQ(a.rstar.m, b.rstar.m);
  EXPECT_EQ(a.seed, b.seed);
}

TEST(Server, InlineRequestsGetTheEnginesPathAndTelemetry) {
  Harness h(kDomain);
  ASSERT_TRUE(h.connected);
  const core::TestbedTask task = core::generate_testbed(core::TestbedType::rect, 3, {.size = 101});
  struct Case {
    core::Algorithm algorithm;
    core::RStarVariant variant;
    std::uint64_t seed;
  };
  const std::vector<Case> cases = {{core::Algorithm::astar, core::RStarVariant::tail_safe, 1},
                                   {core::Algorithm::wastar, core::RStarVariant::tail_safe, 1},
                                   {core::Algorithm::rstar, core::RStarVariant::tail_safe, 7},
                                   {core::Algorithm::rstar, core::RStarVariant::tail_safe, 8},
                                   {core::Algorithm::rstar, core::RStarVariant::paper, 7}};
  std::vector<wire::PlanRequestMsg> sent;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    core::Query q;
    q.start = task.start;
    q.goal = task.goal;
    q.algorithm = cases[i].algorithm;
    q.variant = cases[i].variant;
    q.seed = cases[i].seed;
    sent.push_back(wire::to_request(q, wire::to_occupancy(task.grid), 100 + i));
    h.client.send(sent.back());
  }
  ASSERT_TRUE(h.client.await_replies(cases.size()));
  for (const auto& request : sent) {
    const auto reply = h.client.reply_to(request.request_id);
    ASSERT_TRUE(reply);
    SCOPED_TRACE("request " + std::to_string(request.request_id));
    EXPECT_EQ(reply->status, StatusCode::ok) << reply->message;
    expect_same_plan(*reply, engine_result(request));
    EXPECT_EQ(reply->client_id, h.client.id());
    EXPECT_EQ(reply->server_id, h.server.id());
    EXPECT_GE(reply->queue_wait_us, 0);
  }
  const ServerCounters c = h.server.counters();
  EXPECT_EQ(c.received, cases.size());
  EXPECT_EQ(c.served, cases.size());
  EXPECT_EQ(c.ok, cases.size());
  EXPECT_EQ(c.rejected, 0u);
}

TEST(Server, MapsByReference) {
  Harness h(kDomain + 1);
  ASSERT_TRUE(h.connected);
  const core::Grid grid = test::small_grid();
  h.client.publish({"lab", 1, wire::to_occupancy(grid)});
  ASSERT_TRUE(h.server.wait_until([](const ServerCounters& c) { return c.maps == 1; }, kWait));

  core::Query q;
  q.start = {2, 2};
  q.goal = {29, 3};
  q.algorithm = core::Algorithm::astar;
  h.client.send(wire::to_request(q, wire::MapRefMsg{"lab", 0}, 1));   // the newest held
  h.client.send(wire::to_request(q, wire::MapRefMsg{"lab", 1}, 2));   // exactly version 1
  h.client.send(wire::to_request(q, wire::MapRefMsg{"lab", 2}, 3));   // not held
  h.client.send(wire::to_request(q, wire::MapRefMsg{"yard", 0}, 4));  // no such map
  ASSERT_TRUE(h.client.await_replies(4));
  core::Engine engine;
  const core::PlanResult expected = engine.plan(grid, q);
  ASSERT_EQ(expected.status, core::Status::ok);
  for (std::uint64_t id : {1, 2}) {
    const auto reply = h.client.reply_to(id);
    ASSERT_TRUE(reply);
    expect_same_plan(*reply, expected);
  }
  const auto wrong_version = h.client.reply_to(3);
  EXPECT_EQ(wrong_version->status, StatusCode::unknown_map);
  EXPECT_THAT(wrong_version->message, HasSubstr("'lab' version 2"));
  EXPECT_THAT(wrong_version->message, HasSubstr("holds version 1"));
  const auto unknown = h.client.reply_to(4);
  EXPECT_EQ(unknown->status, StatusCode::unknown_map);
  EXPECT_THAT(unknown->message, HasSubstr("no map 'yard'"));
  EXPECT_THAT(unknown->message, HasSubstr("'lab' version 1"));

  // Withdrawn: requests for it are refused again.
  h.client.withdraw("lab");
  ASSERT_TRUE(h.server.wait_until([](const ServerCounters& c) { return c.maps == 0; }, kWait));
  h.client.send(wire::to_request(q, wire::MapRefMsg{"lab", 0}, 5));
  const auto gone = h.client.reply_to(5);
  ASSERT_TRUE(gone);
  EXPECT_EQ(gone->status, StatusCode::unknown_map);
  EXPECT_THAT(gone->message, HasSubstr("holds no maps"));
}

// A robot that publishes a map and at once asks for a plan on it is answered on that map: the
// request listener holds what the map topic brought before it looks the request's map up. DDS
// does not order samples of two writers (a map's fragment resent, a delivery queue), so a few of
// the 20 may still find the map not there yet; without the listener's look at the map topic first,
// every one did.
// Discovery is per endpoint: the server can hold a client's request before it has matched that
// client's reply reader. An intake reply (here: unknown map, refused at once) written then would
// reach no one; the server parks it, up to 500 ms, until the reader is matched.
TEST(Server, AReplyMadeAtIntakeWaitsForItsClientsReaderToBeMatched) {
  const std::string partition = test::unique_partition();
  constexpr std::uint32_t domain = kDomain + 20;
  Server server(options_for(domain, partition));
  server.start();
  const wire::EndpointOptions where = test::in_partition(partition);
  wire::dds::Participant participant(domain);
  wire::RequestWriter requests(participant, where);
  ASSERT_TRUE(requests.wait_for_readers(1, kPatience));
  wire::PlanRequestMsg msg = wire::to_request(core::Query{}, wire::MapRefMsg{"no-such-map", 0}, 0);
  msg.request_id = 1;
  requests.write(msg);
  // The reply reader comes only once the refusal is made (a fixed pause could end before the
  // server took the request, and then nothing would have been parked): a reply written at once
  // would have gone to no one.
  ASSERT_TRUE(
      server.wait_until([](const ServerCounters& c) { return c.rejected == 1; }, kPatience));
  EXPECT_EQ(server.counters().replied, 0u) << "written before its client's reader existed";
  wire::ReplyReader replies(participant, test::for_client(where, requests.guid()));
  wire::dds::WaitSet waitset(participant);
  waitset.attach(replies.condition(), 1);
  std::vector<wire::Received<wire::PlanReplyMsg>> got;
  for (auto until = std::chrono::steady_clock::now() + 5s;
       got.empty() && std::chrono::steady_clock::now() < until;) {
    waitset.wait(100ms);
    replies.take(got);
  }
  ASSERT_EQ(got.size(), 1u) << "the refusal was written before its reader was matched, to no one";
  EXPECT_EQ(got[0].msg.request_id, 1u);
  EXPECT_EQ(got[0].msg.status, StatusCode::unknown_map) << got[0].msg.message;
  server.request_stop();
  server.wait();
}

TEST(Server, ARequestSentRightAfterItsMapIsPlannedOnIt) {
  Harness h(kDomain + 19);
  ASSERT_TRUE(h.connected);
  const core::Grid grid = test::small_grid();
  core::Query q;
  q.start = {2, 2};
  q.goal = {29, 3};
  q.algorithm = core::Algorithm::astar;
  constexpr std::uint32_t kMaps = 20;
  std::uint32_t planned = 0;
  for (std::uint32_t version = 1; version <= kMaps; ++version) {
    h.client.publish({"lab", version, wire::to_occupancy(grid)});
    h.client.send(wire::to_request(q, wire::MapRefMsg{"lab", version}, version));
    const auto reply = h.client.reply_to(version);
    ASSERT_TRUE(reply);
    if (reply->status == StatusCode::ok) {
      ++planned;
    } else {
      EXPECT_EQ(reply->status, StatusCode::unknown_map) << reply->message;
    }
  }
  std::printf("planned on the map just published: %u of %u\n", planned, kMaps);
  EXPECT_GE(planned, kMaps * 3 / 4);
}

TEST(Server, ServerStartedAfterTheMapWasPublishedHasIt) {
  const std::string partition = test::unique_partition();
  constexpr std::uint32_t domain = kDomain + 2;
  TestClient client(domain, partition);
  const core::Grid grid = test::small_grid();
  client.publish({"late", 4, wire::to_occupancy(grid)});

  Server server(options_for(domain, partition));
  server.start();
  ASSERT_TRUE(client.connect());
  ASSERT_TRUE(server.wait_until([](const ServerCounters& c) { return c.maps == 1; }, kWait));
  core::Query q;
  q.start = {2, 2};
  q.goal = {29, 3};
  client.send(wire::to_request(q, wire::MapRefMsg{"late", 4}, 1));
  const auto reply = client.reply_to(1);
  ASSERT_TRUE(reply);
  core::Engine engine;
  expect_same_plan(*reply, engine.plan(grid, q));
}

TEST(Server, AFullQueueAnswersBusyAndEveryRequestExactlyOnce) {
  ServerOptions o;
  o.workers = 1;
  o.queue_capacity = 2;
  Harness h(kDomain + 3, o);
  ASSERT_TRUE(h.connected);
  h.server.pause_workers(true);  // nothing leaves the queue: the burst fills it deterministically
  constexpr std::uint64_t kBurst = 6;
  for (std::uint64_t id = 1; id <= kBurst; ++id)
    h.client.send(test::quick_request(id));
  // One writer's requests are taken in order: 1 and 2 are queued, the rest answered at once.
  ASSERT_TRUE(h.client.await_replies(kBurst - 2));
  for (std::uint64_t id = 3; id <= kBurst; ++id) {
    const auto reply = h.client.reply_to(id);
    ASSERT_TRUE(reply);
    EXPECT_EQ(reply->status, StatusCode::busy) << reply->message;
    EXPECT_TRUE(wire::is_retryable(reply->status));
    EXPECT_THAT(reply->message, HasSubstr("queue full"));
  }
  EXPECT_EQ(h.server.counters().queue_depth, 2u);
  h.server.pause_workers(false);
  ASSERT_TRUE(h.client.await_replies(kBurst));
  for (std::uint64_t id : {1, 2})
    EXPECT_EQ(h.client.reply_to(id)->status, StatusCode::ok);

  h.server.request_stop();
  h.server.wait();
  const ServerCounters c = h.server.counters();
  EXPECT_EQ(c.received, kBurst);
  EXPECT_EQ(c.replied, kBurst);
  EXPECT_EQ(c.busy, kBurst - 2);
  EXPECT_EQ(c.rejected, kBurst - 2);
  EXPECT_EQ(c.served, 2u);
  const auto counts = h.client.reply_counts();
  ASSERT_EQ(counts.size(), kBurst);
  for (const auto& [id, n] : counts)
    EXPECT_EQ(n, 1) << "request " << id;
}

TEST(Server, AShortTimeoutTimesOutWhilePlanning) {
  Harness h(kDomain + 4);
  ASSERT_TRUE(h.connected);
  // Warm the worker: its first query on a 2048² grid grows the workspace, which takes a while
  // and is not interrupted; afterwards the deadline is met inside the search.
  h.client.send(test::slow_request(1));
  ASSERT_TRUE(h.server.wait_until([](const ServerCounters& c) { return c.in_flight == 1; }, kWait));
  h.client.cancel(1);
  ASSERT_TRUE(h.client.reply_to(1));
  // The budget must lie past the conversion of the grid (it counts: the deadline runs from
  // arrival) and short of the search. Both depend on the build and the machine (release: a few ms
  // and about a second; ASan finished the search within 3 s; TSan converts for over 300 ms), so
  // budgets are tried in turn until one ends inside the search. Each miss says which side it fell
  // on: "passed while queued" (too short) or a finished search (too long). TSan on a loaded
  // machine (tests/flake_rate.sh) took over 2.4 s to convert, hence the longer budgets last.
  std::optional<wire::PlanReplyMsg> reply;
  std::uint32_t budget_ms = 0;
  std::uint64_t id = 2;
  std::string misses;
  for (const std::uint32_t budget : {300u, 150u, 600u, 75u, 1200u, 40u, 2400u, 4800u, 9600u}) {
    wire::PlanRequestMsg request = test::slow_request(id);
    request.timeout_ms = budget;
    h.client.send(request);
    reply = h.client.reply_to(id++);
    ASSERT_TRUE(reply);
    budget_ms = budget;
    if (reply->status == StatusCode::timeout && reply->telemetry.expansions > 0) break;
    misses += std::to_string(budget) + " ms: " + reply->message + "\n";
  }
  EXPECT_EQ(reply->status, StatusCode::timeout) << misses << reply->message;
  EXPECT_THAT(reply->message,
              HasSubstr("deadline of " + std::to_string(budget_ms) + " ms reached"));
  EXPECT_THAT(reply->message, HasSubstr("of planning"));
  EXPECT_GT(reply->telemetry.expansions, 0u);
  EXPECT_TRUE(reply->path.empty());
}

TEST(Server, ARequestThatExpiresInTheQueueIsAnsweredTimeoutWithoutPlanning) {
  Harness h(kDomain + 5);
  ASSERT_TRUE(h.connected);
  h.server.pause_workers(true);
  wire::PlanRequestMsg request = test::quick_request(1);
  request.timeout_ms = 20;
  h.client.send(request);
  const auto reply = h.client.reply_to(1);  // while the workers are still paused
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, StatusCode::timeout) << reply->message;
  EXPECT_THAT(reply->message, HasSubstr("while queued"));
  EXPECT_GE(reply->queue_wait_us, 20'000);
  EXPECT_EQ(reply->telemetry.expansions, 0u);
  const ServerCounters c = h.server.counters();
  EXPECT_EQ(c.timed_out, 1u);
  EXPECT_EQ(c.served, 0u);
  EXPECT_EQ(c.queue_depth, 0u);
}

TEST(Server, TimeoutsAreClampedToTheServersMaximum) {
  ServerOptions o = options_for(0, "");
  o.default_timeout_ms = 10;
  o.max_timeout_ms = 40;
  Harness h(kDomain + 6, o);
  ASSERT_TRUE(h.connected);
  h.server.pause_workers(true);
  wire::PlanRequestMsg asks_for_a_minute = test::quick_request(1);
  asks_for_a_minute.timeout_ms = 60'000;
  h.client.send(asks_for_a_minute);
  h.client.send(test::quick_request(2));  // 0: the default
  const auto clamped = h.client.reply_to(1);
  const auto defaulted = h.client.reply_to(2);
  ASSERT_TRUE(clamped);
  ASSERT_TRUE(defaulted);
  EXPECT_EQ(clamped->status, StatusCode::timeout);
  EXPECT_THAT(clamped->message, HasSubstr("deadline of 40 ms"));
  EXPECT_EQ(defaulted->status, StatusCode::timeout);
  EXPECT_THAT(defaulted->message, HasSubstr("deadline of 10 ms"));
}

TEST(Server, CancelOfAQueuedRequest) {
  Harness h(kDomain + 7);
  ASSERT_TRUE(h.connected);
  h.server.pause_workers(true);
  h.client.send(test::quick_request(1));
  ASSERT_TRUE(
      h.server.wait_until([](const ServerCounters& c) { return c.queue_depth == 1; }, kWait));
  h.client.cancel(1);
  const auto reply = h.client.reply_to(1);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, StatusCode::cancelled);
  EXPECT_THAT(reply->message, HasSubstr("while queued"));
  EXPECT_EQ(h.server.counters().queue_depth, 0u);

  h.server.pause_workers(false);
  h.client.send(test::quick_request(2));
  const auto next = h.client.reply_to(2);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->status, StatusCode::ok);
  EXPECT_EQ(h.client.reply_counts().at(1), 1);
}

TEST(Server, CancelOfARunningRequest) {
  Harness h(kDomain + 8);
  ASSERT_TRUE(h.connected);
  h.client.send(test::slow_request(1));
  ASSERT_TRUE(h.server.wait_until([](const ServerCounters& c) { return c.in_flight == 1; }, kWait));
  h.client.cancel(1);
  const auto reply = h.client.reply_to(1);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, StatusCode::cancelled) << reply->message;
  EXPECT_THAT(reply->message, HasSubstr("while planning"));
  EXPECT_TRUE(reply->path.empty());
  EXPECT_EQ(h.server.counters().cancelled, 1u);
}

TEST(Server, ACancelThatOvertakesItsRequestStillCancelsIt) {
  Harness h(kDomain + 9);
  ASSERT_TRUE(h.connected);
  h.client.cancel(7);
  ASSERT_TRUE(h.server.wait_until([](const ServerCounters& c) { return c.cancels == 1; }, kWait));
  h.client.send(test::quick_request(7));
  const auto reply = h.client.reply_to(7);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, StatusCode::cancelled);
  EXPECT_THAT(reply->message, HasSubstr("before the server received it"));
}

// A client that stops taking its replies for a while fills its reader and then the server's reply
// writer; the server's writes time out (the QoS blocks 1 s) and are tried again, so that once the
// client reads again every reply arrives, each once. (Replies whose write timed out used to be
// dropped: the flood test lost a few under load.)
TEST(Server, RepliesWaitForAClientThatFallsBehindRatherThanGetLost) {
  Harness h(kDomain + 16);
  ASSERT_TRUE(h.connected);
  // Start outside the grid: answered at intake, so the replies come as fast as the server writes.
  // The client's reply reader holds 32: the 33rd reply blocks the server, which then leaves the
  // rest in its request reader (room for 32 more), so the client's own writes never block.
  constexpr std::uint64_t kRequests = 50;
  for (std::uint64_t id = 1; id <= kRequests; ++id) {
    wire::PlanRequestMsg r = test::quick_request(id);
    r.start = {-1, 0};
    h.client.send(r);
  }
  // Not reading until a reply's write has timed out (the writer blocks 1 s) and is being tried
  // again: the scenario this test is about, shown by the server's count.
  ASSERT_TRUE(
      h.server.wait_until([](const ServerCounters& c) { return c.reply_waits >= 1; }, kWait));
  EXPECT_LT(h.server.counters().replied, kRequests);
  ASSERT_TRUE(h.client.await_replies(kRequests));
  const auto counts = h.client.reply_counts();
  ASSERT_EQ(counts.size(), kRequests);
  for (const auto& [id, n] : counts)
    EXPECT_EQ(n, 1) << "request " << id;
  EXPECT_EQ(h.server.counters().reply_failures, 0u);
}

TEST(Server, EachInvalidInputGetsItsOwnStatus) {
  ServerOptions o = options_for(0, "");
  o.max_cells = 64 * 64;
  o.max_path_cells = 10;
  Harness h(kDomain + 10, o);
  ASSERT_TRUE(h.connected);

  struct Case {
    std::string what;
    wire::PlanRequestMsg request;
    StatusCode expected;
    std::string in_message;
  };
  std::vector<Case> cases;
  auto add = [&](std::string what, StatusCode expected, std::string in_message, auto edit) {
    wire::PlanRequestMsg r = test::quick_request(cases.size() + 1);
    edit(r);
    cases.push_back({std::move(what), std::move(r), expected, std::move(in_message)});
  };
  auto grid_of = [](wire::PlanRequestMsg& r) -> wire::OccupancyGridMsg& {
    return std::get<wire::OccupancyGridMsg>(r.grid);
  };
  add("start blocked", StatusCode::start_invalid, "blocked", [](auto& r) { r.start = {16, 5}; });
  add("start outside", StatusCode::start_invalid, "outside", [](auto& r) { r.start = {-1, 0}; });
  add("goal outside", StatusCode::goal_invalid, "outside", [](auto& r) { r.goal = {32, 3}; });
  add("goal blocked", StatusCode::goal_invalid, "blocked", [](auto& r) { r.goal = {16, 0}; });
  add("negative weight", StatusCode::invalid_params, "weight", [](auto& r) { r.weight = -2; });
  add("A* with a weight", StatusCode::invalid_params, "A* takes no weight",
      [](auto& r) { r.weight = 2; });
  add("bad costs", StatusCode::invalid_params, "costs", [](auto& r) {
    r.costs.straight = 10;
    r.costs.diagonal = 30;
  });
  add("threshold over 100", StatusCode::invalid_params, "occupied_threshold",
      [&](auto& r) { grid_of(r).occupied_threshold = 101; });
  add("sizes disagree", StatusCode::malformed, "values but width x height",
      [&](auto& r) { grid_of(r).data.pop_back(); });
  add("zero width", StatusCode::malformed, "at least 1", [&](auto& r) { grid_of(r).width = 0; });
  add("occupancy value out of range", StatusCode::malformed, "outside -1..100",
      [&](auto& r) { grid_of(r).data[5] = 117; });
  add("too large", StatusCode::grid_too_large, "at most 4096", [&](auto& r) {
    wire::OccupancyGridMsg& g = grid_of(r);
    g.width = 65;
    g.height = 64;
    g.data.assign(65 * 64, 0);
  });
  add("unknown map", StatusCode::unknown_map, "no map 'nowhere'", [](auto& r) {
    r.grid = wire::MapRefMsg{"nowhere", 0};
  });
  // Valid, but its path (27 cells and more) is longer than this server sends back.
  add("path too long", StatusCode::grid_too_large, "at most 10", [](auto&) {});

  for (const Case& c : cases)
    h.client.send(c.request);
  ASSERT_TRUE(h.client.await_replies(cases.size()));
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const auto reply = h.client.reply_to(c.request.request_id);
    ASSERT_TRUE(reply);
    EXPECT_EQ(reply->status, c.expected) << reply->message;
    EXPECT_THAT(reply->message, HasSubstr(c.in_message));
    EXPECT_TRUE(reply->path.empty());
  }
  // And the server is none the worse for it.
  wire::PlanRequestMsg fine = test::quick_request(1000);
  h.client.send(fine);
  ASSERT_TRUE(h.client.reply_to(1000));
  EXPECT_EQ(h.server.counters().rejected, cases.size() - 1);  // the long path was planned
}

TEST(Server, ADuplicateOfAHeldRequestIsPlannedOnceAndAnsweredOnce) {
  Harness h(kDomain + 11);
  ASSERT_TRUE(h.connected);
  h.server.pause_workers(true);
  h.client.send(test::quick_request(5));
  h.client.send(test::quick_request(5));  // the same client and request id: a re-send
  ASSERT_TRUE(
      h.server.wait_until([](const ServerCounters& c) { return c.duplicates == 1; }, kWait));
  EXPECT_EQ(h.server.counters().queue_depth, 1u);
  EXPECT_EQ(h.server.counters().clients, 1u);
  h.server.pause_workers(false);
  ASSERT_TRUE(h.client.await_replies(1));
  EXPECT_EQ(h.client.replies()[0].status, StatusCode::ok);
  // A later request's reply comes after any second reply to 5 would have: there is none.
  h.client.send(test::quick_request(6));
  ASSERT_TRUE(h.client.await_replies(2));
  EXPECT_EQ(h.client.replies()[1].request_id, 6u);
  ASSERT_TRUE(h.server.wait_until(
      [](const ServerCounters& c) { return c.replied == 2 && c.clients == 0; }, kWait));
  const ServerCounters c = h.server.counters();
  EXPECT_EQ(c.received, 3u);
  EXPECT_EQ(c.served, 2u);
  EXPECT_EQ(c.replied, 2u);
  EXPECT_EQ(c.duplicates, 1u);
  EXPECT_EQ(c.clients, 0u);
  // Once answered, the id is free again: the same ids later are a new request, answered anew.
  h.client.send(test::quick_request(5));
  ASSERT_TRUE(h.client.await_replies(3));
  EXPECT_EQ(h.client.replies()[2].request_id, 5u);
}

TEST(Server, StopAnswersQueuedShuttingDownAndStopsRunningAfterTheGrace) {
  ServerOptions o = options_for(0, "");
  o.shutdown_grace = 0ms;
  Harness h(kDomain + 12, o);
  ASSERT_TRUE(h.connected);
  h.client.send(test::slow_request(1));
  ASSERT_TRUE(h.server.wait_until([](const ServerCounters& c) { return c.in_flight == 1; }, kWait));
  h.server.pause_workers(true);
  h.client.send(test::quick_request(2));
  h.client.send(test::quick_request(3));
  ASSERT_TRUE(
      h.server.wait_until([](const ServerCounters& c) { return c.queue_depth == 2; }, kWait));
  h.server.request_stop();
  h.server.wait();

  ASSERT_TRUE(h.client.await_replies(3));
  for (std::uint64_t id : {1, 2, 3}) {
    const auto reply = h.client.reply_to(id);
    SCOPED_TRACE(id);
    EXPECT_EQ(reply->status, StatusCode::shutting_down) << reply->message;
    EXPECT_TRUE(wire::is_retryable(reply->status));
  }
  EXPECT_THAT(h.client.reply_to(1)->message, HasSubstr("planning stopped"));
  EXPECT_THAT(h.client.reply_to(2)->message, HasSubstr("queued and not planned"));
  const ServerCounters c = h.server.counters();
  EXPECT_EQ(c.received, 3u);
  EXPECT_EQ(c.replied, 3u);
  EXPECT_TRUE(h.client.await_status_gone(h.server.id()));
}

TEST(Server, StopLetsARunningRequestFinishWithinTheGrace) {
  ServerOptions o = options_for(0, "");
  o.shutdown_grace = 60s;
  Harness h(kDomain + 13, o);
  ASSERT_TRUE(h.connected);
  // A no-path search over a million cells: long enough to be running when the stop comes.
  static const wire::OccupancyGridMsg grid = wire::to_occupancy(test::walled_goal_grid(1024));
  core::Query q;
  q.start = {1, 1};
  q.goal = {1021, 1021};
  q.algorithm = core::Algorithm::astar;
  h.client.send(wire::to_request(q, grid, 1, 60'000));
  ASSERT_TRUE(h.server.wait_until([](const ServerCounters& c) { return c.in_flight == 1; }, kWait));
  h.server.request_stop();
  h.server.wait();
  const auto reply = h.client.reply_to(1);
  ASSERT_TRUE(reply);
  // Running when the stop came, and still given its full answer.
  EXPECT_EQ(reply->status, StatusCode::no_path) << reply->message;
  EXPECT_EQ(reply->telemetry.expansions, 1024u * 1024u - 9u);
}

TEST(Server, StatusReportsLimitsAndLoadAndIsDisposedOnStop) {
  ServerOptions o = options_for(0, "");
  o.workers = 3;
  o.queue_capacity = 7;
  o.max_cells = 12'345;
  o.max_path_cells = 999;
  o.server_id = "status-test-" + std::to_string(::getpid());
  Harness h(kDomain + 14, o);
  ASSERT_TRUE(h.connected);
  const auto first = h.client.await_status(
      [&](const wire::ServerStatusMsg& s) { return s.server_id == o.server_id; });
  ASSERT_TRUE(first);
  EXPECT_EQ(first->pid, static_cast<std::uint32_t>(::getpid()));
  EXPECT_FALSE(first->host.empty());
  EXPECT_EQ(first->version, version());
  EXPECT_EQ(first->workers, 3u);
  EXPECT_EQ(first->queue_capacity, 7u);
  EXPECT_EQ(first->max_cells, 12'345u);
  EXPECT_EQ(first->max_path_cells, 999u);

  for (std::uint64_t id = 1; id <= 3; ++id)
    h.client.send(test::quick_request(id));
  h.client.send(test::quick_request(4, core::Algorithm::rstar));
  wire::PlanRequestMsg bad = test::quick_request(5);
  bad.start = {16, 0};
  h.client.send(bad);
  const auto loaded = h.client.await_status(
      [](const wire::ServerStatusMsg& s) { return s.served == 4 && s.rejected == 1; });
  ASSERT_TRUE(loaded);
  EXPECT_GT(loaded->latency_p50_us, 0u);
  EXPECT_GE(loaded->latency_p99_us, loaded->latency_p50_us);
  EXPECT_EQ(loaded->queue_depth, 0u);
  EXPECT_EQ(loaded->in_flight, 0u);
  EXPECT_EQ(loaded->shed, 0u);
  EXPECT_EQ(loaded->reply_failures, 0u);

  h.server.request_stop();
  h.server.wait();
  EXPECT_TRUE(h.client.await_status_gone(o.server_id));
}

TEST(Server, TwoClientsAreBothServed) {
  const std::string partition = test::unique_partition();
  constexpr std::uint32_t domain = kDomain + 15;
  ServerOptions o = options_for(domain, partition);
  o.workers = 2;
  Server server(o);
  server.start();
  TestClient alice(domain, partition);
  TestClient bob(domain, partition);
  ASSERT_TRUE(alice.connect());
  ASSERT_TRUE(bob.connect());
  for (std::uint64_t id = 1; id <= 20; ++id) {
    alice.send(test::quick_request(id));
    bob.send(test::quick_request(id, core::Algorithm::rstar));
  }
  ASSERT_TRUE(alice.await_replies(20));
  ASSERT_TRUE(bob.await_replies(20));
  for (const auto& r : alice.replies())
    EXPECT_EQ(r.client_id, alice.id());
  for (const auto& r : bob.replies())
    EXPECT_EQ(r.client_id, bob.id());
  EXPECT_EQ(server.counters().ok, 40u);
}

// Both intakes (the request listener on Cyclone's receive thread, the default, and the DDS
// thread's waitset) give every request exactly one reply, whatever intake answers it with: the
// listener hands its replies to the DDS thread to write, in the order it made them.
class Intake : public ::testing::TestWithParam<bool> {};

TEST_P(Intake, EachOutcomeOfIntakeIsAnsweredOnceAndQueuedWorkAtStop) {
  ServerOptions o = options_for(0, "");
  o.intake_listener = GetParam();
  o.queue_capacity = 2;
  o.shutdown_grace = 0ms;
  Harness h(kDomain + (GetParam() ? 17 : 18), o);
  ASSERT_TRUE(h.connected);
  h.server.pause_workers(true);  // 1 and 2 stay queued
  h.client.cancel(9);            // overtakes its request
  ASSERT_TRUE(h.server.wait_until([](const ServerCounters& c) { return c.cancels == 1; }, kWait));
  wire::PlanRequestMsg outside = test::quick_request(4);
  outside.start = {-1, 0};
  h.client.send(outside);
  h.client.send(test::quick_request(1));
  h.client.send(test::quick_request(2));
  h.client.send(test::quick_request(1));  // a duplicate of a queued request: ignored
  h.client.send(test::quick_request(3));  // the queue is full
  h.client.send(test::quick_request(9));
  ASSERT_TRUE(h.client.await_replies(3));
  EXPECT_EQ(h.client.reply_to(4)->status, StatusCode::start_invalid);
  EXPECT_EQ(h.client.reply_to(3)->status, StatusCode::busy);
  EXPECT_EQ(h.client.reply_to(9)->status, StatusCode::cancelled);
  EXPECT_EQ(h.server.counters().queue_depth, 2u);

  h.server.request_stop();
  h.server.wait();
  ASSERT_TRUE(h.client.await_replies(5));
  for (std::uint64_t id : {1, 2}) {
    EXPECT_EQ(h.client.reply_to(id)->status, StatusCode::shutting_down) << id;
  }
  const ServerCounters c = h.server.counters();
  EXPECT_EQ(c.received, 6u);
  EXPECT_EQ(c.duplicates, 1u);
  EXPECT_EQ(c.replied, 5u);
  EXPECT_EQ(c.reply_failures, 0u);
  const auto counts = h.client.reply_counts();
  EXPECT_EQ(counts.size(), 5u);
  for (const auto& [id, n] : counts)
    EXPECT_EQ(n, 1) << "request " << id;
}

INSTANTIATE_TEST_SUITE_P(Server, Intake, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return p.param ? "listener" : "thread";
                         });

TEST(Server, RejectsBadOptionsAndDefaultsItsWorkersToTheUsableCores) {
  EXPECT_EQ(Server(ServerOptions{}).workers(), usable_cores());
  EXPECT_FALSE(Server(ServerOptions{}).id().empty());
  auto bad = [](auto edit) {
    ServerOptions o;
    edit(o);
    return o;
  };
  EXPECT_THROW(Server(bad([](auto& o) { o.queue_capacity = 0; })), std::invalid_argument);
  EXPECT_THROW(Server(bad([](auto& o) { o.max_held_replies = 0; })), std::invalid_argument);
  EXPECT_THROW(Server(bad([](auto& o) { o.default_timeout_ms = 70'000; })), std::invalid_argument);
  EXPECT_THROW(Server(bad([](auto& o) { o.max_cells = 1ull << 30; })), std::invalid_argument);
  EXPECT_THROW(Server(bad([](auto& o) { o.server_id = std::string(64, 'x'); })),
               std::invalid_argument);
  // Not started: stop and wait return at once, and so does the destructor.
  Server idle{ServerOptions{}};
  idle.request_stop();
  idle.wait();
}

}  // namespace
}  // namespace rstar::server
