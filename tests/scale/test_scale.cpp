// Scale-out over DDS with real rstar-server processes on loopback: each request planned once
// across two or three servers, the common partition with one server, duplicates, kill -9 of a
// server during a load run (failover, every request accounted for, a restarted server rejoins),
// what a request outstanding on a killed server ends with (lost when its deadline comes first,
// server_lost when no other server is live), a killed client leaving nothing behind, and
// wait_for_maps waiting for every server. Domains 228, 213, 176..179, 189 and 190 (232, also
// assigned, is unusable with the loopback configuration: its ports pass 65535 from participant
// index 63).

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <future>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "load/load_engine.hpp"
#include "load/load_report.hpp"
#include "rstar/client/client.hpp"
#include "rstar/core/testbed.hpp"

namespace rstar::client {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using test::ChildOptions;
using test::ChildProcess;

/// Waits that end this way only when a test fails.
constexpr auto kPatience = 60s;
constexpr auto kWait = std::chrono::duration_cast<std::chrono::milliseconds>(kPatience);

bool eventually(const std::function<bool()>& condition) {
  const auto deadline = Clock::now() + kPatience;
  while (!condition()) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(5ms);  // the poll interval of the wait, deciding nothing
  }
  return true;
}

std::string unique_partition() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return "rstar-scale-test/" + std::to_string(::getpid()) + "/" + info->name();
}

std::string server_id(const std::string& name) {
  return "scale-" + name + "-" + std::to_string(::getpid());
}

/// The loopback configuration with a 2 s participant lease, for processes a test kills.
const std::string kShortLease = std::string("CYCLONEDDS_URI=file://") + RSTAR_SHORT_LEASE_CONFIG;

/// rstar-server as a child process, SIGKILLed if the test leaves it running.
std::unique_ptr<ChildProcess> start_server(std::uint32_t domain, const std::string& partition,
                                           const std::string& id, int workers = 1,
                                           const std::vector<std::string>& env = {}) {
  auto child = std::make_unique<ChildProcess>(
      ChildOptions{.argv = {RSTAR_SERVER_BINARY, "--domain", std::to_string(domain), "--partition",
                            partition, "--server-id", id, "--workers", std::to_string(workers),
                            "--status-period-ms", "50", "--log-level", "warn"},
                   .env = env});
  EXPECT_TRUE(child->started()) << child->error();
  return child;
}

ClientOptions options_for(std::uint32_t domain, const std::string& partition) {
  ClientOptions o;
  o.domain = domain;
  o.partitions = {partition};
  return o;
}

/// The live servers' statuses by id, once `count` are listed.
std::map<std::string, ServerInfo> await_servers(Client& client, std::size_t count) {
  std::map<std::string, ServerInfo> out;
  eventually([&] {
    out.clear();
    for (const ServerInfo& s : client.servers(100ms))
      out[s.id] = s;
    return out.size() >= count;
  });
  return out;
}

/// A request that plans for a while (a 501×501 testbed grid, A*), so that load builds up.
Request testbed_request(const core::TestbedTask& task) {
  Request r;
  r.grid = task.grid;
  r.query.start = task.start;
  r.query.goal = task.goal;
  r.query.algorithm = core::Algorithm::astar;
  return r;
}

core::TestbedTask task(std::int32_t size = 201) {
  core::TestbedOptions o;
  o.size = size;
  return core::generate_testbed(core::TestbedType::rect, 1, o);
}

/// Plans small batches until each server in `ids` has answered one. A status seen is not yet a
/// writer matched to that server's partition; until it is, the client sends elsewhere.
bool each_serves(Client& client, const std::set<std::string>& ids) {
  const core::TestbedTask t = task(51);
  std::set<std::string> seen;
  return eventually([&] {
    std::vector<std::future<Result>> batch;
    for (std::size_t i = 0; i < 2 * ids.size(); ++i)
      batch.push_back(client.plan_async(testbed_request(t), kWait));
    for (auto& f : batch) {
      const Result r = f.get();
      if (r.ok()) seen.insert(r.server_id);
    }
    return std::includes(seen.begin(), seen.end(), ids.begin(), ids.end());
  });
}

/// Several clients plan `per_client` requests each, 8 in flight per client, across `servers`
/// servers: each request is planned by exactly one of them.
void every_request_planned_once(std::uint32_t domain, std::size_t servers) {
  const std::string partition = unique_partition();
  std::vector<std::unique_ptr<ChildProcess>> children;
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < servers; ++i) {
    ids.push_back(server_id("once" + std::to_string(i)));
    children.push_back(start_server(domain, partition, ids.back()));
    ASSERT_TRUE(children.back()->started());
  }
  constexpr std::size_t kClients = 3, kPerClient = 60, kInFlight = 8;
  const core::TestbedTask t = task();
  std::vector<std::unique_ptr<Client>> clients;
  for (std::size_t c = 0; c < kClients; ++c) {
    clients.push_back(std::make_unique<Client>(options_for(domain, partition)));
    ASSERT_TRUE(clients.back()->wait_for_server(kWait));
    ASSERT_EQ(await_servers(*clients.back(), servers).size(), servers);
  }
  std::mutex mutex;
  std::map<std::string, std::size_t> answered_by;
  std::size_t ok = 0;
  std::vector<std::thread> threads;
  for (std::size_t c = 0; c < kClients; ++c) {
    threads.emplace_back([&, c] {
      std::vector<std::future<Result>> window;
      for (std::size_t i = 0; i < kPerClient; ++i) {
        window.push_back(clients[c]->plan_async(testbed_request(t), kWait));
        if (window.size() == kInFlight || i + 1 == kPerClient) {
          for (auto& f : window) {
            const Result r = f.get();
            std::lock_guard lock(mutex);
            ++answered_by[r.server_id];
            ok += r.ok() ? 1 : 0;
          }
          window.clear();
        }
      }
    });
  }
  for (auto& th : threads)
    th.join();
  EXPECT_EQ(ok, kClients * kPerClient);
  for (const std::string& id : ids) {
    SCOPED_TRACE(id);
    EXPECT_GT(answered_by[id], 0u) << "every server takes work";
  }
  // The servers' own counts: the sum of served equals the requests (nothing planned twice).
  // Read once every server is idle (nothing queued or running): a second copy of a request still
  // on its way through a server would show there, so the counts are final.
  std::uint64_t served = 0, duplicates = 0;
  ASSERT_TRUE(eventually([&] {
    served = duplicates = 0;
    bool idle = true;
    for (const auto& [id, s] : await_servers(*clients[0], servers)) {
      served += s.served;
      duplicates += s.duplicates;
      idle = idle && s.queue_depth == 0 && s.in_flight == 0;
    }
    return idle && served >= kClients * kPerClient;
  }));
  EXPECT_EQ(served, kClients * kPerClient);
  EXPECT_EQ(duplicates, 0u);
  for (const auto& client : clients)
    EXPECT_EQ(client->dropped_replies(), 0u) << "one reply per request";
}

TEST(Scale, TwoServersPlanEveryRequestExactlyOnce) {
  every_request_planned_once(228, 2);
}

TEST(Scale, ThreeServersPlanEveryRequestExactlyOnce) {
  every_request_planned_once(176, 3);
}

TEST(Scale, WithOneServerAClientThatChoosesNoneStillPlans) {
  const std::string partition = unique_partition();
  const std::string id = server_id("common");
  const auto server = start_server(177, partition, id);
  ClientOptions o = options_for(177, partition);
  o.choose_server = false;
  Client client(o);
  ASSERT_TRUE(client.wait_for_server(kWait));
  const core::TestbedTask t = task(51);
  for (int i = 0; i < 5; ++i) {
    const Result r = client.plan(testbed_request(t), kWait);
    EXPECT_EQ(r.status, Status::ok) << r.message;
    EXPECT_EQ(r.server_id, id);
  }
  // A client that has not seen a status yet sends there too (a fresh client, no wait).
  Client eager(options_for(177, partition));
  ASSERT_TRUE(eager.wait_for_server(kWait));
  EXPECT_EQ(eager.plan(testbed_request(t), kWait).status, Status::ok);
}

TEST(Scale, WaitForMapsReturnsOnlyOnceEveryServerHoldsThePublishedMaps) {
  const std::string partition = unique_partition();
  const std::string a = server_id("maps-a"), b = server_id("maps-b");
  const auto server_a = start_server(213, partition, a);
  const auto server_b = start_server(213, partition, b);
  Client client(options_for(213, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  ASSERT_EQ(await_servers(client, 2).size(), 2u);
  ASSERT_TRUE(each_serves(client, {a, b}));
  ASSERT_TRUE(client.wait_for_maps(kWait)) << "nothing published yet: nothing to wait for";
  // Small maps: the map writer holds only some tens of kB unacknowledged before a write times
  // out. Cyclone waits only for readers that have answered the writer once: a first map, so that
  // both servers' map readers have (a reader that matched moments ago is not waited for).
  const core::TestbedTask t = task(51);
  client.publish_map("wait-first", 1, t.grid);
  ASSERT_TRUE(client.wait_for_maps(kWait));

  // b stopped (SIGSTOP: its DDS lease runs on, so it stays matched) cannot acknowledge.
  ASSERT_EQ(::kill(server_b->pid(), SIGSTOP), 0);
  constexpr int kMaps = 6;
  for (int m = 0; m < kMaps; ++m)
    client.publish_map("wait-" + std::to_string(m), 1, t.grid);
  EXPECT_FALSE(client.wait_for_maps(400ms)) << "b has not received them";
  ASSERT_EQ(::kill(server_b->pid(), SIGCONT), 0);
  ASSERT_TRUE(client.wait_for_maps(kWait));

  // Every request right after plans on its map, on either server: none ends unknown_map.
  std::map<std::string, int> answered_by;
  for (int i = 0; i < 4 * kMaps; ++i) {
    Request r = testbed_request(t);
    r.grid = MapRef{"wait-" + std::to_string(i % kMaps), 1};
    const Result result = client.plan(r, kWait);
    EXPECT_EQ(result.status, Status::ok) << result.message;
    ++answered_by[result.server_id];
  }
  EXPECT_GT(answered_by[a], 0);
  EXPECT_GT(answered_by[b], 0);
}

/// A load run through cli::run_load, each sample kept.
struct LoadRun {
  std::vector<cli::LoadSample> samples;
  cli::LoadSummary summary;
  std::string report;
};

cli::Workload small_workload() {
  core::TestbedOptions o;
  o.size = 101;
  return cli::testbed_workload(core::TestbedType::rect, 1, 10, o);
}

LoadRun run_load(Client& client, cli::Workload workload, std::uint64_t requests,
                 const std::function<void(std::size_t)>& on_sample = {}) {
  cli::LoadOptions o;
  o.concurrency = 8;
  o.requests = requests;
  o.reply_wait = 20s;
  o.planner.algorithm = "astar";
  cli::prepare_grids(client, workload, false, o.planner, kWait);
  LoadRun run;
  std::mutex mutex;
  cli::run_load(client, workload, o, [&](const cli::LoadSample& s) {
    std::size_t n = 0;
    {
      std::lock_guard lock(mutex);
      run.samples.push_back(s);
      run.summary.add(s);
      n = run.samples.size();
    }
    if (on_sample) on_sample(n);
  });
  cli::LoadSettings settings;
  settings.concurrency = o.concurrency;
  settings.requests = requests;
  settings.reply_wait_ms = 20000;
  std::ostringstream text;
  cli::write_summary_text(text, settings, run.summary);
  run.report = text.str();
  return run;
}

TEST(Scale, KillNineOfAServerDuringALoadRunFailsOverAndARestartedServerRejoins) {
  constexpr std::uint32_t kDomain = 178;
  const std::string partition = unique_partition();
  const std::string a = server_id("a"), b = server_id("b");
  auto server_a = start_server(kDomain, partition, a, 1, {kShortLease});
  auto server_b = start_server(kDomain, partition, b, 1, {kShortLease});
  Client client(options_for(kDomain, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  ASSERT_EQ(await_servers(client, 2).size(), 2u);
  ASSERT_TRUE(each_serves(client, {a, b}));  // b takes work before it is killed

  // Kill -9 server b once a fifth of the run is done; the run goes on.
  constexpr std::uint64_t kRequests = 3000;
  std::atomic<bool> killed{false};
  Clock::time_point killed_at{};
  std::thread killer;
  std::mutex kill_mutex;
  const LoadRun run = run_load(client, small_workload(), kRequests, [&](std::size_t n) {
    if (n < kRequests / 5 || killed.exchange(true)) return;
    std::lock_guard lock(kill_mutex);
    killed_at = Clock::now();
    server_b->kill();
  });
  ASSERT_TRUE(killed.load());
  const cli::LoadSummary& s = run.summary;
  std::cout << run.report;
  // Every request accounted for, once: by its first server, after failover, or failed.
  EXPECT_EQ(s.requests(), kRequests);
  EXPECT_EQ(s.first_server() + s.after_failover() + s.lost() + s.server_lost(), kRequests);
  EXPECT_EQ(s.no_server(), 0u);
  EXPECT_GT(s.after_failover(), 0u) << "requests outstanding on b at the kill went to a";
  ASSERT_TRUE(s.servers().contains(b)) << "b answered before it died";
  EXPECT_GT(s.servers().at(b), 0u);
  EXPECT_NE(run.report.find("after failover"), std::string::npos);
  // The time from the kill to the first re-sent request answered (a figure, not a check).
  std::int64_t first_failover_us = INT64_MAX;
  std::int64_t kill_us = 0;
  for (const cli::LoadSample& x : run.samples) {
    if (x.failovers > 0) first_failover_us = std::min(first_failover_us, x.finished_us);
  }
  {
    std::vector<std::int64_t> finished;
    for (const cli::LoadSample& x : run.samples)
      finished.push_back(x.finished_us);
    std::sort(finished.begin(), finished.end());
    kill_us = finished[kRequests / 5 - 1];
  }
  std::cout << "failover: first re-sent request answered " << (first_failover_us - kill_us) / 1000
            << " ms after the kill\n";
  EXPECT_EQ(client.pending(), 0u);

  // Restarted with the same id, b rejoins and takes work.
  server_b = start_server(kDomain, partition, b, 1, {kShortLease});
  ASSERT_TRUE(eventually([&] {
    for (const ServerInfo& info : client.servers())
      if (info.id == b) return true;
    return false;
  }));
  ASSERT_TRUE(each_serves(client, {a, b}));
  const LoadRun again = run_load(client, small_workload(), 400);
  std::cout << again.report;
  EXPECT_EQ(again.summary.first_server(), 400u);
  ASSERT_TRUE(again.summary.servers().contains(b));
  EXPECT_GT(again.summary.servers().at(b), 0u);
  (void)first_failover_us;
}

/// A request that keeps a worker busy for a second in release (A* around a wall down the middle
/// of an open 3000² grid, through a gap at the far end: 1.0-1.3 s here), which the server never
/// ends itself. Under a sanitizer (3-15x slower) a quarter of the cells, so that four in a row
/// still fit one planning budget.
#ifdef RSTAR_SANITIZED
constexpr int kBlockingSide = 1500;
#else
constexpr int kBlockingSide = 3000;
#endif

core::Grid blocking_grid() {
  constexpr int kSide = kBlockingSide;
  core::Grid grid(kSide, kSide);
  for (int y = 0; y < kSide - 1; ++y)
    grid.set_blocked({kSide / 2, y}, true);
  return grid;
}

Request blocking_request() {
  constexpr int kSide = kBlockingSide;
  Request r;
  r.grid = blocking_grid();
  r.query.start = {kSide / 2 - 50, 8};
  r.query.goal = {kSide / 2 + 50, 8};
  r.query.algorithm = core::Algorithm::astar;
  r.planning_timeout = kWait;
  return r;
}

/// A small request the server never ends itself, to queue behind a blocking one.
Request queued_request() {
  Request r = testbed_request(task(51));
  r.planning_timeout = kWait;
  return r;
}

/// The status of server `id` once `done` holds for it (false after kPatience).
bool status_shows(Client& client, const std::string& id,
                  const std::function<bool(const ServerInfo&)>& done) {
  return eventually([&] {
    for (const ServerInfo& s : client.servers())
      if (s.id == id && done(s)) return true;
    return false;
  });
}

std::size_t count_status(const std::vector<Result>& results, Status status) {
  return static_cast<std::size_t>(std::count_if(
      results.begin(), results.end(), [&](const Result& r) { return r.status == status; }));
}

// The claim (server/README.md, Scale-out; README.md, Limits): a request outstanding on a server
// that goes away is re-sent elsewhere while its deadline allows, once "else it ends server_lost"
// (corrected since to what this test shows).
// Measured: a request whose wait ends before the loss is noticed (b's status liveliness lapses 3 s
// after its last status; its participant lease is Cyclone's default 10 s here) reaches its deadline
// first and ends `lost` ("no reply within"), as any unanswered request does, although a is live; it
// is never re-sent and never `server_lost`. A request with a long wait outstanding on b at the same
// kill is re-sent to a and answered there.
TEST(Scale, ARequestWhoseDeadlineComesBeforeTheFailoverEndsLostNotResent) {
  constexpr std::uint32_t kDomain = 189;
  const std::string partition = unique_partition();
  const std::string a = server_id("short-a"), b = server_id("short-b");
  auto server_a = start_server(kDomain, partition, a);
  auto server_b = start_server(kDomain, partition, b);
  Client client(options_for(kDomain, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  ASSERT_EQ(await_servers(client, 2).size(), 2u);
  ASSERT_TRUE(each_serves(client, {a, b}));

  // Two blocking requests on each server (the client sends to the least loaded), long waits:
  // once each shows one planning and one queued, its worker is busy for a whole blocking plan
  // at least, whatever the first one's progress. Their grid goes by reference, published once:
  // four 9 MB grids inline took longer to arrive than a quiet machine takes to plan one, and a
  // server never showed two at once (seen once in a ctest run).
  client.publish_map("blocking", 1, blocking_grid());
  ASSERT_TRUE(client.wait_for_maps(kWait));
  Request blocking = blocking_request();
  blocking.grid = MapRef{"blocking", 1};
  std::vector<std::future<Result>> blockers;
  for (int i = 0; i < 4; ++i)
    blockers.push_back(client.plan_async(blocking, 2 * kWait));
  for (const std::string& id : {a, b})
    ASSERT_TRUE(status_shows(
        client, id, [](const ServerInfo& s) { return s.in_flight == 1 && s.queue_depth == 1; }))
        << id << " does not hold two blocking requests";
  // Then short waits, queued behind them on both; b is killed once two are queued there.
  constexpr auto kShortWait = 2000ms;
  const auto submitted = Clock::now();
  std::vector<std::future<Result>> shorts;
  for (int i = 0; i < 6; ++i)
    shorts.push_back(client.plan_async(queued_request(), kShortWait));
  ServerInfo seen;
  ASSERT_TRUE(status_shows(client, b,
                           [&](const ServerInfo& s) {
                             seen = s;
                             return s.queue_depth >= 3;
                           }))
      << "b: " << seen.in_flight << " planning, " << seen.queue_depth << " queued";
  server_b->kill();
  const auto killed_at = Clock::now();
  ASSERT_LT(killed_at - submitted, kShortWait) << "b was killed after the short waits had ended";

  std::vector<Result> short_results;
  for (auto& f : shorts)
    short_results.push_back(f.get());
  // Those queued on b at the kill end lost; a may answer its own once its blocking one is done.
  for (const Result& r : short_results) {
    SCOPED_TRACE(r.request_id);
    std::cout << "short wait: " << to_string(r.status) << " from '" << r.server_id << "' "
              << r.message << "\n";
    EXPECT_EQ(r.failovers, 0u) << "re-sent although its deadline had passed";
    if (r.status == Status::lost) {
      EXPECT_GE(r.latency, kShortWait) << "ended before its deadline";
    } else {
      EXPECT_EQ(r.status, Status::ok) << r.message;
      EXPECT_EQ(r.server_id, a) << "b answered after it was killed";
    }
  }
  EXPECT_GE(count_status(short_results, Status::lost), 2u) << "the two queued on b, at least";
  EXPECT_EQ(count_status(short_results, Status::server_lost), 0u);
  // The blocking requests: a's answered by a, b's re-sent to a and answered there.
  std::size_t failed_over = 0;
  for (auto& f : blockers) {
    const Result r = f.get();
    std::cout << "blocking request: " << to_string(r.status) << " from " << r.server_id << " after "
              << r.failovers << " failovers, planned in " << r.telemetry.time_us / 1000 << " ms\n";
    EXPECT_EQ(r.status, Status::ok) << r.message;
    EXPECT_EQ(r.server_id, a);
    failed_over += r.failovers;
  }
  EXPECT_EQ(failed_over, 2u) << "b's two blocking requests, once each";
  EXPECT_EQ(client.pending(), 0u);
}

// server_lost is what a request outstanding on a server that goes away ends with when its
// deadline is still ahead and no other live server can take it: with one server, the requests
// it held end server_lost once its loss is noticed (within its 2 s lease or the 3 s status
// liveliness), long before their 60 s wait.
TEST(Scale, RequestsOutstandingOnTheOnlyServerWhenItDiesEndServerLost) {
  constexpr std::uint32_t kDomain = 190;
  const std::string partition = unique_partition();
  const std::string b = server_id("only-b");
  auto server_b = start_server(kDomain, partition, b, 1, {kShortLease});
  Client client(options_for(kDomain, partition));
  ASSERT_TRUE(client.wait_for_server(kWait));
  ASSERT_TRUE(each_serves(client, {b}));

  std::vector<std::future<Result>> futures;
  futures.push_back(client.plan_async(blocking_request(), kWait));
  for (int i = 0; i < 2; ++i)
    futures.push_back(client.plan_async(queued_request(), kWait));
  ASSERT_TRUE(status_shows(
      client, b, [](const ServerInfo& s) { return s.in_flight == 1 && s.queue_depth == 2; }));
  server_b->kill();
  const auto killed_at = Clock::now();
  for (auto& f : futures) {
    const Result r = f.get();
    SCOPED_TRACE(r.request_id);
    EXPECT_EQ(r.status, Status::server_lost) << r.message;
    EXPECT_LT(r.latency, kWait / 2) << "it waited out its deadline instead";
  }
  std::cout
      << "ended server_lost "
      << std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - killed_at).count()
      << " ms after the kill\n";
  EXPECT_EQ(client.pending(), 0u);
}

TEST(Scale, AClientKilledMidRunLeavesNothingBehindOnTheServer) {
  constexpr std::uint32_t kDomain = 179;
  const std::string partition = unique_partition();
  const std::string id = server_id("orphans");
  const auto server = start_server(kDomain, partition, id, 1);
  // A real rstar-client load with far more in flight than the one worker plans (A* across a
  // 3001² grid), on the 2 s lease: its queue is long when it dies. Its requests' deadline is
  // the server's longest (60 s): with the default 5 s, a queue whose requests are all older
  // than 3 s (a slow build, whose load client waits for replies with its window full) expires
  // within the lease, and nothing is left to drop (seen once under ASan). The client is killed
  // once 40 requests are queued: with 10 the one worker planned them all within the lease in 1
  // of 5 ASan runs on a loaded machine (CI's ASan job saw it too), and nothing was left to drop.
  ChildProcess load({.argv = {RSTAR_CLIENT_BINARY,
                              "load",
                              "--domain",
                              std::to_string(kDomain),
                              "--partition",
                              partition,
                              "--testbed",
                              "rect",
                              "--testbed-count",
                              "1",
                              "--testbed-size",
                              "3001",
                              "--map-ref",
                              "-a",
                              "astar",
                              "-c",
                              "60",
                              "-d",
                              "120",
                              "--timeout-ms",
                              "60000",
                              "-q",
                              "--server-wait-ms",
                              "120000"},
                     .env = {kShortLease}});
  ASSERT_TRUE(load.started()) << load.error();
  Client observer(options_for(kDomain, partition));  // reads statuses, sends nothing
  auto status = [&]() -> std::optional<ServerInfo> {
    for (const ServerInfo& s : observer.servers(100ms))
      if (s.id == id) return s;
    return std::nullopt;
  };
  ASSERT_TRUE(eventually([&] {
    const auto s = status();
    return s && s->queue_depth >= 40 && s->clients == 1;
  })) << "the load client's work never queued up";
  load.kill();
  const auto killed_at = Clock::now();
  // The claim (server/README.md, The server): a killed client is forgotten at the next status once
  // its lease (2 s here) runs out: its queue dropped (abandoned), its running request left to
  // finish. The forgetting is judged against the lease plus 1.5 s for the lease check, the 50 ms
  // status and the observer's read. The running request (A* across 3001²) then ends in its own
  // time, which a sanitizer stretches 3-15x: it is waited for, not timed. Both waits go on to 22 s
  // so that a failure says how late.
  const auto lease = 2s;
  const auto bound = lease + 1500ms;
  const auto margin = lease + 20s;
  std::optional<ServerInfo> last;
  const auto wait_for = [&](const std::function<bool(const ServerInfo&)>& done) {
    while (Clock::now() - killed_at < margin) {
      last = status();
      if (last && done(*last)) return true;
      std::this_thread::sleep_for(20ms);  // the poll interval of the wait
    }
    return false;
  };
  const auto since_kill = [&] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - killed_at);
  };
  const bool forgotten =
      wait_for([](const ServerInfo& s) { return s.queue_depth == 0 && s.abandoned > 0; });
  const auto took = since_kill();
  ASSERT_TRUE(last.has_value());
  EXPECT_TRUE(forgotten) << "queue " << last->queue_depth << ", abandoned " << last->abandoned;
  EXPECT_LE(took, bound) << "the killed client was forgotten " << took.count()
                         << " ms after the kill, not within its 2 s lease and a status";
  const bool clean = wait_for(
      [](const ServerInfo& s) { return s.queue_depth == 0 && s.in_flight == 0 && s.clients == 0; });
  const auto finished = since_kill();
  EXPECT_TRUE(clean) << "queue " << last->queue_depth << ", in flight " << last->in_flight
                     << ", clients " << last->clients;
  EXPECT_GT(last->abandoned, 0u) << "queued work was dropped, not planned for nobody";
  std::cout << "killed client forgotten after " << took.count() << " ms (" << last->abandoned
            << " queued requests dropped); nothing in flight after " << finished.count() << " ms\n";
}

}  // namespace
}  // namespace rstar::client
