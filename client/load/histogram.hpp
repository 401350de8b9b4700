#pragma once
// A log-linear histogram of non-negative integers (latencies in microseconds), HDR-style: values
// below 2^kSubBits each have their own bucket; above, every power-of-two range [2^e, 2^(e+1)) is
// cut into 2^(kSubBits-1) equal buckets. A percentile is the midpoint of the bucket holding the
// nearest-rank order statistic, clamped to the exact minimum and maximum, so it is within
// kRelativeError of that order statistic (exact below 2^kSubBits). Fixed memory (about 60 KB),
// O(1) to record, whatever the number of samples.

#include <array>
#include <cstdint>

namespace rstar::cli {

class Histogram {
 public:
  static constexpr int kSubBits = 8;
  /// |reported − exact| ≤ kRelativeError · exact for every percentile.
  static constexpr double kRelativeError = 1.0 / (1 << kSubBits);

  void record(std::uint64_t value);
  /// Adds every sample of `other`.
  void merge(const Histogram& other);

  std::uint64_t count() const { return count_; }
  /// 0 when empty.
  std::uint64_t min() const { return count_ == 0 ? 0 : min_; }
  std::uint64_t max() const { return max_; }
  /// Exact (the sum is kept exactly); 0 when empty.
  double mean() const;
  /// The nearest-rank q-quantile, q in [0, 1] (0.5 = median; 1 = max): the value of rank
  /// ceil(q · count), within kRelativeError. 0 when empty.
  std::uint64_t percentile(double q) const;
  /// The nearest rank ceil(q · count), in 1..count (count ≥ 1), as percentile() takes it.
  static std::uint64_t rank_of(double q, std::uint64_t count);

  /// Bucket arithmetic, exposed for the tests.
  static std::size_t bucket_of(std::uint64_t value);
  static std::uint64_t bucket_low(std::size_t bucket);
  /// The largest value in the bucket.
  static std::uint64_t bucket_high(std::size_t bucket);

 private:
  static constexpr std::size_t kHalf = std::size_t{1} << (kSubBits - 1);
  /// Groups 0 (exact values below 2^kSubBits, two halves) to 64 − kSubBits.
  static constexpr std::size_t kBuckets = (64 - kSubBits + 2) * kHalf;

  std::array<std::uint64_t, kBuckets> counts_{};
  std::uint64_t count_ = 0;
  std::uint64_t min_ = 0;
  std::uint64_t max_ = 0;
  // The exact sum, as 128 bits so that not even 2^64 values of 2^64 − 1 overflow it.
  __extension__ using Sum = unsigned __int128;
  Sum sum_ = 0;
};

}  // namespace rstar::cli
