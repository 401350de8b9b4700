#pragma once
// Helpers for the wire tests: per-test isolation, sample messages with every field set, and
// bounded waits on real DDS.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"
#include "rstar/wire/messages.hpp"
#include "wire_samples.hpp"

namespace rstar::wire::test {

using namespace std::chrono_literals;

/// Waits that only end this way when a test fails.
inline constexpr auto kPatience = 20s;

/// The wire tests' domains are 100..149, one per test (test_dds: 100.., test_endpoints: 120..).
/// Every test also uses a partition unique to its process, so a second run of the same test in
/// parallel (another build folder) never sees this one's data.
inline std::string unique_partition() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return "rstar-wire-test/" + std::to_string(::getpid()) + "/" + info->test_suite_name() + "." +
         info->name();
}

inline EndpointOptions in_partition(const std::string& partition) {
  EndpointOptions o;
  o.partitions = {partition};
  return o;
}

inline void expect_same_telemetry(const core::Telemetry& a, const core::Telemetry& b) {
  EXPECT_EQ(a.cells, b.cells);
  EXPECT_EQ(a.expansions, b.expansions);
  EXPECT_EQ(a.local_searches, b.local_searches);
  EXPECT_EQ(a.avoid_labels, b.avoid_labels);
  EXPECT_EQ(a.local_expansions, b.local_expansions);
  EXPECT_EQ(a.local_peak_cells, b.local_peak_cells);
  EXPECT_EQ(a.time_us, b.time_us);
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

inline void expect_same_reply(const PlanReplyMsg& a, const PlanReplyMsg& b) {
  EXPECT_EQ(a.client_id, b.client_id);
  EXPECT_EQ(a.request_id, b.request_id);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.path, b.path);
  expect_same_telemetry(a.telemetry, b.telemetry);
  EXPECT_EQ(a.queue_wait_us, b.queue_wait_us);
  EXPECT_EQ(a.server_id, b.server_id);
  EXPECT_EQ(a.poses, b.poses);
  EXPECT_EQ(a.start_used, b.start_used);
  EXPECT_EQ(a.goal_used, b.goal_used);
  EXPECT_EQ(a.planned_length, b.planned_length);
  EXPECT_EQ(a.smoothing_us, b.smoothing_us);
  EXPECT_EQ(a.note, b.note);
}

/// Takes from `reader` until `out` holds at least `count` samples or kPatience passes, waiting
/// on the reader's condition (no sleeps).
template <class Msg>
bool take_at_least(const dds::Participant& participant, ReaderOf<Msg>& reader,
                   std::vector<Received<Msg>>& out, std::size_t count) {
  dds::WaitSet waitset(participant);
  waitset.attach(reader.condition(), 1);
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (out.size() < count) {
    reader.take(out);
    if (out.size() >= count) break;
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    waitset.wait(deadline - now);
  }
  return true;
}

}  // namespace rstar::wire::test
