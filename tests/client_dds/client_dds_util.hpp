#pragma once
// Helpers for the client's DDS tests: per-test isolation, an in-process server, and bounded waits.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "rstar/client/client.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/server/server.hpp"

namespace rstar::client::test {

using namespace std::chrono_literals;

/// Waits that only end this way when a test fails.
inline constexpr auto kPatience = 30s;

/// The client tests' domains are 180..219 (test_client: 180.., test_cli_dds: 200.., the consumer
/// project: 219). Every test also uses a partition unique to its process, so the same test running
/// in another build folder at the same time never sees this one's traffic.
inline std::string unique_partition() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return "rstar-client-test/" + std::to_string(::getpid()) + "/" + info->test_suite_name() + "." +
         info->name();
}

inline server::ServerOptions server_options(std::uint32_t domain, const std::string& partition,
                                            std::size_t workers = 2) {
  server::ServerOptions o;
  o.domain = domain;
  o.partitions = {partition};
  o.workers = workers;
  o.status_period = 100ms;
  o.shutdown_grace = 1s;
  return o;
}

/// A started in-process server, stopped and waited for on destruction.
inline std::unique_ptr<server::Server> start_server(const server::ServerOptions& options) {
  auto s = std::make_unique<server::Server>(options);
  s->start();
  return s;
}

inline ClientOptions client_options(std::uint32_t domain, const std::string& partition) {
  ClientOptions o;
  o.domain = domain;
  o.partitions = {partition};
  return o;
}

/// True once `condition` holds; false when kPatience passes first. For states nothing signals
/// (another component's counters); it checks every millisecond.
inline bool eventually(const std::function<bool()>& condition) {
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (!condition()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

/// Plans a request by map reference, again while the server answers unknown_map: a map and a
/// request come from different writers, so a server may take the request before the map has
/// arrived (bounded by kPatience).
inline Result plan_when_map_arrived(Client& client, const Request& request) {
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  for (;;) {
    Result r =
        client.plan(request, std::chrono::duration_cast<std::chrono::milliseconds>(kPatience));
    if (r.status != Status::unknown_map || std::chrono::steady_clock::now() >= deadline) return r;
    std::this_thread::sleep_for(1ms);
  }
}

/// Every field but the planning time.
inline void expect_same_telemetry(const core::Telemetry& a, const core::Telemetry& b) {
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
  EXPECT_EQ(a.rstar.weight, b.rstar.weight);
  EXPECT_EQ(a.seed, b.seed);
}

}  // namespace rstar::client::test
