#pragma once
// The workers: a pool of threads that take jobs off the board, plan each with an Engine of
// their own, and answer through Replies. A job is off the board before its reply goes out, so a
// client that reuses the id after its reply is not refused as a duplicate.
//
// Threads: start() and join() from the thread that owns the server (join after the board is
// closed and every job finished: the workers then return from pop()); the rest on the workers'
// own threads, which share nothing but the board, Replies, the counters and the latency window
// (each thread-safe) and hold no lock of their own.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

#include "counters.hpp"
#include "job_board.hpp"
#include "latency.hpp"
#include "replies.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/server/server.hpp"
#include "rstar/wire/convert.hpp"

namespace rstar::server {

/// What a worker's workspace keeps between requests: the rest is returned after each reply.
constexpr std::uint64_t kWorkspaceKept = std::uint64_t{64} << 20;

class Workers {
 public:
  /// The parts a worker uses; all of them outlive the Workers.
  struct Parts {
    const ServerOptions& options;
    const wire::Limits& limits;
    JobBoard& board;
    Replies& replies;
    Counters& counters;
    Changes& changes;
    LatencyWindow& latency;
    /// While it is set, a worker that finishes a job wakes the DDS thread (`wake_dds`), which
    /// waits for the last running one.
    const std::atomic<bool>& stop_requested;
  };
  Workers(Parts parts, std::function<void()> wake_dds);
  ~Workers() { join(); }
  Workers(const Workers&) = delete;
  Workers& operator=(const Workers&) = delete;

  /// Starts options.workers threads; throws when one cannot be started (those started keep
  /// running until the board closes: join() then).
  void start();
  /// Waits for every worker to return (after the board is closed).
  void join();

 private:
  void run(std::size_t index);
  wire::PlanReplyMsg plan(core::Engine& engine, Job& job, Clock::time_point started);
  /// Takes a job off the board; while stopping, wakes the DDS thread to see it.
  void finished(const Job& job);

  Parts parts_;
  const std::function<void()> wake_dds_;
  std::vector<std::thread> threads_;
};

}  // namespace rstar::server
