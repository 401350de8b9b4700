#pragma once
// The way out: every reply the server gives goes through Replies, which writes it once the reply
// writer has matched a reader of its client's participant (a reply written before reaches no
// one), retries a write that waits for a slow client's acknowledgements, and counts what it
// wrote and what it could not.
//
// Threads: workers, the DDS thread and the request listener (Cyclone's receive thread) all call
// send(). Under the intake lock (see Deferral) a reply is queued, never written, and the DDS
// thread writes it (flush_deferred). A worker waits for its client's reader; the DDS thread
// parks the reply instead and writes it from its loop (write_parked), and while one of its
// writes waits it runs the relief it was given (it takes what waits in the readers). Its locks
// (the deferred queue's, the readers') are leaves: nothing is locked or written under them.

#include <array>
#include <atomic>
#include <cstddef>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "counters.hpp"
#include "job.hpp"
#include "rstar/server/server.hpp"
#include "rstar/wire/convert.hpp"
#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"
#include "rstar/wire/messages.hpp"
#include "senders.hpp"

namespace rstar::server {

class Replies {
 public:
  /// Intake replies (busy, invalid, ...) that may wait for the DDS thread to write them: beyond
  /// it the request listener leaves further requests in the reader for the DDS thread, so that a
  /// flood is taken no faster than it is answered (unless those writes wait: see `relieve`).
  static constexpr std::size_t kMaxDeferredReplies = 256;

  /// `relieve` runs on the DDS thread between attempts of a write that waits for
  /// acknowledgements; `stop_requested` shortens a reply's patience while the server stops.
  Replies(const ServerOptions& options, Counters& counters, Changes& changes,
          const std::atomic<bool>& stop_requested, std::function<void()> relieve);

  /// Creates the reply writer (before the request reader, so that a client that matched it can
  /// be answered).
  void open(wire::dds::Participant& participant, wire::EndpointOptions where);

  /// Marks the calling thread as the DDS thread (it parks replies and relieves intake).
  static void on_dds_thread();

  /// While one exists on a thread, replies sent there are queued for the DDS thread instead of
  /// written (see Intake::IntakeLock, which holds one).
  class Deferral {
   public:
    Deferral();
    ~Deferral();
    Deferral(const Deferral&) = delete;
    Deferral& operator=(const Deferral&) = delete;

   private:
    bool before_;
  };

  /// Writes a reply; a failed write (client gone, writes timing out) is logged and counted.
  /// Under a Deferral the reply is queued for the DDS thread instead (flush_deferred()).
  void send(wire::PlanReplyMsg& reply);
  /// Answers without planning (validation failures, busy, shutting down) and counts it.
  void reject(const JobKey& key, const wire::Validation& problem, std::string_view algorithm,
              std::int64_t transit_us);
  /// Answers a queued job that never ran (cancelled, expired, shutting down).
  void drop(const Job& job, wire::StatusCode code, std::string message);
  /// Answers a job whose deadline passed before it ran, and counts it timed out.
  void expired(const Job& job);

  /// Writes the replies queued under a Deferral (DDS thread, not under the intake lock).
  void flush_deferred();
  /// Replies queued under a Deferral.
  std::size_t deferred_count() const;
  /// deferred_count() and what is left of the batch flush_deferred is writing: the replies held.
  std::size_t held_count() const;

  /// Writes the parked replies whose client's reader is now matched or whose patience is over;
  /// all of them with `all`. DDS thread only, as is parked().
  void write_parked(bool all);
  bool parked() const { return !parked_.empty(); }

 private:
  /// Writes once the reply writer has matched a reader of its client's participant: a worker
  /// waits for that; the DDS thread parks the reply instead.
  void write_reply(wire::PlanReplyMsg& reply);
  void write_now(wire::PlanReplyMsg& reply);
  /// Waits (kReaderPatience at most, once per client participant) until the reply writer has
  /// matched a reader of `client`'s participant. Worker threads only.
  void await_client_reader(const wire::Guid& client);
  /// Whether a reader of this participant was matched, or looked for until kReaderPatience.
  bool reader_settled(const ParticipantId& participant);
  void remember_reader(const wire::Guid& client, bool found);

  const ServerOptions& options_;
  Counters& counters_;
  Changes& changes_;
  const std::atomic<bool>& stop_requested_;
  const std::function<void()> relieve_;
  std::optional<wire::ReplyWriter> writer_;

  // Replies made under a Deferral, for the DDS thread to write.
  mutable std::mutex deferred_mutex_;
  std::vector<wire::PlanReplyMsg> deferred_;
  std::size_t flushing_ = 0;  // replies of flush_deferred's batch not yet written
  // Client participants whose reply reader the reply writer has matched, and those waited for in
  // vain (their replies are written without waiting again).
  std::mutex readers_mutex_;
  std::set<ParticipantId> readers_matched_, readers_missing_;
  // The DDS thread's replies to clients whose reader is not matched yet (DDS thread only).
  struct Parked {
    wire::PlanReplyMsg reply;
    Clock::time_point until;
  };
  std::vector<Parked> parked_;
};

}  // namespace rstar::server
