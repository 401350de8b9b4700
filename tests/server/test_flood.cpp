// Hostile input at volume against the rstar-server binary, over real Cyclone DDS on loopback
// (domain 170): one client floods the server with requests that are each wrong in their own way
// while a well-behaved client keeps planning. Every hostile request must get its error reply, the
// well-behaved client must keep being served, and the server's memory must stay flat.
//
// RSTAR_FLOOD_REQUESTS sets the flood's size (default 100,000, as issue 6 asks).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "rstar/wire/convert.hpp"
#include "rstar/wire/endpoints.hpp"
#include "server_test_util.hpp"

namespace rstar::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using rstar::test::ChildProcess;
using rstar::test::rss_kb;
using test::kPatience;
using test::TestClient;
using wire::StatusCode;

constexpr std::uint32_t kDomain = 170;  // test_flood uses 170..171

std::size_t flood_size() {
  if (const char* v = std::getenv("RSTAR_FLOOD_REQUESTS")) return std::stoul(v);
  return 100'000;
}

/// The hostile requests, each wrong in its own way, and the status each must get.
struct Hostile {
  wire::PlanRequestMsg msg;
  StatusCode expected;
};

std::vector<Hostile> hostile_kinds() {
  const core::Grid grid = test::small_grid();
  const wire::OccupancyGridMsg occupancy = wire::to_occupancy(grid);
  core::Query q;
  q.start = {2, 2};
  q.goal = {29, 3};
  q.algorithm = core::Algorithm::astar;
  std::vector<Hostile> kinds;
  auto add = [&](wire::PlanRequestMsg m, StatusCode expected) {
    kinds.push_back({std::move(m), expected});
  };
  {  // fewer values than width x height
    wire::OccupancyGridMsg bad = occupancy;
    bad.data.resize(bad.data.size() - 7);
    add(wire::to_request(q, bad, 0), StatusCode::malformed);
  }
  {  // a grid over the server's limit, declared without its data
    wire::OccupancyGridMsg huge;
    huge.width = 4096;
    huge.height = 4096;
    add(wire::to_request(q, huge, 0), StatusCode::grid_too_large);
  }
  {  // a side of zero
    wire::OccupancyGridMsg empty;
    empty.width = 0;
    empty.height = 5;
    add(wire::to_request(q, empty, 0), StatusCode::malformed);
  }
  {  // occupancy values outside -1..100
    wire::OccupancyGridMsg bad = occupancy;
    bad.data[40] = 127;
    add(wire::to_request(q, bad, 0), StatusCode::malformed);
  }
  {  // start outside the grid
    core::Query out = q;
    out.start = {-5, 1'000'000};
    add(wire::to_request(out, occupancy, 0), StatusCode::start_invalid);
  }
  {  // goal on a blocked cell
    core::Query blocked = q;
    blocked.goal = {16, 0};
    add(wire::to_request(blocked, occupancy, 0), StatusCode::goal_invalid);
  }
  {  // a weight below 1
    wire::PlanRequestMsg m = wire::to_request(q, occupancy, 0);
    m.weight = 0.25;
    add(m, StatusCode::invalid_params);
  }
  {  // a negative K for R*
    core::Query r = q;
    r.algorithm = core::Algorithm::rstar;
    wire::PlanRequestMsg m = wire::to_request(r, occupancy, 0);
    m.k = -3;
    add(m, StatusCode::invalid_params);
  }
  // A map nobody published.
  add(wire::to_request(q, wire::MapRefMsg{"no-such-map", 0}, 0), StatusCode::unknown_map);
  return kinds;
}

TEST(Flood, EveryHostileRequestIsRefusedWhileAWellBehavedClientIsServedAndMemoryStaysFlat) {
  const std::string partition = test::unique_partition();
  ChildProcess server({.argv = {RSTAR_SERVER_BINARY, "--domain", std::to_string(kDomain),
                                "--partition", partition, "--workers", "1", "--queue", "64",
                                "--max-cells", "1000000", "--log-level", "warn"}});
  ASSERT_GT(server.pid(), 0) << server.error();

  wire::dds::Participant participant(kDomain);
  wire::EndpointOptions where;
  where.partitions = {partition};
  wire::RequestWriter requests(participant, where);
  wire::EndpointOptions mine = where;
  mine.client_id = requests.guid();
  wire::ReplyReader replies(participant, mine);
  ASSERT_TRUE(requests.wait_for_readers(1, kPatience));
  ASSERT_TRUE(replies.wait_for_writers(1, kPatience));
  TestClient polite(kDomain, partition);
  ASSERT_TRUE(polite.connect());

  const std::vector<Hostile> kinds = hostile_kinds();
  const std::size_t total = flood_size();

  // The flood's replies, tallied by request id as they arrive.
  std::mutex m;
  std::vector<std::uint8_t> replies_per_request(total + 1, 0);
  std::map<std::string, int> wrong;  // "expected -> got: message", a few of each
  std::atomic<std::size_t> replied{0};
  std::atomic<bool> done{false};
  std::thread receiver([&] {
    wire::dds::WaitSet waitset(participant);
    waitset.attach(replies.condition(), 1);
    std::vector<wire::Received<wire::PlanReplyMsg>> got;
    while (!done.load()) {
      got.clear();
      if (replies.take(got, 256) == 0) {
        waitset.wait(50ms);
        continue;
      }
      std::lock_guard lock(m);
      for (const auto& r : got) {
        const std::uint64_t id = r.msg.request_id;
        if (id == 0 || id > total) {
          wrong["reply to an id never sent"]++;
          continue;
        }
        ++replies_per_request[id];
        const StatusCode expected = kinds[(id - 1) % kinds.size()].expected;
        if (r.msg.status != expected) {
          wrong[std::string(wire::to_string(expected)) + " -> " +
                std::string(wire::to_string(r.msg.status)) + ": " + r.msg.message]++;
        }
        ++replied;
      }
    }
  });

  // The well-behaved client plans one request at a time throughout the flood.
  std::atomic<int> polite_ok{0};
  std::atomic<int> polite_bad{0};
  std::vector<double> polite_latency_ms;
  std::thread well_behaved([&] {
    for (std::uint64_t id = 1; !done.load(); ++id) {
      const auto t0 = Clock::now();
      polite.send(test::quick_request(id));
      const auto reply = polite.reply_to(id);
      if (reply && reply->status == StatusCode::ok) {
        ++polite_ok;
      } else {
        ++polite_bad;
      }
      polite_latency_ms.push_back(
          std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
  });

  long rss_warm = 0;
  const std::size_t warm_up = total / 10;
  const auto t0 = Clock::now();
  std::size_t write_timeouts = 0;
  for (std::size_t i = 1; i <= total; ++i) {
    wire::PlanRequestMsg msg = kinds[(i - 1) % kinds.size()].msg;
    msg.request_id = i;
    for (;;) {
      try {
        requests.write(msg);
        break;
      } catch (const wire::dds::Error& e) {
        // The server's reader is full: DDS pushes back (nothing is dropped); try again.
        ASSERT_EQ(e.code(), wire::dds::Error::kTimeout) << e.what();
        ++write_timeouts;
      }
    }
    if (i == warm_up) {
      // Memory after the first tenth, once every allocator pool has grown to its working size.
      while (replied.load() < warm_up && Clock::now() - t0 < kPatience * 4)
        std::this_thread::sleep_for(5ms);
      rss_warm = rss_kb(server.pid());
    }
  }
  const auto deadline = Clock::now() + kPatience * 4;
  while (replied.load() < total && Clock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const long rss_end = rss_kb(server.pid());
  done = true;
  receiver.join();
  well_behaved.join();

  EXPECT_EQ(replied.load(), total) << "hostile requests left unanswered";
  std::size_t missing = 0, duplicated = 0;
  for (std::size_t id = 1; id <= total; ++id) {
    missing += replies_per_request[id] == 0 ? 1 : 0;
    duplicated += replies_per_request[id] > 1 ? 1 : 0;
  }
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(duplicated, 0u);
  for (const auto& [what, n] : wrong)
    ADD_FAILURE() << n << " x " << what;

  // The well-behaved client was served throughout, every request ok.
  EXPECT_GT(polite_ok.load(), 0);
  EXPECT_EQ(polite_bad.load(), 0);
  std::sort(polite_latency_ms.begin(), polite_latency_ms.end());
  const double polite_p50 =
      polite_latency_ms.empty() ? 0 : polite_latency_ms[polite_latency_ms.size() / 2];
  const double polite_max = polite_latency_ms.empty() ? 0 : polite_latency_ms.back();

  // Flat: after the warm-up the server grows by less than 5 % (and at most 4 MB of slack for
  // the allocator's rounding on a small heap). Under a sanitizer the process's memory is mostly
  // the sanitizer's own (ASan's quarantine, TSan's shadow and history grow with every access),
  // so there the figure is printed but not judged; the release build judges it.
  ASSERT_GT(rss_warm, 0);
  const long growth = rss_end - rss_warm;
#ifndef RSTAR_SANITIZED
  EXPECT_LT(growth, std::max(rss_warm / 20, 4096L))
      << "rstar-server grew from " << rss_warm << " kB to " << rss_end << " kB";
#endif

  std::printf(
      "flood: %zu hostile requests in %.1f s (%.0f/s, %zu write retries), all refused with their "
      "own status; well-behaved client: %d ok, p50 %.2f ms, max %.1f ms; server RSS %ld kB after "
      "the first %zu, %ld kB at the end (%+ld kB)\n",
      total, seconds, static_cast<double>(total) / seconds, write_timeouts, polite_ok.load(),
      polite_p50, polite_max, rss_warm, warm_up, rss_end, growth);
  EXPECT_EQ(server.stop().code, 0);
}

}  // namespace
}  // namespace rstar::server
