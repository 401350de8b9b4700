#pragma once
// Helpers for the server tests: a small client over the wire endpoints, per-test isolation, and
// the grids the tests plan on.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "raw_client.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/wire/convert.hpp"
#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::server::test {

using namespace std::chrono_literals;

/// Waits that only end this way when a test fails.
inline constexpr auto kPatience = 30s;

/// The server tests' domains are 140..179 (test_server: 140.., test_binary: 165..). Every test
/// also uses a partition unique to its process, so the same test running in another build folder
/// at the same time never sees this one's traffic.
inline std::string unique_partition() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return "rstar-server-test/" + std::to_string(::getpid()) + "/" + info->test_suite_name() + "." +
         info->name();
}

/// A client as the tests need one: requests, cancels, its own replies, maps and server status.
class TestClient {
 public:
  TestClient(std::uint32_t domain, const std::string& partition)
      : participant_(domain),
        where_(in_partition(partition)),
        requests_(participant_, where_),
        replies_(participant_, for_client(where_, requests_.guid())),
        cancels_(participant_, where_),
        maps_(participant_, where_),
        status_(participant_, where_) {}

  /// Waits until a server's request reader, reply writer and cancel reader match.
  bool connect() {
    return requests_.wait_for_readers(1, kPatience) && replies_.wait_for_writers(1, kPatience) &&
           cancels_.wait_for_readers(1, kPatience);
  }

  wire::Guid id() const { return requests_.guid(); }
  const wire::dds::Participant& participant() const { return participant_; }

  /// Writes as the client library does: a write the server has no room to acknowledge within
  /// DDS's 1 s blocking time throws kTimeout with nothing written, and is tried again until
  /// kPatience (a 4 MB inline grid to a server under a sanitizer on a loaded machine can take
  /// that long).
  void send(const wire::PlanRequestMsg& msg) {
    write_patiently(requests_, msg);
    ++sent_;
  }
  void cancel(std::uint64_t request_id) {
    write_patiently(cancels_, wire::CancelMsg{id(), request_id});
  }
  void publish(const wire::MapMsg& map) { write_patiently(maps_, map); }
  /// Waits until the matched servers' map readers have every map published so far: a request
  /// sent after it finds them (the server takes the maps that arrived before a request first).
  bool maps_delivered() {
    return maps_.wait_for_readers(1, kPatience) && maps_.wait_for_acks(kPatience);
  }
  void withdraw(const std::string& map_id) {
    wire::MapMsg key;
    key.map_id = map_id;
    maps_.dispose(key);
  }

  /// Takes replies until `count` have arrived in total (since construction); false on timeout.
  bool await_replies(std::size_t count) {
    wire::dds::WaitSet waitset(participant_);
    waitset.attach(replies_.condition(), 1);
    const auto deadline = std::chrono::steady_clock::now() + kPatience;
    for (;;) {
      drain();
      if (received_.size() >= count) return true;
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) return false;
      waitset.wait(deadline - now);
    }
  }

  /// The reply to request_id, waiting for it; nullopt on timeout.
  std::optional<wire::PlanReplyMsg> reply_to(std::uint64_t request_id) {
    wire::dds::WaitSet waitset(participant_);
    waitset.attach(replies_.condition(), 1);
    const auto deadline = std::chrono::steady_clock::now() + kPatience;
    for (;;) {
      drain();
      for (const auto& r : received_) {
        if (r.request_id == request_id) return r;
      }
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) return std::nullopt;
      waitset.wait(deadline - now);
    }
  }

  /// Every reply taken so far, in arrival order.
  const std::vector<wire::PlanReplyMsg>& replies() {
    drain();
    return received_;
  }
  /// How many replies each request id got.
  std::map<std::uint64_t, int> reply_counts() {
    drain();
    std::map<std::uint64_t, int> counts;
    for (const auto& r : received_)
      ++counts[r.request_id];
    return counts;
  }

  /// Waits for a live ServerStatus that satisfies `pred`; nullopt on timeout.
  template <class Pred>
  std::optional<wire::ServerStatusMsg> await_status(Pred pred) {
    wire::dds::WaitSet waitset(participant_);
    waitset.attach(status_.condition(), 1);
    const auto deadline = std::chrono::steady_clock::now() + kPatience;
    std::vector<wire::Received<wire::ServerStatusMsg>> got;
    for (;;) {
      got.clear();
      status_.take(got);
      for (const auto& s : got) {
        if (s.alive) last_status_ = s.msg;
        statuses_.push_back(s);
        if (s.alive && pred(s.msg)) return s.msg;
      }
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) return std::nullopt;
      waitset.wait(deadline - now);
    }
  }
  /// Waits until a status sample says the server with this id went away (disposed or gone).
  bool await_status_gone(const std::string& server_id) {
    wire::dds::WaitSet waitset(participant_);
    waitset.attach(status_.condition(), 1);
    const auto deadline = std::chrono::steady_clock::now() + kPatience;
    std::vector<wire::Received<wire::ServerStatusMsg>> got;
    for (;;) {
      for (const auto& s : statuses_) {
        if (!s.alive && s.msg.server_id == server_id) return true;
      }
      got.clear();
      status_.take(got);
      statuses_.insert(statuses_.end(), got.begin(), got.end());
      if (!got.empty()) continue;
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) return false;
      waitset.wait(deadline - now);
    }
  }

 private:
  template <typename Writer, typename Msg>
  static void write_patiently(Writer& writer, const Msg& msg) {
    const auto give_up = std::chrono::steady_clock::now() + kPatience;
    for (;;) {
      try {
        writer.write(msg);
        return;
      } catch (const wire::dds::Error& e) {
        if (e.code() != wire::dds::Error::kTimeout || std::chrono::steady_clock::now() >= give_up)
          throw;
      }
    }
  }

  void drain() {
    std::vector<wire::Received<wire::PlanReplyMsg>> got;
    while (replies_.take(got) > 0) {
    }
    for (auto& r : got) {
      EXPECT_TRUE(r.problem.ok()) << r.problem.message;
      received_.push_back(std::move(r.msg));
    }
  }

  wire::dds::Participant participant_;
  wire::EndpointOptions where_;
  wire::RequestWriter requests_;
  wire::ReplyReader replies_;
  wire::CancelWriter cancels_;
  wire::MapWriter maps_;
  wire::StatusReader status_;
  std::size_t sent_ = 0;
  std::vector<wire::PlanReplyMsg> received_;
  std::vector<wire::Received<wire::ServerStatusMsg>> statuses_;
  std::optional<wire::ServerStatusMsg> last_status_;
};

/// An n × n free grid whose cell (n-3, n-3) is walled in by its eight neighbours: a search for it
/// expands every other cell before it reports no_path. With n = 2048, WA* under octile costs takes
/// seconds (release build): the tests' slow, cancellable request.
inline core::Grid walled_goal_grid(std::int32_t n) {
  core::Grid g(n, n);
  const core::Cell goal{n - 3, n - 3};
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      if (dx != 0 || dy != 0) g.set_blocked({goal.x + dx, goal.y + dy}, true);
    }
  }
  return g;
}

inline constexpr std::int32_t kSlowSide = 2048;

/// The slow request's query on walled_goal_grid(kSlowSide).
inline core::Query slow_query() {
  core::Query q;
  q.start = {1, 1};
  q.goal = {kSlowSide - 3, kSlowSide - 3};
  q.algorithm = core::Algorithm::wastar;
  q.costs = core::CostModel::octile();
  return q;
}

/// The slow request itself, inline (4 MiB of occupancy), with the longest timeout a default
/// server allows.
inline wire::PlanRequestMsg slow_request(std::uint64_t request_id) {
  static const wire::OccupancyGridMsg grid = wire::to_occupancy(walled_goal_grid(kSlowSide));
  return wire::to_request(slow_query(), grid, request_id, 60'000);
}

/// A quick request: a 32 × 32 grid with a wall that has a gap.
inline core::Grid small_grid() {
  core::Grid g(32, 32);
  for (std::int32_t y = 0; y < 28; ++y)
    g.set_blocked({16, y}, true);
  return g;
}
inline wire::PlanRequestMsg quick_request(std::uint64_t request_id,
                                          core::Algorithm algorithm = core::Algorithm::astar) {
  core::Query q;
  q.start = {2, 2};
  q.goal = {29, 3};
  q.algorithm = algorithm;
  return wire::to_request(q, wire::to_occupancy(small_grid()), request_id);
}

}  // namespace rstar::server::test
