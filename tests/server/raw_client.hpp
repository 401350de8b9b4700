#pragma once
// A client of bare wire endpoints for the flood tests and their second process (flood_peer): a
// request writer and a reply reader filtered to its id, with no client library between them and
// the server, so that a test decides when replies are taken and can send what no Client would.
// No GoogleTest here: flood_peer is a plain program.

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::server::test {

class RawClient {
 public:
  RawClient(std::uint32_t domain, const std::string& partition)
      : participant_(domain),
        where_(where(partition)),
        requests_(participant_, where_),
        replies_(participant_, mine(where_, requests_.guid())),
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
  static wire::EndpointOptions where(const std::string& partition) {
    wire::EndpointOptions o;
    o.partitions = {partition};
    return o;
  }
  static wire::EndpointOptions mine(wire::EndpointOptions o, const wire::Guid& id) {
    o.client_id = id;
    return o;
  }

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

}  // namespace rstar::server::test
