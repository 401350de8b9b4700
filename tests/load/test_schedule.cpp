// The open loop's Poisson schedule: seeded and reproducible, strictly increasing, and its gaps are
// exponential with the asked mean (mean, coefficient of variation, memorylessness, a
// Kolmogorov–Smirnov bound) and its counts per window have the Poisson dispersion. Seeded: the
// thresholds (several standard errors wide) hold for these seeds by construction, not by luck.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "load/load_engine.hpp"

namespace rstar::cli {
namespace {

std::vector<double> gaps_s(double rate, std::uint64_t seed, std::size_t n) {
  PoissonSchedule schedule(rate, seed);
  std::vector<double> gaps;
  std::chrono::nanoseconds previous{0};
  for (std::size_t i = 0; i < n; ++i) {
    const std::chrono::nanoseconds at = schedule.next();
    gaps.push_back(std::chrono::duration<double>(at - previous).count());
    previous = at;
  }
  return gaps;
}

TEST(PoissonSchedule, SameSeedSameArrivalsStrictlyIncreasing) {
  PoissonSchedule a(500, 7);
  PoissonSchedule b(500, 7);
  PoissonSchedule c(500, 8);
  std::chrono::nanoseconds previous{-1};
  int differ = 0;
  for (int i = 0; i < 10'000; ++i) {
    const auto x = a.next();
    ASSERT_EQ(x, b.next());
    differ += x != c.next() ? 1 : 0;
    ASSERT_GT(x, previous);
    previous = x;
  }
  EXPECT_GT(differ, 9'900);
}

TEST(PoissonSchedule, GapsAreExponentialWithMeanOneOverRate) {
  constexpr std::size_t kN = 200'000;
  for (const double rate : {10.0, 250.0, 20'000.0}) {
    SCOPED_TRACE(rate);
    const std::vector<double> gaps = gaps_s(rate, 11, kN);
    const double mean_gap = 1 / rate;
    double sum = 0;
    double sum_sq = 0;
    std::size_t longer_than_mean = 0;
    for (const double g : gaps) {
      sum += g;
      sum_sq += g * g;
      longer_than_mean += g > mean_gap ? 1 : 0;
    }
    const double mean = sum / kN;
    const double sd = std::sqrt(sum_sq / kN - mean * mean);
    // The standard error of the mean is mean_gap / sqrt(N) = 0.22 %: allow 5 of them.
    EXPECT_NEAR(mean / mean_gap, 1.0, 5 / std::sqrt(double(kN)));
    // Exponential: standard deviation = mean (a fixed-interval schedule would give 0).
    EXPECT_NEAR(sd / mean, 1.0, 0.02);
    // Memoryless: P(gap > mean) = 1/e.
    EXPECT_NEAR(static_cast<double>(longer_than_mean) / kN, std::exp(-1.0), 0.005);

    // Kolmogorov–Smirnov against the exponential CDF: D < 1.63 / sqrt(N) is the 1 % level.
    std::vector<double> sorted = gaps;
    std::sort(sorted.begin(), sorted.end());
    double d = 0;
    for (std::size_t i = 0; i < kN; ++i) {
      const double cdf = 1 - std::exp(-sorted[i] * rate);
      d = std::max({d, std::abs(cdf - double(i) / kN), std::abs(cdf - double(i + 1) / kN)});
    }
    EXPECT_LT(d, 1.63 / std::sqrt(double(kN)));
  }
}

TEST(PoissonSchedule, CountsPerWindowArePoisson) {
  // 1000/s over 200 s in 10 ms windows: each window's count is Poisson with mean 10, so the
  // variance equals the mean (dispersion index 1; the standard error of the index is about
  // sqrt(2 / 20000) = 1 %).
  PoissonSchedule schedule(1000, 3);
  constexpr int kWindows = 20'000;
  std::vector<int> counts(kWindows, 0);
  for (;;) {
    const auto at = schedule.next();
    const auto window = at / std::chrono::milliseconds(10);
    if (window >= kWindows) break;
    ++counts[static_cast<std::size_t>(window)];
  }
  double sum = 0;
  double sum_sq = 0;
  for (const int c : counts) {
    sum += c;
    sum_sq += double(c) * c;
  }
  const double mean = sum / kWindows;
  const double variance = sum_sq / kWindows - mean * mean;
  EXPECT_NEAR(mean, 10.0, 0.15);
  EXPECT_NEAR(variance / mean, 1.0, 0.05);
}

TEST(PoissonSchedule, RefusesANonPositiveRate) {
  EXPECT_THROW(PoissonSchedule(0, 1), std::invalid_argument);
  EXPECT_THROW(PoissonSchedule(-3, 1), std::invalid_argument);
  EXPECT_THROW(PoissonSchedule(std::nan(""), 1), std::invalid_argument);
}

}  // namespace
}  // namespace rstar::cli
