#pragma once
// The clients the server knows: which request writer speaks for which client (so that a client
// whose writers all left can be forgotten, its queued work dropped), and the cancels that came
// before their requests (tombstones: the Cancel topic and the request topic are not ordered with
// each other, so a cancel can overtake its request).
//
// Called by intake (the request listener on Cyclone's receive thread, and the DDS thread), under
// the intake lock; known() from any thread. Clients has a lock of its own, a leaf taken under the
// intake lock: nothing else is locked, no DDS call made and no log line written under it.

#include <atomic>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <vector>

#include "job.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::server {

class Clients {
 public:
  /// Cancels remembered at most; beyond, the oldest is forgotten.
  static constexpr std::size_t kMaxTombstones = 4096;

  /// Remembers that request writer `publication` speaks for `client`.
  void track(std::uint64_t publication, const wire::Guid& client);
  /// The request writers known now.
  std::vector<std::uint64_t> writers() const;
  /// Forgets the writers of `known` that are not `matched` (they left), and the clients left
  /// with no writer, with their tombstones; returns those clients.
  std::vector<wire::Guid> forget_departed(const std::vector<std::uint64_t>& known,
                                          const std::set<std::uint64_t>& matched);
  /// Clients known (with a writer that has not been seen to leave). Any thread.
  std::size_t known() const { return known_.load(); }

  /// Remembers a cancel for a request not seen (yet) until `expiry`.
  void remember_cancel(const JobKey& key, Clock::time_point expiry);
  /// True (and forgets it) when a cancel for this request arrived before it and has not expired.
  bool cancelled_before(const JobKey& key, Clock::time_point now);

 private:
  /// Cancels for requests not seen yet, bounded (under mutex_).
  class Tombstones {
   public:
    void add(const JobKey& key, Clock::time_point expiry);
    bool consume(const JobKey& key, Clock::time_point now);
    void forget_client(const wire::Guid& client);

   private:
    void pop_oldest();
    std::map<JobKey, Clock::time_point> expiry_;
    std::deque<JobKey> order_;
  };

  mutable std::mutex mutex_;
  // Under mutex_.
  std::map<std::uint64_t, std::set<wire::Guid>> writer_clients_;
  std::map<wire::Guid, std::set<std::uint64_t>> client_writers_;
  Tombstones tombstones_;
  std::atomic<std::size_t> known_{0};  ///< client_writers_.size(), for known()
};

}  // namespace rstar::server
