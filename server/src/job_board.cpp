#include "job_board.hpp"

#include <algorithm>

namespace rstar::server {

namespace {

/// Tells the core it is in a spin-wait loop (frees pipeline resources for the sibling thread).
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

}  // namespace

JobBoard::JobBoard(std::size_t capacity, std::chrono::microseconds idle_spin)
    : capacity_(capacity), idle_spin_(idle_spin) {}

void JobBoard::spin_while_idle() const {
  if (idle_spin_.count() <= 0 || ready_hint_.load(std::memory_order_relaxed)) return;
  const auto until = Clock::now() + idle_spin_;
  int polls = 0;
  while (!ready_hint_.load(std::memory_order_relaxed)) {
    cpu_relax();
    if (++polls % 64 == 0 && Clock::now() >= until) return;  // the clock costs more than a poll
  }
}

JobBoard::Push JobBoard::push(JobPtr job) {
  {
    std::lock_guard lock(mutex_);
    if (closed_) return Push::closed;
    if (running_.contains(job->key)) return Push::duplicate;
    const auto q = queues_.find(job->key.client_id);
    if (q != queues_.end() && std::any_of(q->second.begin(), q->second.end(),
                                          [&](const JobPtr& j) { return j->key == job->key; })) {
      return Push::duplicate;
    }
    if (depth_ >= capacity_) return Push::full;
    auto& fifo = queues_[job->key.client_id];
    if (fifo.empty()) rotation_.push_back(job->key.client_id);
    fifo.push_back(std::move(job));
    ++depth_;
    publish_ready();
  }
  ready_.notify_one();
  return Push::queued;
}

JobPtr JobBoard::pop() {
  spin_while_idle();
  std::unique_lock lock(mutex_);
  ready_.wait(lock, [&] { return closed_ || (!paused_ && depth_ > 0); });
  if (closed_) return nullptr;
  const wire::Guid client = rotation_.front();
  rotation_.pop_front();
  auto q = queues_.find(client);
  JobPtr job = std::move(q->second.front());
  q->second.pop_front();
  if (q->second.empty()) {
    queues_.erase(q);
  } else {
    rotation_.push_back(client);  // its next request waits for every other client's turn
  }
  --depth_;
  publish_ready();
  running_.emplace(job->key, job);
  return job;
}

void JobBoard::finish(const Job& job) {
  std::lock_guard lock(mutex_);
  running_.erase(job.key);
}

void JobBoard::unqueue(const JobPtr& job) {
  const auto q = queues_.find(job->key.client_id);
  if (q == queues_.end()) return;
  auto& fifo = q->second;
  const auto it = std::find(fifo.begin(), fifo.end(), job);
  if (it == fifo.end()) return;
  fifo.erase(it);
  --depth_;
  publish_ready();
  if (fifo.empty()) {
    queues_.erase(q);
    rotation_.remove(job->key.client_id);
  }
}

JobBoard::Cancelled JobBoard::cancel(const JobKey& key) {
  std::lock_guard lock(mutex_);
  if (const auto r = running_.find(key); r != running_.end()) {
    r->second->stop.request_stop();
    return {Where::running, r->second};
  }
  const auto q = queues_.find(key.client_id);
  if (q == queues_.end()) return {};
  const auto it = std::find_if(q->second.begin(), q->second.end(),
                               [&](const JobPtr& j) { return j->key == key; });
  if (it == q->second.end()) return {};
  JobPtr job = *it;
  job->stop.request_stop();
  unqueue(job);
  return {Where::queued, std::move(job)};
}

std::vector<JobPtr> JobBoard::take_expired(Clock::time_point now) {
  std::lock_guard lock(mutex_);
  std::vector<JobPtr> expired;
  for (const auto& [client, fifo] : queues_) {
    for (const JobPtr& j : fifo) {
      if (j->deadline <= now) expired.push_back(j);
    }
  }
  for (const JobPtr& j : expired)
    unqueue(j);
  return expired;
}

std::optional<Clock::time_point> JobBoard::next_deadline() const {
  std::lock_guard lock(mutex_);
  std::optional<Clock::time_point> next;
  for (const auto& [client, fifo] : queues_) {
    for (const JobPtr& j : fifo) {
      if (!next || j->deadline < *next) next = j->deadline;
    }
  }
  return next;
}

std::vector<JobPtr> JobBoard::close() {
  std::vector<JobPtr> queued;
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
    queued.reserve(depth_);
    for (auto& [client, fifo] : queues_) {
      for (JobPtr& j : fifo)
        queued.push_back(std::move(j));
    }
    queues_.clear();
    rotation_.clear();
    depth_ = 0;
    publish_ready();
  }
  ready_.notify_all();
  return queued;
}

std::vector<JobPtr> JobBoard::running() const {
  std::lock_guard lock(mutex_);
  std::vector<JobPtr> jobs;
  jobs.reserve(running_.size());
  for (const auto& [key, job] : running_)
    jobs.push_back(job);
  return jobs;
}

void JobBoard::pause(bool paused) {
  {
    std::lock_guard lock(mutex_);
    paused_ = paused;
    publish_ready();
  }
  ready_.notify_all();
}

bool JobBoard::contains(const JobKey& key) const {
  std::lock_guard lock(mutex_);
  if (running_.contains(key)) return true;
  const auto q = queues_.find(key.client_id);
  return q != queues_.end() && std::any_of(q->second.begin(), q->second.end(),
                                           [&](const JobPtr& j) { return j->key == key; });
}

std::size_t JobBoard::clients() const {
  std::lock_guard lock(mutex_);
  std::size_t n = queues_.size();
  const wire::Guid* last = nullptr;
  for (const auto& [key, job] : running_) {  // ordered by client id first
    if (last != nullptr && *last == key.client_id) continue;
    last = &key.client_id;
    if (!queues_.contains(key.client_id)) ++n;
  }
  return n;
}

std::vector<JobPtr> JobBoard::take_client(const wire::Guid& client) {
  std::lock_guard lock(mutex_);
  std::vector<JobPtr> taken;
  const auto q = queues_.find(client);
  if (q == queues_.end()) return taken;
  taken.assign(q->second.begin(), q->second.end());
  depth_ -= taken.size();
  publish_ready();
  queues_.erase(q);
  rotation_.remove(client);
  return taken;
}

bool JobBoard::full() const {
  std::lock_guard lock(mutex_);
  return depth_ >= capacity_;
}

std::size_t JobBoard::depth() const {
  std::lock_guard lock(mutex_);
  return depth_;
}

std::size_t JobBoard::in_flight() const {
  std::lock_guard lock(mutex_);
  return running_.size();
}

}  // namespace rstar::server
