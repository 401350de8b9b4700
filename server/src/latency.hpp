#pragma once
// End-to-end server-side latency over a sliding window: a small fixed-bucket histogram per time
// slot, the window being the last `slots` slots. Recording and reading are O(buckets); nothing
// allocates after construction.

#include <array>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <vector>

namespace rstar::server {

class LatencyWindow {
 public:
  using Clock = std::chrono::steady_clock;
  /// Bucket i holds latencies up to upper_bound_us(i): four buckets per power of two from 1 µs,
  /// so a percentile is within about 19 % of the truth; the last bucket holds everything above.
  static constexpr std::size_t kBuckets = 4 * 36 + 1;
  static std::uint64_t upper_bound_us(std::size_t bucket);
  static std::size_t bucket_of(std::uint64_t us);

  /// A window of `slots` slots of `slot` each (10 × 1 s: the last 9 to 10 seconds).
  explicit LatencyWindow(std::chrono::milliseconds slot = std::chrono::seconds(1),
                         std::size_t slots = 10);

  void record(std::chrono::microseconds latency, Clock::time_point now = Clock::now());

  struct Summary {
    std::uint64_t count = 0;
    std::uint64_t p50_us = 0;  ///< the upper bound of the bucket holding the percentile
    std::uint64_t p99_us = 0;
  };
  /// Over the slots still inside the window at `now`; zeros when it saw nothing.
  Summary summary(Clock::time_point now = Clock::now()) const;

 private:
  struct Slot {
    std::int64_t epoch = -1;  ///< which slot-length interval since the clock's epoch it counts
    std::uint64_t count = 0;
    std::array<std::uint32_t, kBuckets> buckets{};
  };
  std::int64_t epoch_of(Clock::time_point t) const;

  const std::chrono::milliseconds slot_;
  mutable std::mutex mutex_;
  std::vector<Slot> slots_;
};

}  // namespace rstar::server
