// The classical Runge-Kutta step and the sub-step count shared by the plant simulator and the
// advanced-step prediction.
#pragma once

#include <algorithm>
#include <cmath>

namespace dockmpc::internal {

// How many equal sub-steps of at most `max_substep` seconds cover `duration` (at least one).
inline int substep_count(double duration, double max_substep) {
  return std::max(1, static_cast<int>(std::ceil(duration / max_substep - 1e-9)));
}

// One RK4 step of x' = derivative(x, t) from (x, t) over h.
template <class State, class Derivative>
State rk4_step(const Derivative& derivative, const State& x, double t, double h) {
  const State k1 = derivative(x, t);
  const State k2 = derivative(State(x + 0.5 * h * k1), t + 0.5 * h);
  const State k3 = derivative(State(x + 0.5 * h * k2), t + 0.5 * h);
  const State k4 = derivative(State(x + h * k3), t + h);
  return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace dockmpc::internal
