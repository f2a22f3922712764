// Descriptive statistics of Monte-Carlo samples, NaN-aware (NaN samples are skipped and not
// counted in n).
#pragma once

#include <vector>

namespace shapetrack::eval {

struct Summary {
  double mean = 0.0;
  double std = 0.0;       ///< sample standard deviation (n - 1); 0 for n = 1
  double median = 0.0;
  double p5 = 0.0;        ///< 5th percentile (linear interpolation between order statistics)
  double p95 = 0.0;
  double ci95_low = 0.0;  ///< mean -/+ t(0.975, n-1) * std / sqrt(n); equals the mean for n = 1
  double ci95_high = 0.0;
  int n = 0;              ///< finite samples used; all other fields are NaN when n = 0
};

/// Percentile q in [0, 1] of sorted finite values (R type 7 / NumPy default).
double Percentile(const std::vector<double>& sorted, double q);

Summary Summarize(const std::vector<double>& samples);

/// a[i] - b[i] over the indices where both are finite (the paired difference of two trackers
/// over the same seeds). Throws std::invalid_argument on a size mismatch.
std::vector<double> PairedDifferences(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace shapetrack::eval
