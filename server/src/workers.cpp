// The worker pool: plan and answer. See workers.hpp.

#include "workers.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <exception>
#include <optional>
#include <string>
#include <utility>

#include "ids.hpp"
#include "robot.hpp"

namespace rstar::server {
namespace {

using namespace std::chrono_literals;
using wire::StatusCode;
using wire::Validation;

/// A request stub with just the ids, for wire::to_reply.
wire::PlanRequestMsg ids_of(const JobKey& key) {
  wire::PlanRequestMsg msg;
  msg.client_id = key.client_id;
  msg.request_id = key.request_id;
  return msg;
}

}  // namespace

Workers::Workers(Parts parts, std::function<void()> wake_dds)
    : parts_(parts), wake_dds_(std::move(wake_dds)) {}

void Workers::start() {
  threads_.reserve(parts_.options.workers);
  for (std::size_t i = 0; i < parts_.options.workers; ++i) {
    threads_.emplace_back([this, i] { run(i); });
  }
}

void Workers::join() {
  for (std::thread& w : threads_)
    if (w.joinable()) w.join();
  threads_.clear();
}

void Workers::run(std::size_t index) {
  Counters& counters = parts_.counters;
  std::optional<core::Engine> engine;
  for (;;) {
    JobPtr job;
    try {
      if (!engine) engine.emplace();
      job = parts_.board.pop();
    } catch (const std::exception& e) {
      spdlog::error("worker {}: {}", index, e.what());
      std::this_thread::sleep_for(100ms);  // back off: this is out of memory or worse
      continue;
    }
    if (!job) break;
    parts_.changes.changed();
    const auto started = Clock::now();
    if (started >= job->deadline) {
      // Expired between the DDS thread's sweeps: answered like the queued ones it expires.
      finished(*job);
      parts_.replies.expired(*job);
      continue;
    }
    wire::PlanReplyMsg reply;
    try {
      reply = plan(*engine, *job, started);
    } catch (const std::exception& e) {
      // The engine may be half-way through growing its workspace: start from a fresh one.
      engine.reset();
      reply = wire::to_reply(
          job->key.client_id, job->key.request_id,
          Validation::fail(StatusCode::internal, std::string("planning failed: ") + e.what()));
    } catch (...) {
      engine.reset();
      reply = wire::to_reply(
          job->key.client_id, job->key.request_id,
          Validation::fail(StatusCode::internal, "planning failed: unknown exception"));
    }
    reply.queue_wait_us = micros(started - job->received);
    reply.transit_us = job->transit_us;
    switch (reply.status) {
      case StatusCode::ok:
        counters.ok.fetch_add(1);
        break;
      case StatusCode::cancelled:
        counters.cancelled.fetch_add(1);
        break;
      case StatusCode::timeout:
        counters.timed_out.fetch_add(1);
        break;
      case StatusCode::internal:
        counters.internal.fetch_add(1);
        spdlog::error("request {}:{}: {}", short_id(reply.client_id), reply.request_id,
                      reply.message);
        break;
      default:
        break;
    }
    counters.served.fetch_add(1);
    // Off the board before the reply goes out: a client that reuses the id after its reply is
    // not refused as a duplicate.
    finished(*job);
    spdlog::debug("request {}:{} {} -> {} queue {} us planning {} us", short_id(reply.client_id),
                  reply.request_id, core::to_string(job->query.algorithm),
                  wire::to_string(reply.status), reply.queue_wait_us, reply.telemetry.time_us);
    parts_.replies.send(reply);
    parts_.latency.record(
        std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - job->received));
    // What a large query grew goes back now, not when the worker next sees a small one: the
    // memory budget counts each idle worker at kWorkspaceKept.
    if (engine) engine->trim(kWorkspaceKept);
    job.reset();  // its grid and its memory charge with it
  }
}

void Workers::finished(const Job& job) {
  parts_.board.finish(job);
  if (!parts_.stop_requested.load()) return;
  try {
    wake_dds_();  // the DDS thread waits for the last running job
  } catch (const std::exception& e) {
    spdlog::error("waking the DDS thread: {}", e.what());
  }
}

wire::PlanReplyMsg Workers::plan(core::Engine& engine, Job& job, Clock::time_point started) {
  const JobKey& key = job.key;
  const std::string waited = std::to_string(micros(started - job.received) / 1000) + " ms";
  const core::Budget budget{job.deadline, UINT64_MAX, job.stop.get_token()};
  RobotPlan planned;
  core::PlanResult& result = planned.result;
  if (job.stop.stop_requested()) {
    result.status = core::Status::cancelled;  // between pop() and here: the search would not see
  } else {                                    // it on a grid smaller than its check interval
    planned = plan_for_robot(engine, job.grid, job.query, job.robot, budget, job.footprints,
                             job.occupancy_costs);
  }
  if (result.status == core::Status::timeout) {
    result.message = "deadline of " + std::to_string(job.timeout_ms) + " ms reached after " +
                     std::to_string(result.telemetry.time_us / 1000) + " ms of planning and " +
                     waited + " queued (" + result.message + ")";
  }
  wire::PlanReplyMsg reply = wire::to_reply(ids_of(key), std::move(result), parts_.limits);
  add_robot_members(std::move(planned), reply);
  if (reply.status == StatusCode::cancelled && job.stopped_for_shutdown.load()) {
    reply.status = StatusCode::shutting_down;
    reply.message = "server '" + parts_.options.server_id +
                    "' is shutting down; planning stopped after " + "the " +
                    std::to_string(parts_.options.shutdown_grace.count()) +
                    " ms grace period: send the request to another server";
  } else if (reply.status == StatusCode::cancelled) {
    reply.message = "cancelled by the client while planning";
  }
  return reply;
}

}  // namespace rstar::server
