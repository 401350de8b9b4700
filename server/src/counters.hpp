#pragma once
// What the server has done, as counters every part bumps (Counters), and a notice of each
// observable change (Changes) for Server::wait_until. Any thread: the counters are atomics, and
// Changes' lock is a leaf (nothing else is locked or called under it).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>

namespace rstar::server {

struct Counters {
  std::atomic<std::uint64_t> received{0}, replied{0}, served{0}, ok{0}, rejected{0}, busy{0},
      cancelled{0}, timed_out{0}, internal{0}, reply_failures{0}, reply_waits{0}, cancels{0},
      duplicates{0}, abandoned{0}, shed{0}, forbidden{0}, maps_refused{0};
};

class Changes {
 public:
  /// Bumps the change count and wakes every wait_until.
  void changed();
  /// Waits until `holds()` is true or `timeout` has passed; the last answer of `holds()`. It is
  /// called without Changes' lock held (it may take other locks: the board's, for one).
  bool wait_until(const std::function<bool()>& holds, std::chrono::milliseconds timeout) const;

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable changes_;
  std::uint64_t count_ = 0;  // under mutex_
};

}  // namespace rstar::server
