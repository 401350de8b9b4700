#pragma once
// Whether a request that intake took (and found authorised) becomes a job: it is checked
// against the shutdown, the board (a request already queued or running is ignored, a full
// queue answered busy), an earlier cancel, the limits, the maps and the memory budget, and
// either pushed onto the job board or answered at once through Replies.
//
// Called by Intake only, under its intake lock (the request listener on Cyclone's receive thread,
// or the DDS thread): jobs are pushed only under that lock, so the queue cannot fill up between
// the check and the push. Admission keeps no state of its own beyond its limits.

#include <cstdint>

#include "clients.hpp"
#include "counters.hpp"
#include "job_board.hpp"
#include "map_store.hpp"
#include "memory_ledger.hpp"
#include "replies.hpp"
#include "rstar/server/server.hpp"
#include "rstar/wire/convert.hpp"
#include "rstar/wire/endpoints.hpp"

namespace rstar::server {

class Admission {
 public:
  /// The parts it checks against and answers through; all of them outlive the Admission.
  struct Parts {
    const ServerOptions& options;
    JobBoard& board;
    MemoryLedger& memory;
    const MapStore& maps;
    Clients& clients;
    Replies& replies;
    Counters& counters;
    Changes& changes;
  };
  Admission(Parts parts, wire::Limits limits);

  /// Queues the request or answers it. `serving` false: the server is shutting down.
  /// `transit_us`: the request's transit, copied into its reply or job.
  void admit(const wire::Received<wire::PlanRequestMsg>& sample, bool serving,
             std::int64_t transit_us);

 private:
  Parts parts_;
  wire::Limits limits_;
};

}  // namespace rstar::server
