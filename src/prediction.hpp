// The advanced-step prediction: where the nominal model says the vessel will be one sample
// from now under the command it holds until then.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "dockmpc/vessel.hpp"

namespace dockmpc::internal {

// RK4 on sub-steps of at most `max_substep` seconds with the control held (zero-order hold);
// azimuth angles stop at their limits, as the plant's do. Fixed-capacity vectors: no heap.
inline StateVector<double> predict_state(const VesselModel& model, const StateVector<double>& state,
                                         const ControlVector<double>& control, double duration,
                                         double max_substep = 0.1) {
  StateVector<double> x = state;
  const int steps = std::max(1, static_cast<int>(std::ceil(duration / max_substep - 1e-9)));
  const double h = duration / steps;
  const auto& thrusters = model.parameters().thrusters;
  for (int step = 0; step < steps; ++step) {
    const StateVector<double> k1 = model.state_derivative(x, control);
    const StateVector<double> k2 = model.state_derivative(StateVector<double>(x + 0.5 * h * k1), control);
    const StateVector<double> k3 = model.state_derivative(StateVector<double>(x + 0.5 * h * k2), control);
    const StateVector<double> k4 = model.state_derivative(StateVector<double>(x + h * k3), control);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    for (int i = 0; i < model.thruster_count(); ++i)
      if (const int a = model.angle_state(i); a >= 0) x(a) = std::clamp(x(a), thrusters[i].min_angle, thrusters[i].max_angle);
  }
  return x;
}

}  // namespace dockmpc::internal
