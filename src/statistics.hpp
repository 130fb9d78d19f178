// Order statistics for timing summaries (closed-loop runs, the CLI's repetitions).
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

}  // namespace dockmpc::internal
