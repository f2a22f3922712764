// Summary statistics and paired differences against values computed by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "shapetrack/eval/statistics.h"

namespace ev = shapetrack::eval;

TEST(Statistics, PercentileInterpolates) {
  const std::vector<double> v{1, 2, 3, 4, 5};
  EXPECT_DOUBLE_EQ(ev::Percentile(v, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(ev::Percentile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(ev::Percentile(v, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(ev::Percentile(v, 0.05), 1.2);  // pos 0.2
  EXPECT_DOUBLE_EQ(ev::Percentile(v, 0.95), 4.8);
  EXPECT_TRUE(std::isnan(ev::Percentile({}, 0.5)));
}

TEST(Statistics, SummaryOfKnownSample) {
  // Mean 5, sample std = sqrt(32/7), t(0.975, 7) = 2.364624...
  const ev::Summary s = ev::Summarize({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(s.n, 8);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.std, std::sqrt(32.0 / 7.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.median, 4.5);
  const double half = 2.3646242510102993 * std::sqrt(32.0 / 7.0) / std::sqrt(8.0);
  EXPECT_NEAR(s.ci95_low, 5.0 - half, 1e-9);
  EXPECT_NEAR(s.ci95_high, 5.0 + half, 1e-9);
  EXPECT_NEAR(s.p5, 2.0 + 0.35 * 2.0, 1e-12);   // pos 0.35 between 2 and 4
  EXPECT_NEAR(s.p95, 7.0 + 0.65 * 2.0, 1e-12);  // pos 6.65 between 7 and 9
}

TEST(Statistics, NanIsSkippedAndOrderDoesNotMatter) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ev::Summary a = ev::Summarize({0.1, nan, 0.7, 0.2, 1e-9});
  const ev::Summary b = ev::Summarize({1e-9, 0.2, 0.7, 0.1});
  EXPECT_EQ(a.n, 4);
  EXPECT_EQ(a.mean, b.mean);  // bitwise: sums are taken in sorted order
  EXPECT_EQ(a.std, b.std);
}

TEST(Statistics, EmptyAndSingle) {
  const ev::Summary e = ev::Summarize({});
  EXPECT_EQ(e.n, 0);
  EXPECT_TRUE(std::isnan(e.mean));
  const ev::Summary one = ev::Summarize({3.5});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.std, 0.0);
  EXPECT_EQ(one.ci95_low, 3.5);
  EXPECT_EQ(one.ci95_high, 3.5);
}

TEST(Statistics, PairedDifferencesSkipMissingPairs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> d = ev::PairedDifferences({1, 2, nan, 4}, {0.5, nan, 1, 1});
  ASSERT_EQ(d.size(), 2u);
  EXPECT_DOUBLE_EQ(d[0], 0.5);
  EXPECT_DOUBLE_EQ(d[1], 3.0);
  EXPECT_THROW(ev::PairedDifferences({1}, {1, 2}), std::invalid_argument);
}
