#include "shapetrack/eval/statistics.h"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace shapetrack::eval {

double Percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return sorted[lo] + f * (sorted[hi] - sorted[lo]);
}

Summary Summarize(const std::vector<double>& samples) {
  std::vector<double> v;
  v.reserve(samples.size());
  for (double x : samples)
    if (std::isfinite(x)) v.push_back(x);
  Summary s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.mean = s.std = s.median = s.p5 = s.p95 = s.ci95_low = s.ci95_high = nan;
    return s;
  }
  std::sort(v.begin(), v.end());  // sorted first: the sums then do not depend on input order
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / s.n;
  double ss = 0.0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.std = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
  s.median = Percentile(v, 0.5);
  s.p5 = Percentile(v, 0.05);
  s.p95 = Percentile(v, 0.95);
  double half = 0.0;
  if (s.n > 1) {
    const boost::math::students_t t(static_cast<double>(s.n - 1));
    half = boost::math::quantile(t, 0.975) * s.std / std::sqrt(static_cast<double>(s.n));
  }
  s.ci95_low = s.mean - half;
  s.ci95_high = s.mean + half;
  return s;
}

std::vector<double> PairedDifferences(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) throw std::invalid_argument("PairedDifferences: size mismatch");
  std::vector<double> d;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::isfinite(a[i]) && std::isfinite(b[i])) d.push_back(a[i] - b[i]);
  return d;
}

}  // namespace shapetrack::eval
