// The collocation intervals in time: the first of length `first`, the others of length `rest`
// (T / N). A uniform grid has first == rest. A receding horizon that keeps its grid fixed in
// absolute time shortens the first interval by each sample instead of re-sampling the plan off
// the grid (docs/formulation.md, "Warm start on a fixed grid").
#pragma once

#include <algorithm>
#include <cmath>

namespace dockmpc::internal {

struct TimeGrid {
  int intervals = 1;
  double first = 1.0;
  double rest = 1.0;

  double length(int k) const { return k == 0 ? first : rest; }
  double start(int k) const { return k == 0 ? 0.0 : first + (k - 1) * rest; }
  double end() const { return start(intervals); }
  // The interval holding time t (clamped to [0, end]) and t's place tau in [0, 1] within it.
  int locate(double t, double* tau = nullptr) const {
    int k = 0;
    double position = t / first;
    if (t >= first - 1e-9 * rest) {
      position = (t - first) / rest;
      k = 1 + static_cast<int>(std::floor(position + 1e-9));
      position -= k - 1;
    }
    if (k > intervals - 1) {
      k = intervals - 1;
      position = (t - start(k)) / length(k);
    }
    if (tau) *tau = std::clamp(position, 0.0, 1.0);
    return k;
  }
};

}  // namespace dockmpc::internal
