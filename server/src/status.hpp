#pragma once
// What the server tells about itself: the ServerCounters snapshot (Server::counters), the
// ServerStatus sample it publishes every status period, and the log line it writes every 10 s.
//
// snapshot() may be called from any thread (it reads atomics and takes the board's lock); the
// rest from the DDS thread only (its loop, and the relief while one of its replies waits), which
// alone touches the schedule and the summary's state, so StatusReport has no lock of its own.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "clients.hpp"
#include "counters.hpp"
#include "job.hpp"
#include "job_board.hpp"
#include "latency.hpp"
#include "map_store.hpp"
#include "memory_ledger.hpp"
#include "rstar/server/server.hpp"
#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"

namespace rstar::server {

class StatusReport {
 public:
  /// What the status is made of; all of it outlives the StatusReport.
  struct Sources {
    const ServerOptions& options;
    const JobBoard& board;
    const MapStore& maps;
    const MemoryLedger& memory;
    const Clients& clients;
    const Counters& counters;
    const LatencyWindow& latency;
  };
  explicit StatusReport(Sources sources);

  /// Creates the status writer; `partition` is the server's own (ServerStatus.partition).
  void open(wire::dds::Participant& participant, const wire::EndpointOptions& where,
            std::string host, std::string partition);

  /// The counters now. Any thread.
  ServerCounters snapshot() const;

  /// Starts the schedule: the next status is due one period from `now`.
  void schedule_from(Clock::time_point now);
  /// When the next status is due.
  Clock::time_point next_due() const { return next_status_; }
  /// Whether the status is due at `now`; after it is published, schedule_next(now).
  bool due(Clock::time_point now) const { return now >= next_status_; }
  /// Schedules the next status one period after the last (at `now` when that has passed).
  void schedule_next(Clock::time_point now);

  /// Writes a ServerStatus sample.
  void publish();
  /// Every 10 s: one log line of throughput, latency, queue and what waits to be written
  /// (`replies_waiting`).
  void log_summary(Clock::time_point now, std::size_t replies_waiting);
  /// Disposes of this server's status instance: monitors see it gone.
  void withdraw();

 private:
  Sources sources_;
  std::string host_;
  std::string partition_;
  std::optional<wire::StatusWriter> writer_;
  Clock::time_point next_status_{};
  // For the periodic summary.
  Clock::time_point last_summary_{};
  std::uint64_t served_at_last_summary_ = 0;
  std::uint64_t busy_at_last_summary_ = 0;
};

}  // namespace rstar::server
