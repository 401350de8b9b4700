// Large inline grids over a faulty link: host c (the client) sits behind a link with delay and
// loss (netem where the kernel has it, else the user-space LinkEmulator), host a runs the server.
// Every request must be answered ok (the request and reply topics are reliable: a lost fragment is
// repaired, never a lost request). What is judged beside that, as lower bounds that cannot
// flake: with a delay D each way every round trip crosses c's link twice, so no request's end to
// end time is under 2 D (the load report's p50 is clamped to its exact minimum, so p50 >= 2 D
// holds whenever the minimum does); with loss the link dropped frames both ways (the emulator's
// counters) and every request was still answered ok. The figures — end-to-end p50/p99 and
// throughput on a plain link, with delay only and with delay and loss — are printed.
//
// RSTAR_NETFAULTS_REQUESTS sets the 501x501 requests per condition (default 12);
// RSTAR_NETFAULTS_GENERAL and RSTAR_NETFAULTS_INTERNAL add XML to the hosts' Cyclone
// configurations (inside <General> and <Internal>), to try tunings.

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "netns_test_util.hpp"

namespace rstar::netns {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using test::kDomain;
using test::kPatience;

int requests_per_condition() {
  if (const char* v = std::getenv("RSTAR_NETFAULTS_REQUESTS")) return std::stoi(v);
#ifdef RSTAR_SANITIZED
  return 4;
#else
  return 12;
#endif
}

struct Condition {
  const char* name;
  LinkFaults faults;
};

std::vector<Condition> conditions() {
  LinkFaults delay;
  delay.delay = 20ms;
  LinkFaults lossy = delay;
  lossy.loss = 0.05;
  return {{"plain link", {}}, {"20 ms each way", delay}, {"20 ms + 5 % loss each way", lossy}};
}

struct Figures {
  bool all_ok = false;
  std::string failure;
  double p50_ms = 0, p99_ms = 0, max_ms = 0, per_s = 0, mb_per_s = 0;
};

/// `rstar-client load` from c: `count` testbed grids of side `side`, inline, `in_flight` at once.
Figures run_load(Hosts& hosts, int side, int count, int in_flight) {
  const RunResult r = hosts.run("c",
                                {RSTAR_CLIENT_BINARY,
                                 "load",
                                 "--domain",
                                 kDomain,
                                 "--testbed",
                                 "rect",
                                 "--testbed-size",
                                 std::to_string(side),
                                 "--testbed-count",
                                 std::to_string(std::min(count, 4)),
                                 "-n",
                                 std::to_string(count),
                                 "-c",
                                 std::to_string(in_flight),
                                 "--algorithm",
                                 "astar",
                                 "--timeout-ms",
                                 "60000",
                                 "--reply-wait-ms",
                                 "300000",
                                 "--server-wait-ms",
                                 "60000",
                                 "-q",
                                 "-f",
                                 "json"},
                                kPatience * 5);
  Figures f;
  const json j = json::parse(r.out, nullptr, /*allow_exceptions=*/false);
  if (r.exit_code != 0 || j.is_discarded()) {
    f.failure = "exit " + (r.exit_code ? std::to_string(*r.exit_code) : std::string("none")) +
                "\n" + r.out + r.err;
    return f;
  }
  const json& e2e = j["latency_us"]["end_to_end"];
  f.p50_ms = e2e.value("p50", 0.0) / 1000;
  f.p99_ms = e2e.value("p99", 0.0) / 1000;
  f.max_ms = e2e.value("max", 0.0) / 1000;
  f.per_s = j.value("throughput_per_s", 0.0);
  f.mb_per_s = f.per_s * side * side / 1e6;
  f.all_ok = j["statuses"].value("ok", 0) == count && j.value("lost", -1) == 0;
  if (!f.all_ok) f.failure = j.dump(2);
  return f;
}

TEST(NetFaults, LargeInlineGridsArriveUnderDelayAndLoss) {
  RSTAR_REQUIRE_NETNS();
  HostsOptions options;
  options.names = {"a", "c"};
  options.faulty = {"c"};
  options.seed = 7;
  if (const char* v = std::getenv("RSTAR_NETFAULTS_GENERAL")) options.cyclone_general = v;
  if (const char* v = std::getenv("RSTAR_NETFAULTS_INTERNAL")) options.cyclone_internal = v;
  Hosts hosts(options);
  auto server = hosts.spawn("a", test::server_args("faults-a-" + std::to_string(::getpid())));

  // The largest grid a default server takes: --max-cells 16,777,216 = 4096 x 4096 (16 MiB inline).
  // Under a sanitizer the client and server run 3-15x slower; there a quarter of it.
#ifdef RSTAR_SANITIZED
  constexpr int kLargest = 2048;
#else
  constexpr int kLargest = 4096;
#endif
  const int n = requests_per_condition();
  std::printf(
      "net faults (%s): link of host c; server in a; A* across rect testbed grids, inline\n",
      hosts.using_netem() ? "tc netem" : "user-space link emulator, the kernel has no netem");
  if (!options.cyclone_general.empty() || !options.cyclone_internal.empty())
    std::printf("Cyclone: <General>%s</General> <Internal>%s</Internal>\n",
                options.cyclone_general.c_str(), options.cyclone_internal.c_str());
  std::printf("%-28s %-14s %5s %10s %10s %10s %9s %9s\n", "link", "grid", "reqs", "p50 ms",
              "p99 ms", "max ms", "req/s", "MB/s");
  for (const Condition& c : conditions()) {
    hosts.set_faults(c.faults);
    for (const auto& [side, count, in_flight] :
         {std::tuple{501, n, 2}, std::tuple{kLargest, 2, 1}}) {
      const Figures f = run_load(hosts, side, count, in_flight);
      EXPECT_TRUE(f.all_ok) << c.name << ", " << side << "x" << side << ": " << f.failure
                            << "\nserver: " << server->err();
      // The request crosses c's link once and its reply once, each delayed by D.
      const double floor_ms = 2 * std::chrono::duration<double, std::milli>(c.faults.delay).count();
      EXPECT_GE(f.p50_ms, floor_ms) << c.name << ", " << side << "x" << side
                                    << ": a round trip shorter than the link's delay both ways";
      std::printf("%-28s %-14s %5d %10.1f %10.1f %10.1f %9.2f %9.2f\n", c.name,
                  (std::to_string(side) + "x" + std::to_string(side)).c_str(), count, f.p50_ms,
                  f.p99_ms, f.max_ms, f.per_s, f.mb_per_s);
      std::fflush(stdout);
    }
  }
  if (LinkEmulator* link = hosts.emulator("c")) {
    const LinkCounters up = link->a_to_b(), down = link->b_to_a();
    std::printf(
        "emulator: c -> switch %llu frames, %llu dropped, %llu overflowed; switch -> c "
        "%llu frames, %llu dropped, %llu overflowed\n",
        static_cast<unsigned long long>(up.frames), static_cast<unsigned long long>(up.dropped),
        static_cast<unsigned long long>(up.overflow), static_cast<unsigned long long>(down.frames),
        static_cast<unsigned long long>(down.dropped),
        static_cast<unsigned long long>(down.overflow));
    // Only the last condition loses frames: the loss was applied, each way, and every request
    // (checked above) was answered ok regardless.
    EXPECT_GT(up.dropped, 0u) << "c's link dropped nothing on the way out";
    EXPECT_GT(down.dropped, 0u) << "c's link dropped nothing on the way in";
  }
  server->signal(SIGTERM);
  EXPECT_EQ(server->wait_exit(kPatience), 0) << server->err();
}

}  // namespace
}  // namespace rstar::netns
