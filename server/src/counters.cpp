// Counters and change notices: see counters.hpp.

#include "counters.hpp"

namespace rstar::server {

void Changes::changed() {
  {
    std::lock_guard lock(mutex_);
    ++count_;
  }
  changes_.notify_all();
}

bool Changes::wait_until(const std::function<bool()>& holds,
                         std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::unique_lock lock(mutex_);
  for (;;) {
    const std::uint64_t seen = count_;
    lock.unlock();  // holds() takes the board's lock: never both at once
    if (holds()) return true;
    lock.lock();
    if (!changes_.wait_until(lock, deadline, [&] { return count_ != seen; })) {
      lock.unlock();
      return holds();
    }
  }
}

}  // namespace rstar::server
