#include "latency.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

namespace rstar::server {
namespace {

constexpr std::size_t kPerOctave = 4;

/// 2^(i/4) rounded up, for i < kBuckets - 1.
constexpr std::array<std::uint64_t, LatencyWindow::kBuckets> make_bounds() {
  // Each octave 2^o .. 2^(o+1) is split at 2^o · {1.19, 1.41, 1.68, 2} (2^(1/4) steps), computed
  // in fixed point so the table is constexpr.
  constexpr std::array<std::uint64_t, kPerOctave> kSteps = {1189, 1415, 1682, 2000};
  std::array<std::uint64_t, LatencyWindow::kBuckets> b{};
  for (std::size_t i = 0; i + 1 < b.size(); ++i) {
    const std::uint64_t base = std::uint64_t{1} << (i / kPerOctave);
    b[i] = std::max<std::uint64_t>(1, (base * kSteps[i % kPerOctave] + 999) / 1000);
  }
  b.back() = UINT64_MAX;
  return b;
}
constexpr auto kBounds = make_bounds();

}  // namespace

std::uint64_t LatencyWindow::upper_bound_us(std::size_t bucket) {
  return kBounds[std::min(bucket, kBuckets - 1)];
}

std::size_t LatencyWindow::bucket_of(std::uint64_t us) {
  return static_cast<std::size_t>(std::lower_bound(kBounds.begin(), kBounds.end(), us) -
                                  kBounds.begin());
}

LatencyWindow::LatencyWindow(std::chrono::milliseconds slot, std::size_t slots)
    : slot_(slot), slots_(slots) {
  if (slot.count() <= 0 || slots == 0) {
    throw std::invalid_argument("LatencyWindow needs a positive slot length and at least 1 slot");
  }
}

std::int64_t LatencyWindow::epoch_of(Clock::time_point t) const {
  return std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count() /
         slot_.count();
}

void LatencyWindow::record(std::chrono::microseconds latency, Clock::time_point now) {
  const std::int64_t epoch = epoch_of(now);
  const auto us = static_cast<std::uint64_t>(std::max<std::int64_t>(latency.count(), 0));
  std::lock_guard lock(mutex_);
  Slot& s = slots_[static_cast<std::size_t>(epoch) % slots_.size()];
  if (s.epoch != epoch) {
    s = Slot{};
    s.epoch = epoch;
  }
  ++s.count;
  ++s.buckets[bucket_of(us)];
}

LatencyWindow::Summary LatencyWindow::summary(Clock::time_point now) const {
  const std::int64_t epoch = epoch_of(now);
  const auto oldest = epoch - static_cast<std::int64_t>(slots_.size()) + 1;
  std::array<std::uint64_t, kBuckets> merged{};
  Summary out;
  {
    std::lock_guard lock(mutex_);
    for (const Slot& s : slots_) {
      if (s.epoch < oldest || s.epoch > epoch) continue;
      out.count += s.count;
      for (std::size_t i = 0; i < kBuckets; ++i)
        merged[i] += s.buckets[i];
    }
  }
  if (out.count == 0) return out;
  auto percentile = [&](double p) {
    // The smallest bucket whose cumulative count reaches ceil(p · count).
    const auto rank = static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(out.count)));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBuckets; ++i) {
      seen += merged[i];
      if (seen >= std::max<std::uint64_t>(rank, 1)) return upper_bound_us(i);
    }
    return upper_bound_us(kBuckets - 1);
  };
  out.p50_us = percentile(0.50);
  out.p99_us = percentile(0.99);
  return out;
}

}  // namespace rstar::server
