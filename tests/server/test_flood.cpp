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
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "raw_client.hpp"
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

constexpr std::uint32_t kDomain = 170;  // test_flood uses 170..173

std::size_t flood_size() {
  if (const char* v = std::getenv("RSTAR_FLOOD_REQUESTS")) return std::stoul(v);
  return 100'000;
}

/// rstar-server as a process of its own, one worker, on this domain and partition, with `extra`
/// options; warnings and errors only.
ChildProcess start_server(std::uint32_t domain, const std::string& partition,
                          const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv = {
      RSTAR_SERVER_BINARY, "--domain", std::to_string(domain), "--partition", partition,
      "--workers",         "1",        "--log-level",          "warn"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return ChildProcess({.argv = std::move(argv)});
}

/// The hostile requests, each wrong in its own way, and the status each must get.
struct Hostile {
  wire::PlanRequestMsg msg;
  StatusCode expected;
};

/// `victim`: another participant's client id, which forged requests name.
std::vector<Hostile> hostile_kinds(const wire::Guid& victim) {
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
  {  // another participant's client id (answered to the sender, never to the victim)
    wire::PlanRequestMsg m = wire::to_request(q, occupancy, 0);
    m.client_id = victim;
    add(m, StatusCode::forbidden);
  }
  {  // a client id nobody has
    wire::PlanRequestMsg m = wire::to_request(q, occupancy, 0);
    m.client_id.fill(0xAB);
    add(m, StatusCode::forbidden);
  }
  return kinds;
}

TEST(Flood, EveryHostileRequestIsRefusedWhileAWellBehavedClientIsServedAndMemoryStaysFlat) {
  const std::string partition = test::unique_partition();
  rstar::test::children_keep_no_quarantine();  // its RSS judged under ASan too
  ChildProcess server =
      start_server(kDomain, partition, {"--queue", "64", "--max-cells", "1000000"});
  ASSERT_GT(server.pid(), 0) << server.error();

  test::RawClient flooder(kDomain, partition);
  ASSERT_TRUE(flooder.connect(kPatience));
  TestClient polite(kDomain, partition);
  ASSERT_TRUE(polite.connect());

  const std::vector<Hostile> kinds = hostile_kinds(polite.id());
  const std::size_t total = flood_size();

  // The flood's replies, tallied by request id as they arrive.
  std::mutex m;
  std::vector<std::uint8_t> replies_per_request(total + 1, 0);
  std::map<std::string, int> wrong;  // "expected -> got: message", a few of each
  std::atomic<std::size_t> replied{0};
  std::atomic<bool> done{false};
  std::thread receiver([&] {
    flooder.take_replies([&] { return done.load(); },
                         [&](const wire::PlanReplyMsg& r) {
                           std::lock_guard lock(m);
                           const std::uint64_t id = r.request_id;
                           if (id == 0 || id > total) {
                             wrong["reply to an id never sent"]++;
                             return;
                           }
                           ++replies_per_request[id];
                           const StatusCode expected = kinds[(id - 1) % kinds.size()].expected;
                           if (r.status != expected) {
                             wrong[std::string(wire::to_string(expected)) + " -> " +
                                   std::string(wire::to_string(r.status)) + ": " + r.message]++;
                           }
                           ++replied;
                         });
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
        flooder.requests().write(msg);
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
        std::this_thread::sleep_for(5ms);  // the poll interval of the wait
      rss_warm = rss_kb(server.pid());
    }
  }
  const auto deadline = Clock::now() + kPatience * 4;
  while (replied.load() < total && Clock::now() < deadline)
    std::this_thread::sleep_for(10ms);  // the poll interval of the wait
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
  // the allocator's rounding on a small heap; 8 MB under ASan, whose allocator makes every chunk
  // larger: rss_growth_bound_kb). Judged in release and ASan builds (the server runs without
  // ASan's quarantine, which would keep what it frees, above); printed only under TSan, whose
  // shadow and history grow with every access.
  ASSERT_GT(rss_warm, 0);
  const long growth = rss_end - rss_warm;
  if (rstar::test::rss_is_judged()) {
    EXPECT_LT(growth, std::max(rss_warm / 20, rstar::test::rss_growth_bound_kb(4096)))
        << "rstar-server grew from " << rss_warm << " kB to " << rss_end << " kB";
  }

  std::printf(
      "flood: %zu hostile requests in %.1f s (%.0f/s, %zu write retries), all refused with their "
      "own status; well-behaved client: %d ok, p50 %.2f ms, max %.1f ms; server RSS %ld kB after "
      "the first %zu, %ld kB at the end (%+ld kB)\n",
      total, seconds, static_cast<double>(total) / seconds, write_timeouts, polite_ok.load(),
      polite_p50, polite_max, rss_warm, warm_up, rss_end, growth);
  EXPECT_EQ(server.stop().code, 0);
}

/// The request id of A's first request, outside the ids counted after it.
constexpr std::uint64_t kWarmUpId = std::uint64_t{1} << 40;

/// Client A's part: requests for a map nobody published (each refused at intake: a reply the
/// server writes at once), without taking a reply, until DDS pushes back. Returns how many it
/// wrote. First one request whose reply it takes, so that A's reader is matched on the server
/// before the stall (the server parks a reply to an unmatched reader for at most 500 ms:
/// server/README.md, "The server"), and the exact count below cannot lose a reply to discovery.
std::size_t write_until_pushed_back(test::RawClient& a) {
  const wire::PlanRequestMsg unknown =
      wire::to_request(core::Query{}, wire::MapRefMsg{"no-such-map", 0}, 0);
  {
    wire::PlanRequestMsg msg = unknown;
    msg.request_id = kWarmUpId;
    bool answered = false;
    const auto deadline = Clock::now() + kPatience;
    for (auto next_write = Clock::now(); !answered && Clock::now() < deadline;) {
      if (Clock::now() >= next_write) {  // again: the first may be the one lost
        a.requests().write(msg);
        next_write = Clock::now() + 2s;
      }
      a.take_replies([&] { return answered || Clock::now() >= next_write; },
                     [&](const wire::PlanReplyMsg& r) { answered |= r.request_id == kWarmUpId; });
    }
    EXPECT_TRUE(answered) << "no reply to A's first request";
  }
  constexpr std::size_t kMost = 20'000;
  std::size_t written = 0;
  while (written < kMost) {
    wire::PlanRequestMsg msg = unknown;
    msg.request_id = written + 1;
    try {
      a.requests().write(msg);
      ++written;
    } catch (const wire::dds::Error& e) {
      EXPECT_EQ(e.code(), wire::dds::Error::kTimeout) << e.what();
      break;
    }
  }
  return written;
}

/// True once `child` has printed `line` (a line of its own), false if it has not within
/// kPatience.
bool await_line(const ChildProcess& child, const std::string& line) {
  const auto start = Clock::now();
  while (child.started() && child.out().find(line + "\n") == std::string::npos) {
    if (Clock::now() - start >= kPatience) return false;
    std::this_thread::sleep_for(10ms);  // the poll interval of the wait
  }
  return child.started();
}

/// Client B: flood_peer, its own process, flooding for `seconds` and then waiting up to
/// `patience` for its replies. Returns once it has written 300 requests (it has matched the
/// server and its requests pile up behind A's replies), or has not within kPatience.
ChildProcess start_flood_peer(std::uint32_t domain, const std::string& partition, int seconds,
                              std::chrono::seconds patience) {
  ChildProcess flood({.argv = {RSTAR_FLOOD_PEER, std::to_string(domain), partition,
                               std::to_string(seconds), std::to_string(patience.count())},
                      .stdout_to = std::filesystem::path(testing::TempDir()) /
                                   ("flood_peer." + std::to_string(::getpid()) + "." +
                                    std::to_string(domain) + ".out")});
  await_line(flood, "flooding");
  return flood;
}

/// flood_peer's last line: "written N answered M duplicated D wrong W first_unanswered F
/// shed_reported S".
std::string last_line(std::string out) {
  while (!out.empty() && out.back() == '\n')
    out.pop_back();
  if (const auto nl = out.rfind('\n'); nl != std::string::npos) out.erase(0, nl + 1);
  return out;
}

/// A takes again: its replies, counted, until all `written` are answered (then 0.5 s more, for a
/// second copy of one) or kPatience passes.
struct Drained {
  test::ReplyTally tally;
  double seconds = 0;  ///< from the first take to the last reply
};
Drained take_until_answered(test::RawClient& a, std::size_t written) {
  const auto taking = Clock::now();
  test::ReplyTaker taker(a, StatusCode::unknown_map, written, kWarmUpId);
  while (taker.answered() < written && Clock::now() - taking < kPatience)
    std::this_thread::sleep_for(5ms);  // the poll interval of the wait
  // A quiet window for what must not come (a second copy of a reply): no condition marks the
  // absence of a duplicate, so the window only bounds how late one is still caught.
  std::this_thread::sleep_for(500ms);
  const double seconds = std::chrono::duration<double>(taker.last_reply() - taking).count();
  return {taker.finish(), seconds};
}

// A client that stops taking its replies holds the server's reply writer back (DDS reliability
// waits for every matched reader), and the requests that arrive meanwhile fill the server's
// request reader. Cyclone delivers a sample to a full reader by retrying on the thread that
// received it, and in its default synchronous delivery that thread also carries the
// acknowledgements the reply writer waits for: the two then wait for each other, and the server
// answers one reply per kReplyPatience (30 s) from then on, even once the client takes again (CI
// saw it in the flood above). Here client A stops taking until its writes are pushed back, a
// second client process floods meanwhile, then A takes again: every request of both must be
// answered, and a well-behaved client served again.
TEST(Flood, AClientThatStopsTakingItsRepliesDoesNotWedgeTheServer) {
  constexpr std::uint32_t kStallDomain = kDomain + 1;
  const std::string partition = test::unique_partition();
  ChildProcess server = start_server(kStallDomain, partition, {"--queue", "64"});
  ASSERT_GT(server.pid(), 0) << server.error();

  test::RawClient stalled(kStallDomain, partition);
  ASSERT_TRUE(stalled.connect(kPatience));
  TestClient polite(kStallDomain, partition);
  ASSERT_TRUE(polite.connect());
  polite.send(test::quick_request(1));
  const auto first = polite.reply_to(1);
  ASSERT_TRUE(first.has_value());
  ASSERT_EQ(first->status, StatusCode::ok) << first->message;

  const std::size_t written = write_until_pushed_back(stalled);
  ASSERT_GT(written, 0u);

  // B floods from its own process for 3 s while A still does not take.
  ChildProcess flood = start_flood_peer(kStallDomain, partition, 3, kPatience);
  ASSERT_TRUE(flood.started()) << flood.error();
  ASSERT_NE(flood.out().find("flooding"), std::string::npos) << "the second client did not flood";
  // A stays stalled until B has flooded its 3 s (its line "flooded").
  ASSERT_TRUE(await_line(flood, "flooded")) << "the second client never finished flooding";

  // A takes again: every request it wrote is answered, once.
  const Drained a = take_until_answered(stalled, written);
  EXPECT_EQ(a.tally.answered, written)
      << "the server stopped answering A after " << a.tally.answered;
  EXPECT_EQ(a.tally.duplicated, 0u);
  EXPECT_EQ(a.tally.wrong, 0u);

  // B got every reply it was owed.
  const auto b = flood.wait_for(4 * kPatience + 10s);  // its longest wait, 4 × its patience
  ASSERT_TRUE(b.has_value()) << "the second client was still waiting for its replies";
  EXPECT_EQ(b->code, 0) << flood.out();

  // And the well-behaved client is served again.
  const auto t0 = Clock::now();
  polite.send(test::quick_request(2));
  const auto again = polite.reply_to(2);
  const double polite_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  ASSERT_TRUE(again.has_value()) << "no reply to the well-behaved client";
  EXPECT_EQ(again->status, StatusCode::ok) << again->message;

  std::printf(
      "stalled client A: %zu requests written before DDS pushed back, all %zu answered %.2f s "
      "after it took again; second client B: %s; well-behaved client then served in %.1f ms\n",
      written, a.tally.answered, a.seconds, last_line(flood.out()).c_str(), polite_ms);
  EXPECT_EQ(server.stop().code, 0);
}

// The same stall with a server that may hold only 200 replies: past them it sheds (takes requests
// and drops them unanswered, so that its receive thread never stops), counts each, and says so
// in its status; every request it did not shed is answered once, and it serves again after.
TEST(Flood, PastItsLimitOfHeldRepliesTheServerShedsCountsAndRecovers) {
  constexpr std::uint32_t kShedDomain = kDomain + 3;
  const std::string partition = test::unique_partition();
  ChildProcess server =
      start_server(kShedDomain, partition,
                   {"--queue", "64", "--max-held-replies", "200", "--status-period-ms", "100"});
  ASSERT_GT(server.pid(), 0) << server.error();

  test::RawClient stalled(kShedDomain, partition);
  ASSERT_TRUE(stalled.connect(kPatience));
  TestClient polite(kShedDomain, partition);
  ASSERT_TRUE(polite.connect());
  const std::size_t written = write_until_pushed_back(stalled);
  ASSERT_GT(written, 0u);

  ChildProcess flood = start_flood_peer(kShedDomain, partition, 3, 8s);
  ASSERT_TRUE(flood.started()) << flood.error();
  ASSERT_NE(flood.out().find("flooding"), std::string::npos) << "the second client did not flood";
  ASSERT_TRUE(await_line(flood, "flooded")) << "the second client never finished flooding";

  // A takes again, from now to the end (its requests written after the limit was reached were
  // shed too), so that its reader never fills and holds up this process's receive thread.
  test::ReplyTaker a_taker(stalled, StatusCode::unknown_map, written, kWarmUpId);

  const auto b_exit = flood.wait_for(kPatience);
  unsigned long long b_written = 0, b_answered = 0, b_duplicated = 0, b_wrong = 0, b_first = 0,
                     b_shed_reported = 0;
  const std::string b_said = last_line(flood.out());
  const int b_fields =
      std::sscanf(b_said.c_str(),
                  "written %llu answered %llu duplicated %llu wrong %llu first_unanswered %llu "
                  "shed_reported %llu",
                  &b_written, &b_answered, &b_duplicated, &b_wrong, &b_first, &b_shed_reported);

  // What the server shed is exactly what A and B were not answered, and its status says so.
  const auto unanswered = [&] {
    return static_cast<std::uint64_t>(written - a_taker.answered() + (b_written - b_answered));
  };
  std::uint64_t last_shed = 0;
  const auto status = polite.await_status([&](const wire::ServerStatusMsg& s) {
    last_shed = s.shed;
    return b_fields == 6 && s.shed >= unanswered();
  });
  const test::ReplyTally a_tally = a_taker.finish();
  ASSERT_TRUE(b_exit.has_value()) << "the second client did not finish";
  ASSERT_EQ(b_fields, 6) << flood.out();
  // The status went on while the reply writer waited (B, in its own process, read it then).
  EXPECT_GT(b_shed_reported, 0u) << "no status reported shedding while it happened";
  EXPECT_EQ(b_duplicated, 0u);
  EXPECT_EQ(b_wrong, 0u);
  EXPECT_LT(b_answered, b_written) << "nothing was shed: 200 held replies were never reached";
  EXPECT_EQ(a_tally.duplicated, 0u);
  EXPECT_EQ(a_tally.wrong, 0u);
  ASSERT_TRUE(status.has_value()) << "no status with shed >= " << unanswered() << " (the last said "
                                  << last_shed << "; A " << written << " written, "
                                  << a_tally.answered << " answered; B " << b_said << ")";
  EXPECT_EQ(status->shed, unanswered());
  EXPECT_EQ(status->reply_failures, 0u);

  // And the server serves again.
  polite.send(test::quick_request(1));
  const auto again = polite.reply_to(1);
  ASSERT_TRUE(again.has_value()) << "no reply after shedding";
  EXPECT_EQ(again->status, StatusCode::ok) << again->message;
  std::printf(
      "A: %zu written, %zu answered; B: %llu written, %llu answered; shed %llu (status says "
      "%llu); B said: %s\n",
      written, a_tally.answered, b_written, b_answered,
      static_cast<unsigned long long>(unanswered()), static_cast<unsigned long long>(status->shed),
      b_said.c_str());
  EXPECT_EQ(server.stop().code, 0);
}

// Maps from several clients: with the topic's 64-instance limit on the server's map reader, and
// each client's writer keeping its maps registered, a sample of a 65th map was one the reader
// could not store, which Cyclone retries on the receive thread for as long as the reader is
// full: the server heard nothing more. Now the reader takes any number and the server holds 64
// grids, refusing the rest by name.
TEST(Flood, MapsFromSeveralClientsBeyondTheMapLimitDoNotStopTheServer) {
  constexpr std::uint32_t kMapDomain = kDomain + 2;
  const std::string partition = test::unique_partition();
  // Each client may hold 40 (past the default quota of 16), so that together they reach the
  // server's 64.
  ChildProcess server = start_server(kMapDomain, partition, {"--max-maps-per-client", "40"});
  ASSERT_GT(server.pid(), 0) << server.error();
  TestClient a(kMapDomain, partition), b(kMapDomain, partition);
  ASSERT_TRUE(a.connect());
  ASSERT_TRUE(b.connect());
  const wire::OccupancyGridMsg occupancy = wire::to_occupancy(test::small_grid());
  for (int i = 0; i < 40; ++i) {
    a.publish({"a-" + std::to_string(i), 1, occupancy});
    b.publish({"b-" + std::to_string(i), 1, occupancy});
  }
  // Maps and requests are different topics, unordered between them: the maps are in the server's
  // reader before the requests that name them are sent.
  ASSERT_TRUE(a.maps_delivered());
  ASSERT_TRUE(b.maps_delivered());
  // A request by inline grid, then one by reference: each is answered (ok, or unknown_map for
  // a map the server could not hold), neither lost.
  a.send(test::quick_request(1));
  const auto inline_reply = a.reply_to(1);
  ASSERT_TRUE(inline_reply.has_value()) << "the server stopped answering after 80 maps";
  EXPECT_EQ(inline_reply->status, StatusCode::ok) << inline_reply->message;
  core::Query q;
  q.start = {2, 2};
  q.goal = {29, 3};
  q.algorithm = core::Algorithm::astar;
  // Every map by reference: the server holds 64 grids, and names its limit for the others.
  int ok = 0, refused = 0;
  std::uint64_t id = 2;
  for (const char* who : {"a-", "b-"}) {
    for (int i = 0; i < 40; ++i, ++id) {
      b.send(wire::to_request(q, wire::MapRefMsg{who + std::to_string(i), 0}, id));
      const auto r = b.reply_to(id);
      ASSERT_TRUE(r.has_value()) << "no reply for map " << who << i;
      if (r->status == StatusCode::ok) {
        ++ok;
      } else {
        EXPECT_EQ(r->status, StatusCode::unknown_map);
        EXPECT_THAT(r->message, ::testing::HasSubstr("holds 64 maps")) << r->message;
        ++refused;
      }
    }
  }
  EXPECT_EQ(ok, 64);
  EXPECT_EQ(refused, 16);
  EXPECT_EQ(server.stop().code, 0);
}

}  // namespace
}  // namespace rstar::server
