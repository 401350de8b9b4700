#pragma once
// A client of bare wire endpoints for the flood tests and their second process (flood_peer): a
// request writer and a reply reader filtered to its id, with no client library between them and
// the server, so that a test decides when replies are taken and can send what no Client would.
// No GoogleTest here: flood_peer is a plain program.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::server::test {

/// Endpoints in this partition.
inline wire::EndpointOptions in_partition(const std::string& partition) {
  wire::EndpointOptions o;
  o.partitions = {partition};
  return o;
}
/// The same endpoints, a reply reader among them filtered to `client`'s replies.
inline wire::EndpointOptions for_client(wire::EndpointOptions o, const wire::Guid& client) {
  o.client_id = client;
  return o;
}

class RawClient {
 public:
  RawClient(std::uint32_t domain, const std::string& partition)
      : participant_(domain),
        where_(in_partition(partition)),
        requests_(participant_, where_),
        replies_(participant_, for_client(where_, requests_.guid())),
        status_(participant_, where_) {}

  /// Waits until a server's request reader and reply writer match.
  bool connect(std::chrono::nanoseconds timeout) const {
    return requests_.wait_for_readers(1, timeout) && replies_.wait_for_writers(1, timeout);
  }

  wire::RequestWriter& requests() { return requests_; }

  /// The largest `shed` of the server statuses that arrived since the last call (0 if none).
  std::uint64_t most_shed_reported() {
    std::vector<wire::Received<wire::ServerStatusMsg>> got;
    status_.take(got);
    std::uint64_t most = 0;
    for (const auto& s : got)
      if (s.alive) most = std::max(most, s.msg.shed);
    return most;
  }

  /// Takes replies, calling on_reply(const PlanReplyMsg&) for each, until stop() is true (asked
  /// before each take, and at least every 50 ms while none arrive).
  template <class Stop, class OnReply>
  void take_replies(Stop stop, OnReply on_reply) {
    wire::dds::WaitSet waitset(participant_);
    waitset.attach(replies_.condition(), 1);
    std::vector<wire::Received<wire::PlanReplyMsg>> got;
    while (!stop()) {
      got.clear();
      if (replies_.take(got, 256) == 0) {
        waitset.wait(std::chrono::milliseconds(50));
        continue;
      }
      for (const auto& r : got)
        on_reply(r.msg);
    }
  }

 private:
  wire::dds::Participant participant_;
  wire::EndpointOptions where_;
  wire::RequestWriter requests_;
  wire::ReplyReader replies_;
  wire::StatusReader status_;
};

/// Replies to requests 1..n that must each get one status, once: how many did, how many came a
/// second time, how many were for another id or had another status.
struct ReplyTally {
  std::vector<std::uint8_t> seen;  ///< by request id (0 is never one)
  std::size_t answered = 0, duplicated = 0, wrong = 0;

  /// Requests 1..n are expected from now on.
  void expect(std::size_t n) { seen.resize(n + 1, 0); }
  void count(const wire::PlanReplyMsg& r, wire::StatusCode expected) {
    const std::uint64_t id = r.request_id;
    if (id == 0 || id >= seen.size() || r.status != expected) {
      ++wrong;
    } else if (seen[id]++ > 0) {
      ++duplicated;
    } else {
      ++answered;
    }
  }
};

/// Takes a RawClient's replies on a thread of its own until finish() (or destruction), counting
/// them in a ReplyTally that expects `expected` for requests 1..n; replies to `ignored_id` (a
/// request outside that count) are passed over.
class ReplyTaker {
 public:
  ReplyTaker(RawClient& client, wire::StatusCode expected, std::size_t n = 0,
             std::uint64_t ignored_id = 0) {
    tally_.expect(n);
    thread_ = std::thread([this, &client, expected, ignored_id] {
      client.take_replies([this] { return done_.load(); },
                          [&](const wire::PlanReplyMsg& r) {
                            if (ignored_id != 0 && r.request_id == ignored_id) return;
                            std::lock_guard lock(mutex_);
                            last_reply_ = std::chrono::steady_clock::now();
                            tally_.count(r, expected);
                          });
    });
  }
  ~ReplyTaker() { finish(); }
  ReplyTaker(const ReplyTaker&) = delete;
  ReplyTaker& operator=(const ReplyTaker&) = delete;

  /// Requests 1..n are expected from now on.
  void expect(std::size_t n) {
    std::lock_guard lock(mutex_);
    tally_.expect(n);
  }
  std::size_t answered() const {
    std::lock_guard lock(mutex_);
    return tally_.answered;
  }
  /// When the last reply counted arrived (construction, before the first).
  std::chrono::steady_clock::time_point last_reply() const {
    std::lock_guard lock(mutex_);
    return last_reply_;
  }
  /// Stops taking; the tally as it stands then.
  ReplyTally finish() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
    std::lock_guard lock(mutex_);
    return tally_;
  }

 private:
  mutable std::mutex mutex_;
  ReplyTally tally_;  // under mutex_
  std::chrono::steady_clock::time_point last_reply_ = std::chrono::steady_clock::now();
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace rstar::server::test
