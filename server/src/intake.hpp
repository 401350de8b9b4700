#pragma once
// The way in: Intake takes requests, cancels and maps from their DDS readers, learns who wrote
// each (a sample acts only for the participant that wrote it), hands requests to Admission and
// cancels to the job board, and keeps the client registry up to date.
//
// Threads: the request listener (on_requests, on Cyclone's receive thread, with
// ServerOptions::intake_listener) and the DDS thread (everything else) both take requests, under
// the intake lock (IntakeLock). Lock order: map_take_mutex_, then the intake lock, then the
// leaves under it (Clients', the board's, the memory ledger's, the sender directory's, the log
// limits', Replies' deferred queue, Changes'). No reply is written under the intake lock.

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "admission.hpp"
#include "clients.hpp"
#include "counters.hpp"
#include "job_board.hpp"
#include "map_store.hpp"
#include "replies.hpp"
#include "rstar/server/server.hpp"
#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"
#include "senders.hpp"

namespace rstar::server {

/// Where the server is in its life: serving, answering what comes shutting_down while running
/// work finishes, or gone.
enum class Phase { serving, draining, stopping };

class Intake {
 public:
  /// The parts intake feeds; all of them outlive the Intake.
  struct Parts {
    const ServerOptions& options;
    JobBoard& board;
    MapStore& maps;
    Clients& clients;
    Admission& admission;
    Replies& replies;
    Counters& counters;
    Changes& changes;
  };
  /// `wake_dds` wakes the DDS thread (it may throw).
  Intake(Parts parts, std::function<void()> wake_dds);

  /// Creates the map, cancel and request readers; requests are read on `where`'s partitions (the
  /// default one when none) and on `own_partition`.
  void open(wire::dds::Participant& participant, const wire::EndpointOptions& where,
            const std::string& own_partition);
  /// Attaches the readers the DDS thread waits on (the request reader only without the
  /// listener, whose condition would wake that thread for each request).
  void attach(wire::dds::WaitSet& waitset) const;
  /// Sets and clears the request listener (ServerOptions::intake_listener); clearing waits for a
  /// call in progress.
  void listen();
  void unlisten();
  /// Deletes the request reader (after unlisten): clients see no server rather than one that
  /// never answers. Nothing takes requests after.
  void close_requests();

  /// Takes maps and applies them (first, before the first request is looked at).
  void take_maps();
  /// The DDS thread's take of requests: one batch under the intake lock, then the replies it
  /// deferred written. False when there was nothing to take.
  bool take_and_answer_requests(Phase phase);
  /// Takes cancels and handles them, then writes their replies.
  void take_cancels();
  /// While a reply of the DDS thread waits for acknowledgements: takes what waits in the map,
  /// cancel and request readers, holding the replies that makes; past max_held_replies, takes
  /// requests and drops them unanswered (shed). Logs a failure.
  void relieve() noexcept;
  /// Forgets the clients whose request writers all left (a killed client: when its lease ran
  /// out), dropping their queued work unanswered; their running work finishes.
  void sweep_departed_clients();

  /// The phase the listener and relieve() take requests in; set_phase(draining) under the intake
  /// lock, so that no request is admitted as serving after it.
  void set_phase(Phase phase);
  void pause(bool paused) { paused_ = paused; }

 private:
  /// Holds intake_mutex_ and a Replies::Deferral: replies made meanwhile are queued for the DDS
  /// thread, so nobody writes to DDS while holding it: the receive thread, which waits for it
  /// in the request listener, also takes the acknowledgements a blocked write waits for. For the
  /// same reason the only DDS calls made under it are a take of requests and the question which
  /// matched writer sent one (dds_get_matched_publication_data: the reader's entity and DDSI
  /// locks, as a take, none of a proxy writer's): Cyclone calls the listener holding its proxy
  /// writer's delivery lock, so a thread that held intake_mutex_ and then asked DDS for anything
  /// that lock guards (other readers' samples, a write) could deadlock with it.
  class IntakeLock {
   public:
    explicit IntakeLock(Intake& intake) : lock_(intake.intake_mutex_) {}

   private:
    std::unique_lock<std::mutex> lock_;
    Replies::Deferral deferral_;
  };

  /// The request listener, on Cyclone's receive thread.
  void on_requests() noexcept;
  /// False when there was nothing to take. Under IntakeLock.
  bool take_requests(Phase phase);
  /// Takes cancels and handles them; their replies are held for flush_deferred.
  void take_cancels_held();
  void handle_cancel(const wire::CancelMsg& msg);
  /// The GUID of the writer that sent a sample to `reader`: learnt when it matched, else asked
  /// of DDS discovery now; nullopt when neither knows it (it left before it was learnt).
  template <class Reader>
  std::optional<wire::Guid> sender_of(const Reader& reader, std::uint64_t publication);
  /// False (and answered forbidden to the sender, counted and logged) unless `client_id`
  /// belongs to the participant that wrote the sample.
  /// A request that is malformed as well (`problem`) is answered malformed, to the sender too.
  bool authorised(std::optional<wire::Guid> sender, const wire::Guid& client_id,
                  std::uint64_t request_id, std::string_view what,
                  const wire::Validation* problem = nullptr);

  Parts parts_;
  const std::function<void()> wake_dds_;
  /// Who wrote each sample (publication handle → writer GUID), learnt as writers match. Declared
  /// before the readers: their match listeners fill it until they are gone.
  SenderDirectory senders_;
  std::optional<wire::MapReader> map_reader_;
  std::optional<wire::CancelReader> cancels_;
  std::optional<wire::RequestReader> requests_;

  // The intake state, under intake_mutex_ (IntakeLock).
  std::mutex intake_mutex_;
  std::atomic<Phase> phase_{Phase::serving};
  std::atomic<bool> paused_{false};  ///< Server::pause_intake()
  /// Held while maps are taken and applied (the DDS thread and the request listener both do);
  /// taken before, never under, intake_mutex_.
  std::mutex map_take_mutex_;
  PerSenderLogLimit forbidden_log_, map_log_;
  std::vector<wire::Received<wire::PlanRequestMsg>> request_batch_;
  /// The transit of the request being handled, for the replies intake gives (under the lock).
  std::int64_t transit_us_ = 0;
  // When relieve() last logged that it sheds (DDS thread only).
  Clock::time_point last_shed_log_{};
};

}  // namespace rstar::server
