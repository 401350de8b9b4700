// A client built against rstar.idl as it was before issue 16 appended the robot members
// (old_idl/rstar_v1.idl, a frozen snapshot of `git show 10f984f~1:idl/rstar.idl`), against today's
// rstar-server binary over real Cyclone DDS on loopback (domain 216). The client is what such a
// program would be: the snapshot's idlc-generated C types and Cyclone's C API, with the client
// library's QoS (wire::qos, idl/src/endpoints.cpp) written out in plain dds_qset_* calls. It links
// no rstar wire code (whose rstar_PlanRequest would clash with the snapshot's); rstar::core, which
// has no DDS types, plans the same requests in-process for comparison.
//
// Today's server must answer the old requests with today's behaviour: STATUS_OK and, for the same
// request and seed, the path the in-process planner returns, cell by cell, with the same telemetry;
// the path judged by the independent oracle (tests/support/path_oracle) against the occupancy as
// the old IDL defines it; a blocked goal STATUS_GOAL_INVALID of the old enum. Grids inline and by
// reference (a Map published with the old type).

#include <dds/dds.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "child_process.hpp"
#include "path_oracle.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/testbed.hpp"
#include "rstar_v1.h"

namespace rstar::test {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr std::uint32_t kDomain = 216;
constexpr auto kPatience = 60s;

dds_entity_t check(dds_entity_t rc, const char* what) {
  if (rc < 0) throw std::runtime_error(std::string(what) + ": " + dds_strretcode(rc));
  return rc;
}

using Qos = std::unique_ptr<dds_qos_t, decltype(&dds_delete_qos)>;

Qos make_qos() {
  return {dds_create_qos(), &dds_delete_qos};
}

/// wire::qos::plan_request() and plan_reply(): reliable with writes blocking up to 1 s,
/// keep-all, volatile, at most 32 samples held.
Qos request_reply_qos() {
  Qos q = make_qos();
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
  dds_qset_resource_limits(q.get(), 32, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return q;
}

/// wire::qos::map(): reliable (100 ms), transient-local, keep-last 1, at most 64 maps.
Qos map_qos() {
  Qos q = make_qos();
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_resource_limits(q.get(), 64, 64, 1);
  return q;
}

Qos partition_qos(const std::string& partition) {
  Qos q = make_qos();
  dds_qset_partition1(q.get(), partition.c_str());
  return q;
}

/// What an old client reads of a reply: every member the snapshot's PlanReply has.
struct OldReply {
  rstar_StatusCode status = rstar_STATUS_INTERNAL;
  std::string message;
  std::vector<oracle::PlainCell> path;
  rstar_Telemetry telemetry{};
  std::string server_id;
};

/// A client built against the snapshot: a participant; a request writer, a reply reader and a
/// map writer in one partition. It sends its request writer's GUID as its client id, as the
/// client library does (the server answers another id FORBIDDEN).
class OldClient {
 public:
  OldClient(std::uint32_t domain, const std::string& partition)
      : participant_(check(dds_create_participant(domain, nullptr, nullptr), "participant")) {
    const Qos rr = request_reply_qos();
    const Qos mq = map_qos();
    const Qos part = partition_qos(partition);
    const dds_entity_t requests = check(dds_create_topic(participant_, &rstar_PlanRequest_desc,
                                                         "rstar/plan_request", rr.get(), nullptr),
                                        "request topic");
    const dds_entity_t replies = check(dds_create_topic(participant_, &rstar_PlanReply_desc,
                                                        "rstar/plan_reply", rr.get(), nullptr),
                                       "reply topic");
    const dds_entity_t maps =
        check(dds_create_topic(participant_, &rstar_Map_desc, "rstar/map", mq.get(), nullptr),
              "map topic");
    const dds_entity_t publisher =
        check(dds_create_publisher(participant_, part.get(), nullptr), "publisher");
    const dds_entity_t subscriber =
        check(dds_create_subscriber(participant_, part.get(), nullptr), "subscriber");
    // The reply reader first: a reply goes only to readers matched when it is written.
    reply_reader_ =
        check(dds_create_reader(subscriber, replies, rr.get(), nullptr), "reply reader");
    request_writer_ =
        check(dds_create_writer(publisher, requests, rr.get(), nullptr), "request writer");
    map_writer_ = check(dds_create_writer(publisher, maps, mq.get(), nullptr), "map writer");
    dds_guid_t guid;
    check(dds_get_guid(request_writer_, &guid), "dds_get_guid");
    static_assert(sizeof guid.v == sizeof(rstar_Guid));
    std::memcpy(id_, guid.v, sizeof id_);
    waitset_ = check(dds_create_waitset(participant_), "waitset");
    check(dds_waitset_attach(
              waitset_,
              check(dds_create_readcondition(reply_reader_, DDS_ANY_STATE), "readcondition"), 0),
          "waitset attach");
  }
  ~OldClient() { dds_delete(participant_); }
  OldClient(const OldClient&) = delete;
  OldClient& operator=(const OldClient&) = delete;

  /// Every endpoint matched with the server's; false after kPatience.
  bool wait_for_server() const {
    for (const auto until = Clock::now() + kPatience; Clock::now() < until;) {
      dds_publication_matched_status_t request{}, map{};
      dds_subscription_matched_status_t reply{};
      check(dds_get_publication_matched_status(request_writer_, &request), "matched");
      check(dds_get_publication_matched_status(map_writer_, &map), "matched");
      check(dds_get_subscription_matched_status(reply_reader_, &reply), "matched");
      if (request.current_count > 0 && map.current_count > 0 && reply.current_count > 0) {
        return true;
      }
      std::this_thread::sleep_for(10ms);  // the poll interval of this wait
    }
    return false;
  }

  /// Writes as the client library does, its own id as the client id; a write the server has no
  /// room to acknowledge within the 1 s blocking time is tried again until kPatience.
  void send(rstar_PlanRequest& request) const {
    std::memcpy(request.client_id, id_, sizeof id_);
    for (const auto until = Clock::now() + kPatience;;) {
      const dds_return_t rc = dds_write(request_writer_, &request);
      if (rc != DDS_RETCODE_TIMEOUT || Clock::now() >= until) {
        check(rc, "dds_write request");
        return;
      }
    }
  }

  /// Publishes the map and waits until the server has acknowledged it: a request written after
  /// that finds it (the server takes maps before the requests that follow them).
  bool publish(const rstar_Map& map) const {
    check(dds_write(map_writer_, &map), "dds_write map");
    return dds_wait_for_acks(map_writer_, DDS_SECS(60)) == DDS_RETCODE_OK;
  }

  /// The reply to request_id, waiting at most kPatience; replies to others are kept for later.
  std::optional<OldReply> await_reply(std::uint64_t request_id) {
    for (const auto until = Clock::now() + kPatience;;) {
      take();
      if (auto it = replies_.find(request_id); it != replies_.end()) {
        EXPECT_EQ(it->second.size(), 1U) << "request " << request_id << " answered more than once";
        return it->second.front();
      }
      const auto left = until - Clock::now();
      if (left <= 0s) return std::nullopt;
      const dds_return_t rc = dds_waitset_wait(
          waitset_, nullptr, 0, std::chrono::duration_cast<std::chrono::nanoseconds>(left).count());
      check(rc, "dds_waitset_wait");
    }
  }

 private:
  void take() {
    void* samples[8] = {};
    dds_sample_info_t infos[8];
    for (;;) {
      const dds_return_t n = check(dds_take(reply_reader_, samples, infos, 8, 8), "dds_take");
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto& r = *static_cast<const rstar_PlanReply*>(samples[i]);
        if (std::memcmp(r.client_id, id_, sizeof id_) != 0) continue;  // another client's
        OldReply got;
        got.status = r.status;
        got.message = r.message;
        for (std::uint32_t c = 0; c < r.path._length; ++c) {
          got.path.emplace_back(r.path._buffer[c].x, r.path._buffer[c].y);
        }
        got.telemetry = r.telemetry;
        got.server_id = r.server_id;
        replies_[r.request_id].push_back(std::move(got));
      }
      if (n > 0) check(dds_return_loan(reply_reader_, samples, n), "dds_return_loan");
      if (n < 8) return;
    }
  }

  dds_entity_t participant_;
  dds_entity_t request_writer_ = 0;
  dds_entity_t reply_reader_ = 0;
  dds_entity_t map_writer_ = 0;
  dds_entity_t waitset_ = 0;
  rstar_Guid id_{};
  std::map<std::uint64_t, std::vector<OldReply>> replies_;
};

/// The occupancy an old client sends for a grid: blocked cells as 100, 65 or -1 (unknown), free
/// ones as 0, 30 or 64, so that the server's defaults (a cell is blocked at >= 65, unknown is
/// blocked) decide every cell.
std::vector<std::int8_t> occupancy_of(const core::Grid& grid) {
  static constexpr std::int8_t kBlocked[] = {100, 65, -1};
  static constexpr std::int8_t kFree[] = {0, 30, 64};
  std::vector<std::int8_t> values;
  for (std::int32_t y = 0; y < grid.height(); ++y) {
    for (std::int32_t x = 0; x < grid.width(); ++x) {
      const auto i = values.size() % 3;
      values.push_back(grid.is_blocked({x, y}) ? kBlocked[i] : kFree[i]);
    }
  }
  return values;
}

/// The oracle's grid, read from the occupancy by the old IDL's rule with its defaults
/// (occupied_threshold 0 = 65, unknown_is_free false), not by rstar::core.
oracle::PlainGrid plain_grid(const std::vector<std::int8_t>& values, int width, int height) {
  oracle::PlainGrid g{width, height, {}};
  for (const std::int8_t v : values)
    g.blocked.push_back(v == -1 || v >= 65);
  return g;
}

/// An inline grid that borrows `values`.
rstar_OccupancyGrid c_grid(std::vector<std::int8_t>& values, const core::Grid& grid) {
  rstar_OccupancyGrid g{};
  g.width = grid.width();
  g.height = grid.height();
  g.resolution = 0.05F;
  g.data._buffer = values.data();
  g.data._length = g.data._maximum = static_cast<std::uint32_t>(values.size());
  g.data._release = false;
  return g;
}

/// One request of the old IDL: its members, as an old client sets them.
struct OldRequest {
  const char* name;
  rstar_Algorithm algorithm;
  rstar_RStarVariant variant;
  double weight;
  std::int32_t k;
  double delta;
  std::int64_t m;
  std::uint64_t seed;
  rstar_CostSpec costs;
  bool corner_cutting;
};

/// The same problem for rstar::core, translated by the old IDL's comments.
core::Query to_query(const OldRequest& r, core::Cell start, core::Cell goal) {
  core::Query q;
  q.start = start;
  q.goal = goal;
  q.algorithm = r.algorithm == rstar_ALGORITHM_ASTAR    ? core::Algorithm::astar
                : r.algorithm == rstar_ALGORITHM_WASTAR ? core::Algorithm::wastar
                                                        : core::Algorithm::rstar;
  q.variant =
      r.variant == rstar_VARIANT_PAPER ? core::RStarVariant::paper : core::RStarVariant::tail_safe;
  q.weight = r.weight;
  q.rstar = {r.k, r.delta, r.m};
  q.seed = r.seed;
  if (r.costs.octile) {
    q.costs = core::CostModel::octile();
  } else if (r.costs.straight == 0 && r.costs.diagonal == 0) {
    q.costs = core::CostModel::paper();
  } else {
    q.costs = {r.costs.straight, r.costs.diagonal, 1};
  }
  q.diagonal =
      r.corner_cutting ? core::DiagonalRule::corner_cutting : core::DiagonalRule::no_corner_cutting;
  return q;
}

rstar_PlanRequest to_c(const OldRequest& r, std::uint64_t request_id, core::Cell start,
                       core::Cell goal) {
  rstar_PlanRequest c{};
  c.request_id = request_id;
  c.start = {start.x, start.y};
  c.goal = {goal.x, goal.y};
  c.algorithm = r.algorithm;
  c.weight = r.weight;
  c.k = r.k;
  c.delta = r.delta;
  c.m = r.m;
  c.variant = r.variant;
  c.seed = r.seed;
  c.costs = r.costs;
  c.corner_cutting = r.corner_cutting;
  return c;
}

/// The reply is today's answer to the request: OK, the in-process path cell by cell and its
/// telemetry, a path the oracle accepts on the grid the request carried.
void expect_todays_plan(const OldReply& reply, const core::PlanResult& local,
                        const oracle::PlainGrid& grid, const OldRequest& r, core::Cell start,
                        core::Cell goal, const std::string& server_id) {
  ASSERT_EQ(local.status, core::Status::ok) << local.message;
  ASSERT_EQ(reply.status, rstar_STATUS_OK) << reply.message;
  EXPECT_EQ(reply.message, "");
  EXPECT_EQ(reply.server_id, server_id);

  const core::Query q = to_query(r, start, goal);
  const oracle::PathVerdict verdict = oracle::judge_path(
      grid, reply.path, {start.x, start.y}, {goal.x, goal.y}, q.costs.straight, q.costs.diagonal,
      r.corner_cutting ? oracle::Diagonals::one_side_free : oracle::Diagonals::both_sides_free);
  EXPECT_TRUE(verdict.ok()) << verdict.error;

  std::vector<oracle::PlainCell> local_path;
  for (const core::Cell c : local.path)
    local_path.emplace_back(c.x, c.y);
  EXPECT_EQ(reply.path, local_path);
  EXPECT_NEAR(verdict.length, core::path_length(local.path), 1e-9);
  EXPECT_NEAR(reply.telemetry.length, verdict.length, 1e-9);
  EXPECT_NEAR(reply.telemetry.cost, q.costs.to_units(verdict.cost), 1e-9);

  const rstar_Telemetry& t = reply.telemetry;
  const core::Telemetry& l = local.telemetry;
  EXPECT_EQ(t.cells, l.cells);
  EXPECT_EQ(t.expansions, l.expansions);
  EXPECT_EQ(t.local_searches, l.local_searches);
  EXPECT_EQ(t.avoid_labels, l.avoid_labels);
  EXPECT_EQ(t.local_expansions, l.local_expansions);
  EXPECT_EQ(t.local_peak_cells, l.local_peak_cells);
  EXPECT_EQ(t.cost, l.cost);
  EXPECT_EQ(t.weight, l.weight);
  EXPECT_EQ(t.k, l.rstar.k);
  EXPECT_EQ(t.delta, l.rstar.delta);
  EXPECT_EQ(t.m, l.rstar.m);
  EXPECT_EQ(t.radius, l.rstar.radius_cells);
  EXPECT_EQ(t.seed, l.seed);
}

TEST(OldClient, TodaysServerGivesAClientOfThePreRobotIdlTodaysPlans) {
  const std::string partition = "rstar-old-client/" + std::to_string(::getpid());
  const std::string server_id = "old-client-" + std::to_string(::getpid());
  ChildProcess server(
      {.argv = {RSTAR_SERVER_BINARY, "--domain", std::to_string(kDomain), "--partition", partition,
                "--server-id", server_id, "--workers", "1", "--log-level", "warn"}});
  ASSERT_TRUE(server.started()) << server.error();
  OldClient client(kDomain, partition);
  ASSERT_TRUE(client.wait_for_server()) << "the old client's endpoints did not match the server's";

  core::TestbedOptions options;
  options.size = 101;
  const core::TestbedTask task = core::generate_testbed(core::TestbedType::rect, 5, options);
  std::vector<std::int8_t> values = occupancy_of(task.grid);
  const oracle::PlainGrid plain = plain_grid(values, task.grid.width(), task.grid.height());
  core::Engine engine;

  // Old members only, a spread of them: every algorithm, both R* variants, explicit R*
  // parameters, the three cost models and both diagonal rules.
  const OldRequest requests[] = {
      {"R*, defaults", rstar_ALGORITHM_RSTAR, rstar_VARIANT_TAIL_SAFE, 0, 0, 0, 0, 7, {}, false},
      {"R* paper variant, K 12, delta 150, m 40, weight 2",
       rstar_ALGORITHM_RSTAR,
       rstar_VARIANT_PAPER,
       2,
       12,
       150,
       40,
       11,
       {},
       false},
      {"A*, octile",
       rstar_ALGORITHM_ASTAR,
       rstar_VARIANT_TAIL_SAFE,
       0,
       0,
       0,
       0,
       1,
       {true, 0, 0},
       false},
      {"WA*, weight 1.5, costs 3/4, corner cutting",
       rstar_ALGORITHM_WASTAR,
       rstar_VARIANT_TAIL_SAFE,
       1.5,
       0,
       0,
       0,
       1,
       {false, 3, 4},
       true},
  };
  std::uint64_t next_id = 1;
  for (const OldRequest& r : requests) {
    SCOPED_TRACE(std::string("inline, ") + r.name);
    rstar_PlanRequest c = to_c(r, next_id, task.start, task.goal);
    c.grid._d = rstar_GRID_INLINE;
    c.grid._u.grid = c_grid(values, task.grid);
    client.send(c);
    const auto reply = client.await_reply(next_id++);
    ASSERT_TRUE(reply) << "no reply";
    const core::PlanResult local = engine.plan(task.grid, to_query(r, task.start, task.goal));
    expect_todays_plan(*reply, local, plain, r, task.start, task.goal, server_id);
  }

  // The same grid by reference: a Map of the old type, then requests that name it.
  const std::string map_id = "old-client-map-" + std::to_string(::getpid());
  rstar_Map map{};
  std::strncpy(map.map_id, map_id.c_str(), sizeof map.map_id - 1);
  map.version = 1;
  map.grid = c_grid(values, task.grid);
  ASSERT_TRUE(client.publish(map)) << "the server did not acknowledge the map";
  for (const OldRequest& r : {requests[0], requests[2]}) {
    SCOPED_TRACE(std::string("by reference, ") + r.name);
    rstar_PlanRequest c = to_c(r, next_id, task.start, task.goal);
    c.grid._d = rstar_GRID_REFERENCE;
    std::strncpy(c.grid._u.map_ref.map_id, map_id.c_str(), sizeof c.grid._u.map_ref.map_id - 1);
    c.grid._u.map_ref.version = 0;  // the newest
    client.send(c);
    const auto reply = client.await_reply(next_id++);
    ASSERT_TRUE(reply) << "no reply";
    const core::PlanResult local = engine.plan(task.grid, to_query(r, task.start, task.goal));
    expect_todays_plan(*reply, local, plain, r, task.start, task.goal, server_id);
  }

  // A blocked goal, inline and by reference: GOAL_INVALID of the old enum, no path, a message.
  core::Cell blocked{-1, -1};
  for (std::int32_t y = 0; y < task.grid.height() && blocked.x < 0; ++y) {
    for (std::int32_t x = 0; x < task.grid.width() && blocked.x < 0; ++x) {
      if (plain.blocked[static_cast<std::size_t>(y * task.grid.width() + x)]) blocked = {x, y};
    }
  }
  ASSERT_GE(blocked.x, 0) << "the testbed grid has no blocked cell";
  ASSERT_EQ(engine.plan(task.grid, to_query(requests[0], task.start, blocked)).status,
            core::Status::goal_invalid);
  for (const bool by_reference : {false, true}) {
    SCOPED_TRACE(by_reference ? "blocked goal, by reference" : "blocked goal, inline");
    rstar_PlanRequest c = to_c(requests[0], next_id, task.start, blocked);
    if (by_reference) {
      c.grid._d = rstar_GRID_REFERENCE;
      std::strncpy(c.grid._u.map_ref.map_id, map_id.c_str(), sizeof c.grid._u.map_ref.map_id - 1);
    } else {
      c.grid._d = rstar_GRID_INLINE;
      c.grid._u.grid = c_grid(values, task.grid);
    }
    client.send(c);
    const auto reply = client.await_reply(next_id++);
    ASSERT_TRUE(reply) << "no reply";
    EXPECT_EQ(reply->status, rstar_STATUS_GOAL_INVALID) << reply->message;
    EXPECT_TRUE(reply->path.empty());
    EXPECT_NE(reply->message, "");
    EXPECT_EQ(reply->server_id, server_id);
  }

  EXPECT_FALSE(server.poll()) << "rstar-server exited";
}

}  // namespace
}  // namespace rstar::test
