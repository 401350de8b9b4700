#pragma once
// The load engine: a workload (grids and problems) turned into requests, sent to the rstar servers
// through one rstar::client::Client, closed loop (N requests in flight) or open loop (Poisson
// arrivals at a rate), each finished request handed to an observer as a LoadSample. It knows
// nothing of the command line, the records file or the report: `rstar-client load` is one user;
// any driver of servers (the experiment's remote mode) can be another.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include "common/planner_options.hpp"
#include "rstar/client/client.hpp"
#include "rstar/client/request.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/rng.hpp"
#include "rstar/core/testbed.hpp"

namespace rstar::cli {

/// One grid of a workload: the grid itself (paths are checked against it), its id, and how
/// requests carry it (set by prepare_grids).
struct LoadGrid {
  std::string id;
  core::Grid grid;
  client::GridSource source;
};

struct LoadProblem {
  std::uint32_t grid = 0;  ///< index into Workload::grids
  core::Cell start;
  core::Cell goal;
  /// The whole query of this problem (its start and goal win over the two above), for drivers
  /// whose problems differ in more than the endpoints (an experiment's series); unset: the
  /// run's PlannerOptions.
  std::optional<core::Query> query;
};

/// What to plan: requests take the problems in order, round-robin.
struct Workload {
  std::string description;  ///< for people: "scenario Berlin_0_512.map.scen (1870 problems)"
  std::vector<LoadGrid> grids;
  std::vector<LoadProblem> problems;
};

/// The problems of a Moving AI scenario file on its map (the first `limit`; 0 = all). Throws
/// InputError for an unreadable file or a problem that does not fit the map.
Workload scenario_workload(const std::filesystem::path& map, const std::filesystem::path& scen,
                           std::size_t limit);
/// The seed paper's testbed: grids of `type` with seeds first_seed .. first_seed + count − 1, one
/// problem each (its start and goal). Throws InputError when a grid cannot be generated.
Workload testbed_workload(core::TestbedType type, std::uint64_t first_seed, std::size_t count,
                          const core::TestbedOptions& options);

/// Sets every grid's source: inline occupancy values (converted once), or — with `map_ref` —
/// publishes each grid once with Client::publish_map and has requests name it, after waiting
/// (up to `wait`) until a server answers a request naming it with something other than
/// unknown_map. Throws std::runtime_error naming the map when no server has it in time.
void prepare_grids(client::Client& service, Workload& workload, bool map_ref,
                   const PlannerOptions& planner, std::chrono::milliseconds wait);

/// Arrival offsets of a Poisson process: exponential gaps of mean 1/rate seconds, drawn from
/// core::Rng (so a seed gives the same schedule everywhere).
class PoissonSchedule {
 public:
  /// rate > 0 arrivals per second.
  PoissonSchedule(double rate, std::uint64_t seed);
  /// The next arrival, as time since the schedule's start; strictly increasing.
  std::chrono::nanoseconds next();

 private:
  double mean_gap_ns_;
  core::Rng rng_;
  double at_ns_ = 0;
};

enum class LoadMode : std::uint8_t { closed, open };

struct LoadOptions {
  LoadMode mode = LoadMode::closed;
  /// Closed loop: requests in flight (one thread each).
  std::size_t concurrency = 1;
  /// Open loop: mean arrivals per second.
  double rate = 0;
  /// Open loop: arrivals wait (their latency still counted from their scheduled time) while this
  /// many requests are in flight, so that an overloaded server cannot exhaust memory.
  std::size_t max_in_flight = 10'000;
  std::uint64_t schedule_seed = 1;
  /// Measure for this long (0: until `requests`) ...
  std::chrono::microseconds duration{0};
  /// ... or for this many requests (0: until `duration`); whichever ends first.
  std::uint64_t requests = 0;
  /// Requests sent before this, from the start, are not measured.
  std::chrono::microseconds warmup{0};
  /// Each request's deadline: no reply by then is Status::lost.
  std::chrono::milliseconds reply_wait{70'000};
  /// Closed loop: a request refused with busy or shutting_down — or, by map reference, with
  /// unknown_map (a server the map has not reached yet) — is sent again (after a short, growing
  /// pause) instead of being handed to the observer, until it is planned, the run stops, or its
  /// first send is `reply_wait` old. For drivers that need every problem's answer (the
  /// experiment); a load test wants to see refusals.
  bool retry_refused = false;
  PlannerOptions planner;
};

/// One measured request as it ended. Offsets are microseconds on the client's steady clock from
/// the start of measurement (the end of the warm-up).
struct LoadSample {
  /// 0, 1, ... in order of sending among the measured requests.
  std::uint64_t sequence = 0;
  std::uint32_t problem = 0;
  std::string map_id;
  core::Query query;
  std::int64_t planning_timeout_ms = 0;
  client::Status status = client::Status::internal;
  std::string message;
  std::string server_id;
  core::Telemetry telemetry;
  /// When it was due: its Poisson arrival (open loop) or its send (closed loop). Latency counts
  /// from here, so a late send never hides time (no coordinated omission).
  std::int64_t scheduled_us = 0;
  std::int64_t sent_us = 0;
  /// When its reply was taken, or its deadline passed.
  std::int64_t finished_us = 0;
  std::int64_t queue_wait_us = 0;
  /// The status is ok and the path passed core::check_path on the workload's grid.
  bool path_valid = false;
  /// Re-sends to another server after the one it was sent to went away (Result::failovers).
  std::uint32_t failovers = 0;

  std::int64_t end_to_end_us() const { return finished_us - scheduled_us; }
};

/// Called once per measured request, one call at a time (the engine serialises them), from the
/// engine's threads. An exception stops the run and run_load rethrows it.
using LoadObserver = std::function<void(const LoadSample&)>;

struct LoadRunInfo {
  std::uint64_t warmup_requests = 0;
  std::uint64_t measured_requests = 0;
  /// From the start of measurement to the last completion.
  std::chrono::microseconds measured_time{0};
  /// Sends repeated after a refusal (LoadOptions::retry_refused).
  std::uint64_t retried_requests = 0;
};

/// Runs the load until `duration` or `requests` (and every request sent has finished), or until
/// `stop` is requested (requests in flight are then still waited for). Throws
/// std::invalid_argument for options that make no run (no problems, concurrency or rate 0,
/// neither duration nor requests), and what the observer or the client throws.
LoadRunInfo run_load(client::Client& service, const Workload& workload, const LoadOptions& options,
                     const LoadObserver& observer, std::stop_token stop = {});

}  // namespace rstar::cli
