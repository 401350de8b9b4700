// A request's admission onto the job board: see admission.hpp.

#include "admission.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "ids.hpp"
#include "rstar/core/planner.hpp"

namespace rstar::server {

using wire::StatusCode;
using wire::Validation;

Admission::Admission(Parts parts, wire::Limits limits) : parts_(parts), limits_(limits) {}

void Admission::admit(const wire::Received<wire::PlanRequestMsg>& sample, bool serving,
                      std::int64_t transit_us) {
  const ServerOptions& options = parts_.options;
  JobBoard& board = parts_.board;
  const MapStore& maps = parts_.maps;
  const wire::PlanRequestMsg& msg = sample.msg;
  const JobKey key{msg.client_id, msg.request_id};
  const std::string_view algorithm = core::to_string(msg.algorithm);
  const auto reject = [&](const Validation& problem) {
    parts_.replies.reject(key, problem, algorithm, transit_us);
  };
  if (!sample.problem.ok()) return reject(sample.problem);
  if (!serving) {
    return reject(Validation::fail(
        StatusCode::shutting_down,
        "server '" + options.server_id + "' is shutting down; send the request to another server"));
  }
  const auto now = Clock::now();
  if (board.contains(key)) {
    // Idempotence: the same request again (a client's re-send, a failover that raced its
    // server's reply) is neither planned again nor answered twice; the one held answers it.
    parts_.counters.duplicates.fetch_add(1);
    parts_.changes.changed();
    spdlog::debug("request {}:{} {} -> ignored: already queued or running", short_id(key.client_id),
                  key.request_id, algorithm);
    return;
  }
  if (parts_.clients.cancelled_before(key, now)) {
    wire::PlanReplyMsg reply = wire::to_reply(
        key.client_id, key.request_id,
        Validation::fail(StatusCode::cancelled, "cancelled before the server received it"));
    parts_.counters.cancelled.fetch_add(1);
    parts_.counters.rejected.fetch_add(1);
    spdlog::debug("request {}:{} {} -> cancelled (cancel arrived first)", short_id(key.client_id),
                  key.request_id, algorithm);
    return parts_.replies.send(reply);
  }
  // Full is checked before the (possibly large) grid is converted: a busy server should say so
  // cheaply. Jobs are added only under the intake lock, so the queue cannot fill up in between.
  if (board.full()) {
    parts_.counters.busy.fetch_add(1);
    return reject(Validation::fail(StatusCode::busy,
                                   "queue full: " + std::to_string(board.capacity()) +
                                       " requests wait for " + std::to_string(options.workers) +
                                       " workers; retry later or on another server"));
  }
  auto checked =
      wire::to_job(msg, limits_, [&maps](const wire::MapRefMsg& ref) { return maps.find(ref); });
  if (!checked) {
    Validation problem = checked.problem();
    if (problem.code == StatusCode::unknown_map) {
      problem.message = maps.describe_miss(std::get<wire::MapRefMsg>(msg.grid));
    }
    return reject(problem);
  }

  // The memory budget: an inline grid is held until the job goes, and the search may grow a
  // workspace up to the engine's bound for this grid.
  MemoryLedger& memory = parts_.memory;
  const bool inline_grid = std::holds_alternative<wire::OccupancyGridMsg>(msg.grid);
  // A reply's poses add 24 B per path cell (robot.hpp), smoothing's waypoints and dense path
  // 16 B more; a path that fits a reply has at most max_path_cells cells.
  const std::uint64_t path_cells =
      std::min<std::uint64_t>(checked->grid->cell_count(), limits_.max_path_cells);
  const std::uint64_t per_path_cell =
      (checked->robot.placement.resolution > 0 ? sizeof(core::Pose2D) : 0) +
      (checked->robot.smooth ? 2 * sizeof(core::Cell) : 0);
  // A footprint (a robot radius, an inflation) adds its inflated grid and cost layer while it is
  // built: reserved even when a held map's is kept.
  const FootprintSpec footprint = footprint_spec(checked->robot);
  const std::uint64_t footprint_need =
      footprint_bytes(checked->grid->width(), checked->grid->height(), footprint);
  // An inline costmap's value costs are held with its grid (a held map's are the store's).
  const std::uint64_t inline_bytes =
      inline_grid
          ? checked->grid->padded_size() +
                (checked->occupancy_costs
                     ? core::cell_costs_bytes(checked->grid->width(), checked->grid->height())
                     : 0)
          : 0;
  const MemoryLedger::Need need{
      inline_bytes,
      core::Engine::workspace_bound(static_cast<std::size_t>(checked->grid->width()),
                                    static_cast<std::size_t>(checked->grid->height())) +
          path_cells * per_path_cell + footprint_need};
  std::unique_ptr<MemoryLedger::Charge> charge;
  switch (memory.reserve(need, maps.bytes(), charge)) {
    case MemoryLedger::Verdict::fits:
      break;
    case MemoryLedger::Verdict::busy:
      parts_.counters.busy.fetch_add(1);
      return reject(Validation::fail(
          StatusCode::busy, "memory budget: the request needs " +
                                std::to_string((need.grid_bytes + need.workspace_bytes) >> 20) +
                                " MiB besides the " +
                                std::to_string(memory.committed(maps.bytes()) >> 20) +
                                " MiB committed, of " + std::to_string(memory.budget() >> 20) +
                                " MiB (--max-memory); retry later or on another server"));
    case MemoryLedger::Verdict::never:
      return reject(Validation::fail(
          StatusCode::grid_too_large,
          "memory budget: a " + std::to_string(checked->grid->width()) + " x " +
              std::to_string(checked->grid->height()) + " grid needs " +
              std::to_string((need.grid_bytes + need.workspace_bytes) >> 20) +
              " MiB to plan, more than this server's budget of " +
              std::to_string(memory.budget() >> 20) + " MiB (--max-memory) allows even when idle"));
  }

  auto job = std::make_shared<Job>();
  job->key = key;
  job->memory = std::move(charge);
  job->transit_us = transit_us;
  job->grid = std::move(checked->grid);
  job->query = std::move(checked->query);
  job->robot = std::move(checked->robot);
  job->occupancy_costs = std::move(checked->occupancy_costs);
  if (!inline_grid) job->footprints = &maps.footprints();
  job->received = now;
  job->timeout_ms = msg.timeout_ms == 0 ? options.default_timeout_ms
                                        : std::min(msg.timeout_ms, options.max_timeout_ms);
  job->deadline = now + std::chrono::milliseconds(job->timeout_ms);
  switch (board.push(job)) {
    case JobBoard::Push::queued:
      parts_.changes.changed();
      break;
    case JobBoard::Push::full:  // not reached (see above), answered all the same
      parts_.counters.busy.fetch_add(1);
      return reject(Validation::fail(StatusCode::busy, "queue full; retry later"));
    case JobBoard::Push::duplicate:  // not reached (see above), ignored all the same
      parts_.counters.duplicates.fetch_add(1);
      return;
    case JobBoard::Push::closed:
      return reject(Validation::fail(StatusCode::shutting_down, "server is shutting down"));
  }
}

}  // namespace rstar::server
