// The load tool's histogram: its buckets tile the integers, and every percentile is within the
// stated relative error of the exact nearest-rank order statistic, on distributions with and
// without heavy tails.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "load/histogram.hpp"
#include "rstar/core/rng.hpp"

namespace rstar::cli {
namespace {

constexpr double kQuantiles[] = {0.0, 0.001, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 0.999, 0.9999, 1.0};

std::uint64_t exact_percentile(std::vector<std::uint64_t> sorted, double q) {
  std::sort(sorted.begin(), sorted.end());
  return sorted[Histogram::rank_of(q, sorted.size()) - 1];
}

void expect_within_error(const std::vector<std::uint64_t>& values) {
  Histogram h;
  for (const std::uint64_t v : values)
    h.record(v);
  std::vector<std::uint64_t> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_EQ(h.count(), values.size());
  EXPECT_EQ(h.min(), sorted.front());
  EXPECT_EQ(h.max(), sorted.back());
  for (const double q : kQuantiles) {
    const std::uint64_t exact = sorted[Histogram::rank_of(q, sorted.size()) - 1];
    const std::uint64_t got = h.percentile(q);
    const double error = std::abs(static_cast<double>(got) - static_cast<double>(exact));
    EXPECT_LE(error, Histogram::kRelativeError * static_cast<double>(exact))
        << "q " << q << ": histogram " << got << ", exact " << exact;
  }
}

TEST(Histogram, BucketsTileTheIntegersWithBoundedWidth) {
  // Every bucket starts right after the previous one ends, and is at most 2 · kRelativeError of
  // its lowest value wide (so its midpoint is within kRelativeError of any value in it).
  std::uint64_t expected_low = 0;
  for (std::size_t b = 0;; ++b) {
    const std::uint64_t low = Histogram::bucket_low(b);
    const std::uint64_t high = Histogram::bucket_high(b);
    ASSERT_EQ(low, expected_low) << "bucket " << b;
    ASSERT_LE(low, high);
    ASSERT_EQ(Histogram::bucket_of(low), b);
    ASSERT_EQ(Histogram::bucket_of(high), b);
    if (low > 0) {
      ASSERT_LE(static_cast<double>(high - low),
                2 * Histogram::kRelativeError * static_cast<double>(low))
          << "bucket " << b;
    }
    if (high == std::numeric_limits<std::uint64_t>::max()) break;
    expected_low = high + 1;
  }
}

TEST(Histogram, SmallValuesAreExact) {
  Histogram h;
  std::vector<std::uint64_t> values;
  for (std::uint64_t v = 0; v < 256; ++v) {
    for (std::uint64_t i = 0; i <= v % 5; ++i) {
      h.record(v);
      values.push_back(v);
    }
  }
  for (const double q : kQuantiles)
    EXPECT_EQ(h.percentile(q), exact_percentile(values, q)) << "q " << q;
}

TEST(Histogram, UniformLatenciesWithinTheStatedError) {
  core::Rng rng(1);
  std::vector<std::uint64_t> values;
  for (int i = 0; i < 100'000; ++i)
    values.push_back(100 + rng.below(20'000));
  expect_within_error(values);
}

TEST(Histogram, HeavyTailedLatenciesWithinTheStatedError) {
  // Log-uniform over six decades (1 µs .. 1 s) plus a few huge outliers: the tail percentiles are
  // where a linear histogram or a sampled reservoir goes wrong.
  core::Rng rng(2);
  std::vector<std::uint64_t> values;
  for (int i = 0; i < 200'000; ++i)
    values.push_back(static_cast<std::uint64_t>(std::pow(10.0, 6 * rng.uniform())));
  for (int i = 0; i < 50; ++i)
    values.push_back(1'000'000'000ULL + rng.below(1'000'000'000));
  expect_within_error(values);
}

TEST(Histogram, ExtremeValuesWithinTheStatedError) {
  core::Rng rng(3);
  std::vector<std::uint64_t> values;
  for (int i = 0; i < 1000; ++i)
    values.push_back(rng.next());
  values.push_back(std::numeric_limits<std::uint64_t>::max());
  values.push_back(0);
  expect_within_error(values);
}

TEST(Histogram, MeanIsExactAndMergeEqualsOneHistogram) {
  core::Rng rng(4);
  Histogram all;
  Histogram a;
  Histogram b;
  std::uint64_t sum = 0;
  for (int i = 0; i < 10'000; ++i) {
    const std::uint64_t v = rng.below(1'000'000);
    sum += v;
    all.record(v);
    (i % 3 == 0 ? a : b).record(v);
  }
  EXPECT_DOUBLE_EQ(all.mean(), static_cast<double>(sum) / 10'000);
  a.merge(b);
  EXPECT_EQ(a.count(), all.count());
  EXPECT_EQ(a.min(), all.min());
  EXPECT_EQ(a.max(), all.max());
  EXPECT_DOUBLE_EQ(a.mean(), all.mean());
  for (const double q : kQuantiles)
    EXPECT_EQ(a.percentile(q), all.percentile(q));
}

TEST(Histogram, EmptyAndSingleValue) {
  Histogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.percentile(0.5), 0u);
  EXPECT_EQ(h.max(), 0u);
  EXPECT_EQ(h.mean(), 0);
  h.record(123'456'789);
  for (const double q : kQuantiles)
    EXPECT_EQ(h.percentile(q), 123'456'789u) << "one value: clamped to min and max";
}

TEST(Histogram, NearestRank) {
  EXPECT_EQ(Histogram::rank_of(0.5, 1), 1u);
  EXPECT_EQ(Histogram::rank_of(0.5, 10), 5u);
  EXPECT_EQ(Histogram::rank_of(0.999, 1000), 999u);
  EXPECT_EQ(Histogram::rank_of(0.99, 1000), 990u);
  EXPECT_EQ(Histogram::rank_of(0.9, 7), 7u);  // ceil(6.3)
  EXPECT_EQ(Histogram::rank_of(0.0, 7), 1u);
  EXPECT_EQ(Histogram::rank_of(1.0, 7), 7u);
}

}  // namespace
}  // namespace rstar::cli
