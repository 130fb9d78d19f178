// Order statistics for timing summaries (closed-loop runs, the CLI's repetitions) and the
// confidence interval of a campaign's success rate.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace dockmpc::internal {

// The q-quantile (0 <= q <= 1) with linear interpolation between order statistics; 0 for none.
inline double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double position = q * (values.size() - 1);
  const std::size_t low = static_cast<std::size_t>(std::floor(position));
  const std::size_t high = std::min(values.size() - 1, low + 1);
  return values[low] + (position - low) * (values[high] - values[low]);
}

// The Wilson score interval of a proportion, `successes` of `trials`, at z standard deviations
// (1.96: 95 %); unlike the normal approximation it stays inside [0, 1] and is useful at 0 or n.
struct Interval {
  double low = 0.0, high = 1.0;
};
inline Interval wilson_interval(int successes, int trials, double z = 1.959963984540054) {
  if (trials <= 0) return {};
  const double n = trials, p = successes / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

}  // namespace dockmpc::internal
