#pragma once
// A request accepted for planning: what a worker needs, and how to stop it.

#include <array>
#include <atomic>
#include <chrono>
#include <compare>
#include <cstdint>
#include <memory>
#include <stop_token>
#include <utility>

#include "footprint.hpp"
#include "memory_ledger.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/wire/convert.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::server {

using Clock = std::chrono::steady_clock;

/// A request's identity: its client (the client's RequestWriter GUID) and the client's id for it.
struct JobKey {
  wire::Guid client_id{};
  std::uint64_t request_id = 0;
  friend auto operator<=>(const JobKey&, const JobKey&) = default;
};

struct Job {
  JobKey key;
  std::shared_ptr<const core::Grid> grid;
  core::Query query;
  /// The request's robot-ready members (poses, tolerance, smoothing; robot.hpp plans them).
  wire::RobotRequest robot;
  /// Where the footprint of a held map's grid is kept (nullptr for an inline grid: built for
  /// the request alone).
  FootprintCache* footprints = nullptr;
  /// In costmap mode, the costs of the grid's values (wire::PlanJob::occupancy_costs).
  std::shared_ptr<const core::CellCosts> occupancy_costs;
  Clock::time_point received;  ///< taken from DDS
  Clock::time_point deadline;  ///< received + the request's timeout (clamped)
  std::uint32_t timeout_ms = 0;
  /// A Cancel or the end of the shutdown grace period requests a stop; the search checks it.
  std::stop_source stop;
  /// Set before `stop` is requested when the server stops the job for shutdown (its reply then
  /// says shutting_down, not cancelled).
  std::atomic<bool> stopped_for_shutdown{false};
  /// The request's source timestamp to its arrival (PlanReply.transit_us); -1 when unknown.
  std::int64_t transit_us = -1;
  /// Its grid and workspace in the server's memory budget, released with the job.
  std::unique_ptr<MemoryLedger::Charge> memory;
};

using JobPtr = std::shared_ptr<Job>;

}  // namespace rstar::server
