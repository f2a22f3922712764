// The project's own draws (common/random.h): moments over many samples, determinism, and a few
// fixed values, so that a change of an algorithm (which would change every simulated scan and
// every particle) is caught here rather than as a silent shift of the figures.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "shapetrack/tracker/common/random.h"

namespace st = shapetrack::tracker;

namespace {

struct Moments {
  double mean = 0, var = 0;
};

template <typename Draw>
Moments Sample(int n, Draw draw) {
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = draw();
    s += x;
    s2 += x * x;
  }
  Moments m;
  m.mean = s / n;
  m.var = s2 / n - m.mean * m.mean;
  return m;
}

TEST(Random, FixedValuesOfTheAlgorithms) {
  // If one of these changes, the algorithm changed: every seed now gives other scans and
  // particles. Re-record only on purpose (and re-record the golden hash of tests/sim).
  st::StreamRng r(st::DeriveSeed(2013, "golden"));
  EXPECT_EQ(r.Next(), 0x2ec9579f31fe9917ULL);
  EXPECT_DOUBLE_EQ(r.Uniform(), 0.25926932716903051);
  EXPECT_DOUBLE_EQ(r.Gaussian(), 0.65154091938406589);
  EXPECT_EQ(r.Below(7), 5u);
  const std::vector<int> knuth = {5, 1, 4, 4, 1, 3, 1, 1};    // mean 3: Knuth
  const std::vector<int> ptrs = {46, 47, 31, 34, 32, 51, 57, 29};  // mean 40: PTRS
  for (int k : knuth) EXPECT_EQ(r.Poisson(3.0), k);
  for (int k : ptrs) EXPECT_EQ(r.Poisson(40.0), k);
}

TEST(Random, SameSeedSameStreamOtherSeedOtherStream) {
  st::StreamRng a(7), b(7), c(8);
  for (int i = 0; i < 100; ++i) {
    const double x = a.Gaussian() + a.Uniform() + a.Poisson(2.5) + a.Poisson(25.0) + a.Below(10);
    EXPECT_EQ(x, b.Gaussian() + b.Uniform() + b.Poisson(2.5) + b.Poisson(25.0) + b.Below(10));
  }
  EXPECT_NE(a.Next(), c.Next());
  // Named streams under one parent are distinct and reproducible.
  EXPECT_EQ(st::DeriveSeed(1, "grid-resample"), st::DeriveSeed(1, "grid-resample"));
  EXPECT_NE(st::DeriveSeed(1, "grid-resample"), st::DeriveSeed(1, "grid-predict"));
  EXPECT_NE(st::DeriveSeed(1, "sensor", 0), st::DeriveSeed(1, "sensor", 1));
}

TEST(Random, UniformAndBelowAreUniform) {
  st::StreamRng r(11);
  const int n = 200000;
  const Moments u = Sample(n, [&] { return r.Uniform(); });
  EXPECT_NEAR(u.mean, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(u.var, 1.0 / 12, 0.002);
  const Moments w = Sample(n, [&] { return r.Uniform(-2.0, 6.0); });
  EXPECT_NEAR(w.mean, 2.0, 5 * std::sqrt(64.0 / 12 / n));
  EXPECT_NEAR(w.var, 64.0 / 12, 0.1);
  for (int i = 0; i < 1000; ++i) {
    const double x = r.Uniform(-2.0, 6.0);
    EXPECT_GE(x, -2.0);
    EXPECT_LT(x, 6.0);
  }
  // Below(7): every value, each about n/7 times (binomial 5-sigma band).
  std::vector<int> count(7, 0);
  for (int i = 0; i < n; ++i) {
    const uint64_t k = r.Below(7);
    ASSERT_LT(k, 7u);
    ++count[k];
  }
  const double p = 1.0 / 7, band = 5 * std::sqrt(n * p * (1 - p));
  for (int c : count) EXPECT_NEAR(c, n * p, band);
  EXPECT_EQ(r.Below(1), 0u);
  EXPECT_EQ(r.Below(0), 0u);
}

TEST(Random, GaussianHasUnitMomentsAndNormalTails) {
  st::StreamRng r(99);
  const int n = 200000;
  int beyond2 = 0;
  double s4 = 0;
  const Moments g = Sample(n, [&] {
    const double x = r.Gaussian();
    beyond2 += std::abs(x) > 2.0;
    s4 += x * x * x * x;
    return x;
  });
  EXPECT_NEAR(g.mean, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(g.var, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(s4 / n, 3.0, 0.1);  // kurtosis of the normal
  const double p2 = std::erfc(2.0 / std::sqrt(2.0));  // P(|x| > 2) = 0.0455
  EXPECT_NEAR(beyond2, n * p2, 5 * std::sqrt(n * p2 * (1 - p2)));
}

TEST(Random, PoissonHasTheMeanVarianceAndMassOfAPoisson) {
  st::StreamRng r(2024);
  const int n = 200000;
  // Both methods and the switch between them (Knuth below 10, PTRS from 10).
  for (double lambda : {0.3, 3.0, 9.99, 10.0, 12.0, 40.0, 1000.0}) {
    std::vector<int> count(64, 0);
    const Moments m = Sample(n, [&] {
      const int k = r.Poisson(lambda);
      EXPECT_GE(k, 0);
      if (k < 64) ++count[static_cast<std::size_t>(k)];
      return static_cast<double>(k);
    });
    EXPECT_NEAR(m.mean, lambda, 5 * std::sqrt(lambda / n)) << lambda;
    EXPECT_NEAR(m.var, lambda, 5 * std::sqrt((lambda + 2 * lambda * lambda) / n)) << lambda;
    // The mass function at a few counts around the mean.
    for (int k = std::max(0, static_cast<int>(lambda) - 3); k <= static_cast<int>(lambda) + 3 && k < 64; ++k) {
      const double p = std::exp(-lambda + k * std::log(lambda) - std::lgamma(k + 1.0));
      EXPECT_NEAR(count[static_cast<std::size_t>(k)], n * p, 5 * std::sqrt(n * p * (1 - p)) + 1) << lambda << " k " << k;
    }
  }
  EXPECT_EQ(r.Poisson(0.0), 0);
  EXPECT_EQ(r.Poisson(-1.0), 0);
}

}  // namespace
