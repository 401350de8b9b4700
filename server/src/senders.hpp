#pragma once
// Who wrote a sample. DDS discovery knows each matched writer's GUID, whose first 12 bytes name
// its participant; a sample's publication handle says which writer sent it. A participant can
// put any bytes in a message's client_id, but not choose the GUID of the writer that carries it:
// the server acts on a request, a cancel or a map only for the participant that wrote it.

#include <array>
#include <cstdint>
#include <mutex>
#include <optional>
#include <set>
#include <unordered_map>
#include <vector>

#include "rstar/wire/endpoints.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::server {

/// The first 12 bytes of a GUID: its participant.
using ParticipantId = std::array<std::uint8_t, 12>;

ParticipantId participant_of(const wire::Guid& guid);

/// Publication handle → writer GUID, learnt from a reader's matched writers. Thread-safe; its
/// lock is a leaf (no DDS call is made under it), so it may be used under the intake lock.
class SenderDirectory {
 public:
  /// Writers known at most (1 MiB or so of entries).
  static constexpr std::size_t kMaxWriters = 65536;

  /// The GUID of the writer behind a publication handle, when known.
  std::optional<wire::Guid> find(std::uint64_t publication) const;
  /// Adds these writers; past kMaxWriters it first forgets all it knew (a writer it forgot is
  /// asked for again).
  void learn(const std::vector<wire::MatchedWriter>& writers);

 private:
  mutable std::mutex mutex_;
  std::unordered_map<std::uint64_t, wire::Guid> writers_;
};

/// The participants of a list of writers.
std::set<ParticipantId> participants_of(const std::vector<wire::MatchedWriter>& writers);

/// Limits log lines to one per second per sender, counting what it held back.
class PerSenderLogLimit {
 public:
  /// The number of lines held back since the last one allowed (0 or more), or nullopt when this
  /// line is to be held back too.
  template <class TimePoint>
  std::optional<std::uint64_t> allow(const ParticipantId& sender, TimePoint now);

 private:
  struct Seen {
    std::int64_t last_ns = 0;
    std::uint64_t held = 0;
  };
  std::mutex mutex_;
  std::unordered_map<std::uint64_t, Seen> seen_;
};

template <class TimePoint>
std::optional<std::uint64_t> PerSenderLogLimit::allow(const ParticipantId& sender, TimePoint now) {
  std::uint64_t key = 1469598103934665603ull;  // FNV-1a over the prefix
  for (const std::uint8_t b : sender)
    key = (key ^ b) * 1099511628211ull;
  const std::int64_t ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count();
  std::lock_guard lock(mutex_);
  if (seen_.size() > 4096) seen_.clear();  // bounded: forgetting only allows a line early
  auto [it, fresh] = seen_.try_emplace(key);
  if (!fresh && ns - it->second.last_ns < 1'000'000'000) {
    ++it->second.held;
    return std::nullopt;
  }
  const std::uint64_t held = it->second.held;
  it->second = {ns, 0};
  return held;
}

}  // namespace rstar::server
