// rstar across three hosts made of network namespaces (a bridge in a switch namespace, a veth leg
// per host, multicast discovery on DDS domain 7): rstar-server binaries in hosts a and b, the
// rstar-client binary in host c. Plans cross the bridge, every request is answered, both servers
// are seen serving, and when the server in a is killed the one in b goes on serving.
//
// The servers split the work (each client sends each request to one server it chose from the
// ServerStatus topic): every request is planned once across a and b. A load run from c during which
// a is killed with SIGKILL fails over to b: every request is still answered ok.

#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "netns_test_util.hpp"

namespace rstar::netns {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using test::kDomain;
using test::kPatience;

/// `rstar-client status -f json` in `host`: one entry per live server.
json servers_seen(Hosts& hosts, const std::string& host) {
  const RunResult r = hosts.run(
      host, {RSTAR_CLIENT_BINARY, "status", "--domain", kDomain, "-f", "json", "--wait-ms", "3000"},
      kPatience);
  if (r.exit_code != 0) return json::array();
  return json::parse(r.out, nullptr, /*allow_exceptions=*/false);
}

/// Waits until the status seen from `host` satisfies `pred` (on the id → status map).
template <class Pred>
std::map<std::string, json> await_servers(Hosts& hosts, const std::string& host, Pred pred) {
  std::map<std::string, json> by_id;
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (std::chrono::steady_clock::now() < deadline) {
    by_id.clear();
    const json list = servers_seen(hosts, host);
    if (list.is_array()) {
      for (const auto& s : list)
        by_id[s.value("server_id", "")] = s;
    }
    if (pred(by_id)) return by_id;
    std::this_thread::sleep_for(200ms);  // the poll interval of the wait, deciding nothing
  }
  return by_id;
}

struct Load {
  RunResult run;
  json report;
};

/// `rstar-client load` in `host`, JSON report on stdout.
Load load(Hosts& hosts, const std::string& host, const std::vector<std::string>& extra) {
  std::vector<std::string> argv = {
      RSTAR_CLIENT_BINARY, "load", "--domain", kDomain, "-f", "json", "-q",
      "--server-wait-ms",  "60000"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  Load l;
  l.run = hosts.run(host, argv, kPatience * 2);
  l.report = json::parse(l.run.out, nullptr, /*allow_exceptions=*/false);
  return l;
}

std::int64_t ok_count(const json& report) {
  const json& statuses = report["statuses"];
  return statuses.is_object() ? statuses.value("ok", std::int64_t{0}) : 0;
}

TEST(MultiHost, ServersInTwoHostsServeAClientInAThirdAndSurviveLosingOne) {
  RSTAR_REQUIRE_NETNS();
  HostsOptions options;
  options.names = {"a", "b", "c"};
  Hosts hosts(options);
  const std::string id_a = "srv-a-" + std::to_string(::getpid());
  const std::string id_b = "srv-b-" + std::to_string(::getpid());
  auto server_a = hosts.spawn("a", test::server_args(id_a));
  auto server_b = hosts.spawn("b", test::server_args(id_b));

  // Both servers are seen from host c, across the bridge, each reporting from its own host.
  auto seen =
      await_servers(hosts, "c", [&](const auto& s) { return s.count(id_a) && s.count(id_b); });
  ASSERT_TRUE(seen.count(id_a) && seen.count(id_b))
      << "servers seen from c: " << seen.size() << "\nserver a: " << server_a->err()
      << "\nserver b: " << server_b->err();

  // `rstar-client plan` from c (a 501x501 testbed grid inline) succeeds, answered by a or b.
  const std::string map = "/tmp/" + hosts.netns("c") + "-rect.map";
  const RunResult made = hosts.run(
      "c", {RSTAR_CLIENT_BINARY, "generate", "--type", "rect", "--seed", "7", "--out", map},
      kPatience);
  ASSERT_EQ(made.exit_code, 0) << made.out << made.err;
  const RunResult plan = hosts.run(
      "c",
      {RSTAR_CLIENT_BINARY, "plan", "--domain", kDomain, "--map", map, "--start", "0,250", "--goal",
       "500,250", "--format", "json", "--log-level", "debug", "--server-wait-ms", "60000"},
      kPatience);
  std::remove(map.c_str());
  std::remove((map + ".scen").c_str());  // generate writes the task beside the map
  ASSERT_EQ(plan.exit_code, 0) << plan.out << plan.err;
  const json planned = json::parse(plan.out, nullptr, /*allow_exceptions=*/false);
  EXPECT_EQ(planned.value("status", ""), "ok") << plan.out;
  // The client's debug log names the server whose reply it kept.
  EXPECT_TRUE(plan.err.find("from '" + id_a + "'") != std::string::npos ||
              plan.err.find("from '" + id_b + "'") != std::string::npos)
      << plan.err;

  // Load from c: every request answered ok, each reply from a server in a or b. The grids travel
  // inline: `load --map-ref` waits only until one server holds each map (README, Limits), and the
  // other may still answer unknown_map for the first requests.
  constexpr int kRequests = 60;
  const Load both = load(
      hosts, "c",
      {"--testbed", "rect", "--testbed-count", "4", "-n", std::to_string(kRequests), "-c", "4"});
  ASSERT_EQ(both.run.exit_code, 0) << both.run.out << both.run.err;
  EXPECT_EQ(both.report.value("requests", 0), kRequests);
  EXPECT_EQ(ok_count(both.report), kRequests);
  EXPECT_EQ(both.report.value("lost", -1), 0);
  std::int64_t attributed = 0;
  for (const auto& [id, n] : both.report["servers"].items()) {
    EXPECT_TRUE(id == id_a || id == id_b) << "a reply from " << id;
    attributed += n.get<std::int64_t>();
  }
  EXPECT_EQ(attributed, kRequests);
  std::printf("multihost: %d requests from c, replies kept from %s\n", kRequests,
              both.report["servers"].dump().c_str());

  // Both servers served across the bridge (their own counters, published in their status every
  // 200 ms): wait until together they count every request and both are idle (nothing queued or
  // running, so a second copy of a request still on its way through one would show: the counts
  // are final).
  const auto served = [&](const std::map<std::string, json>& s, const std::string& id) {
    return s.count(id) ? s.at(id).value("served", std::int64_t{0}) : std::int64_t{0};
  };
  const auto idle = [&](const std::map<std::string, json>& s, const std::string& id) {
    return s.count(id) && s.at(id).value("queue_depth", -1) == 0 &&
           s.at(id).value("in_flight", -1) == 0;
  };
  seen = await_servers(hosts, "c", [&](const auto& s) {
    return served(s, id_a) > 0 && served(s, id_b) > 0 &&
           served(s, id_a) + served(s, id_b) >= kRequests + 1 && idle(s, id_a) && idle(s, id_b);
  });
  const std::int64_t served_a = seen[id_a].value("served", std::int64_t{0});
  const std::int64_t served_b = seen[id_b].value("served", std::int64_t{0});
  EXPECT_GT(served_a, 0);
  EXPECT_GT(served_b, 0);
  EXPECT_NE(seen[id_a].value("host", ""), "");
  std::printf("multihost: served a %lld, b %lld (of %d + 1 requests)\n",
              static_cast<long long>(served_a), static_cast<long long>(served_b), kRequests);
  // Each request planned once, by one of them (the plan, then the load).
  EXPECT_EQ(served_a + served_b, kRequests + 1);

  // The server in a dies without a word (SIGKILL) while c keeps 4 requests in flight: the ones
  // a held are sent again to b once a's liveliness lapses, and every request is answered ok.
  constexpr int kFailoverRequests = 3000;
  auto running =
      hosts.spawn("c", {RSTAR_CLIENT_BINARY, "load", "--domain", kDomain, "-f", "json", "-q",
                        "--server-wait-ms", "60000", "--testbed", "rect", "--testbed-count", "4",
                        "-n", std::to_string(kFailoverRequests), "-c", "4"});
  // Kill a once it has taken a share of this run.
  seen = await_servers(hosts, "c", [&](const auto& s) { return served(s, id_a) > served_a + 20; });
  EXPECT_GT(served(seen, id_a), served_a + 20) << "server a took no part in the run";
  server_a->signal(SIGKILL);
  EXPECT_FALSE(server_a->wait_exit(kPatience).has_value());  // killed by a signal
  const std::optional<int> load_exit = running->wait_exit(kPatience * 4);
  ASSERT_EQ(load_exit, 0) << running->out() << running->err();
  const json failover = json::parse(running->out(), nullptr, /*allow_exceptions=*/false);
  EXPECT_EQ(failover.value("requests", 0), kFailoverRequests);
  EXPECT_EQ(ok_count(failover), kFailoverRequests) << running->out();
  EXPECT_EQ(failover.value("lost", -1), 0);
  EXPECT_EQ(failover.value("failed_server_lost", -1), 0);
  EXPECT_GT(failover.value("after_failover", 0), 0) << "no request was in flight at a?";
  EXPECT_EQ(failover.value("first_server", 0) + failover.value("after_failover", 0),
            kFailoverRequests);
  std::printf(
      "multihost: kill -9 of a mid-run: %d requests, %lld by the first server, %lld after "
      "failover, replies from %s\n",
      kFailoverRequests, static_cast<long long>(failover.value("first_server", 0LL)),
      static_cast<long long>(failover.value("after_failover", 0LL)),
      failover["servers"].dump().c_str());

  // b alone goes on serving every request from c.
  const Load after = load(
      hosts, "c",
      {"--testbed", "rect", "--testbed-count", "4", "-n", std::to_string(kRequests), "-c", "4"});
  ASSERT_EQ(after.run.exit_code, 0) << after.run.out << after.run.err;
  EXPECT_EQ(ok_count(after.report), kRequests);
  EXPECT_EQ(after.report.value("lost", -1), 0);
  EXPECT_EQ(after.report["servers"].value(id_b, 0), kRequests) << after.report["servers"].dump();
  // The server in a disappears from c's view (its liveliness lease ends); b is still there.
  seen = await_servers(hosts, "c", [&](const auto& s) { return !s.count(id_a) && s.count(id_b); });
  EXPECT_FALSE(seen.count(id_a));
  EXPECT_TRUE(seen.count(id_b));

  server_b->signal(SIGTERM);
  EXPECT_EQ(server_b->wait_exit(kPatience), 0) << server_b->err();
}

}  // namespace
}  // namespace rstar::netns
