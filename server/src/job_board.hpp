#pragma once
// The bounded queue between the DDS thread and the workers, and the set of running jobs, under
// one lock so a job is always exactly one of: queued, running, or gone.
//
// Fair across clients: each client has its own FIFO and the workers take from the clients in
// round-robin order, so one client's burst cannot hold back another's single request. The
// capacity is shared (a per-client cap can be added in push()).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <list>
#include <map>
#include <mutex>
#include <optional>
#include <vector>

#include "job.hpp"

namespace rstar::server {

class JobBoard {
 public:
  /// `idle_spin`: how long pop() polls an empty queue before it waits on the condition variable.
  explicit JobBoard(std::size_t capacity,
                    std::chrono::microseconds idle_spin = std::chrono::microseconds{0});

  enum class Push { queued, full, duplicate, closed };
  /// Queues the job unless the queue is full, a job with the same key is queued or running, or
  /// the board is closed.
  Push push(JobPtr job);

  /// Blocks until a job may run (not paused, queue not empty), marks it running and returns it;
  /// nullptr once the board is closed (queued jobs are not handed out after close()). With an
  /// idle spin, an empty queue is polled (without the lock) for that long before it blocks.
  JobPtr pop();
  /// The worker is done with a job pop() returned.
  void finish(const Job& job);

  enum class Where { queued, running, unknown };
  struct Cancelled {
    Where where = Where::unknown;
    JobPtr job;  ///< queued: removed from the queue, for the caller to answer; running: stopping
  };
  /// A queued job is removed; a running one has its stop requested.
  Cancelled cancel(const JobKey& key);

  /// Removes and returns the queued jobs whose deadline is at or before `now`.
  std::vector<JobPtr> take_expired(Clock::time_point now);
  /// The earliest deadline of a queued job.
  std::optional<Clock::time_point> next_deadline() const;

  /// Refuses further pushes, wakes every pop() (they return nullptr) and returns the queued jobs,
  /// oldest first per client.
  std::vector<JobPtr> close();
  /// The running jobs, e.g. to stop them for shutdown.
  std::vector<JobPtr> running() const;

  /// While paused pop() hands nothing out (for tests and maintenance).
  void pause(bool paused);

  bool contains(const JobKey& key) const;
  /// Clients with a job queued or running: the server's per-client state.
  std::size_t clients() const;
  /// Removes and returns every queued job of `client` (running ones are left to finish).
  std::vector<JobPtr> take_client(const wire::Guid& client);
  bool full() const;
  std::size_t depth() const;
  std::size_t in_flight() const;
  std::size_t capacity() const { return capacity_; }

 private:
  /// Removes a queued job from its client's FIFO (and the client from the rotation when empty).
  void unqueue(const JobPtr& job);

  /// Polls until the queue looks non-empty or `idle_spin_` has passed.
  void spin_while_idle() const;
  /// Whether pop() would return now (a job to hand out, or closed), readable without the lock.
  /// Called under the lock after every change of depth_, paused_ or closed_.
  void publish_ready() {
    ready_hint_.store(closed_ || (!paused_ && depth_ > 0), std::memory_order_relaxed);
  }

  const std::size_t capacity_;
  const std::chrono::microseconds idle_spin_;
  std::atomic<bool> ready_hint_{false};
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  /// Per-client FIFOs; a client is in rotation_ exactly when its FIFO is non-empty.
  std::map<wire::Guid, std::deque<JobPtr>> queues_;
  std::list<wire::Guid> rotation_;
  std::size_t depth_ = 0;
  std::map<JobKey, JobPtr> running_;
  bool paused_ = false;
  bool closed_ = false;
};

}  // namespace rstar::server
