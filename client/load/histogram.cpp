#include "load/histogram.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace rstar::cli {

std::size_t Histogram::bucket_of(std::uint64_t value) {
  if (value < 2 * kHalf) return static_cast<std::size_t>(value);
  // value has kSubBits + group significant bits; its top kSubBits pick the bucket in the group.
  const auto group = static_cast<std::size_t>(std::bit_width(value)) - kSubBits;
  return group * kHalf + static_cast<std::size_t>(value >> group);
}

std::uint64_t Histogram::bucket_low(std::size_t bucket) {
  if (bucket < 2 * kHalf) return bucket;
  const std::size_t group = bucket / kHalf - 1;
  return static_cast<std::uint64_t>(bucket - group * kHalf) << group;
}

std::uint64_t Histogram::bucket_high(std::size_t bucket) {
  if (bucket < 2 * kHalf) return bucket;
  const std::size_t group = bucket / kHalf - 1;
  return bucket_low(bucket) + ((std::uint64_t{1} << group) - 1);
}

void Histogram::record(std::uint64_t value) {
  ++counts_[bucket_of(value)];
  min_ = count_ == 0 ? value : std::min(min_, value);
  max_ = std::max(max_, value);
  ++count_;
  sum_ += value;
}

void Histogram::merge(const Histogram& other) {
  if (other.count_ == 0) return;
  for (std::size_t i = 0; i < kBuckets; ++i)
    counts_[i] += other.counts_[i];
  min_ = count_ == 0 ? other.min_ : std::min(min_, other.min_);
  max_ = std::max(max_, other.max_);
  count_ += other.count_;
  sum_ += other.sum_;
}

double Histogram::mean() const {
  if (count_ == 0) return 0;
  return static_cast<double>(sum_) / static_cast<double>(count_);
}

std::uint64_t Histogram::rank_of(double q, std::uint64_t count) {
  q = std::clamp(q, 0.0, 1.0);
  // Less a hair, so that 0.999 · 1000 (998.999...9 or 999.000...1 in binary) is rank 999.
  const double exact = q * static_cast<double>(count) * (1 - 1e-12);
  const auto rank = static_cast<std::uint64_t>(std::ceil(exact));
  return std::clamp<std::uint64_t>(rank, 1, count);
}

std::uint64_t Histogram::percentile(double q) const {
  if (count_ == 0) return 0;
  const std::uint64_t rank = rank_of(q, count_);
  if (rank == count_) return max_;
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBuckets; ++i) {
    seen += counts_[i];
    if (seen >= rank) {
      const std::uint64_t low = bucket_low(i);
      const std::uint64_t middle = low + (bucket_high(i) - low) / 2;
      return std::clamp(middle, min_, max_);
    }
  }
  return max_;
}

}  // namespace rstar::cli
