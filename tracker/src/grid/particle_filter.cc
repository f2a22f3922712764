#include "shapetrack/tracker/grid/particle_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "shapetrack/tracker/common/random.h"

namespace shapetrack::tracker {

uint64_t StreamSeed(uint64_t seed, uint64_t step, uint64_t index) {
  return MixSeed(MixSeed(seed ^ 0x5851f42d4c957f2dULL) + MixSeed(step) * 0x2545f4914f6cdd1dULL +
                 index);
}

std::vector<double> NormalizeLogWeights(const std::vector<double>& log_weights) {
  const std::size_t n = log_weights.size();
  std::vector<double> w(n, 0.0);
  double mx = -std::numeric_limits<double>::infinity();
  for (double l : log_weights)
    if (std::isfinite(l)) mx = std::max(mx, l);
  if (!std::isfinite(mx)) {
    std::fill(w.begin(), w.end(), n ? 1.0 / static_cast<double>(n) : 0.0);
    return w;
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    w[i] = std::isfinite(log_weights[i]) ? std::exp(log_weights[i] - mx) : 0.0;
    sum += w[i];
  }
  for (double& x : w) x /= sum;
  return w;
}

double EffectiveSampleSize(const std::vector<double>& weights) {
  double s = 0.0;
  for (double w : weights) s += w * w;
  return s > 0.0 ? 1.0 / s : 0.0;
}

std::vector<int> SystematicResample(const std::vector<double>& weights, double u) {
  const int n = static_cast<int>(weights.size());
  std::vector<int> ancestors(n);
  if (n == 0) return ancestors;
  double cumulative = weights[0];
  int i = 0;
  for (int k = 0; k < n; ++k) {
    const double target = (u + k) / n;
    while (target >= cumulative && i < n - 1) cumulative += weights[++i];
    ancestors[k] = i;
  }
  return ancestors;
}

}  // namespace shapetrack::tracker
