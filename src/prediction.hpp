// The advanced-step prediction: where the model (under the estimated disturbance b) says the
// vessel will be one sample from now under the command it holds until then.
#pragma once

#include <Eigen/Core>
#include <algorithm>

#include "dockmpc/command.hpp"
#include "dockmpc/vessel.hpp"
#include "rk4.hpp"

namespace dockmpc::internal {

// A command as the model's control vector u = [forces | azimuth rates] (the model's order).
inline ControlVector<double> control_of(const VesselModel& model, const Command& command) {
  ControlVector<double> control(model.control_size());
  for (int i = 0; i < model.thruster_count(); ++i) control(model.force_control(i)) = command.forces(i);
  for (int a = 0; a < model.azimuth_count(); ++a) control(model.rate_control(a)) = command.azimuth_rates(a);
  return control;
}

// RK4 on sub-steps of at most `max_substep` seconds with the control held (zero-order hold);
// azimuth angles stop at their limits, as the plant's do. Fixed-capacity vectors: no heap.
inline StateVector<double> predict_state(const VesselModel& model, const StateVector<double>& state,
                                         const ControlVector<double>& control, double duration,
                                         const Eigen::Vector3d& bias = Eigen::Vector3d::Zero(),
                                         double max_substep = 0.1) {
  StateVector<double> x = state;
  const int steps = substep_count(duration, max_substep);
  const double h = duration / steps;
  const auto& thrusters = model.parameters().thrusters;
  auto derivative = [&](const StateVector<double>& at, double) { return model.state_derivative(at, control, bias); };
  for (int step = 0; step < steps; ++step) {
    x = rk4_step(derivative, x, 0.0, h);
    for (int i = 0; i < model.thruster_count(); ++i)
      if (const int a = model.angle_state(i); a >= 0) x(a) = std::clamp(x(a), thrusters[i].min_angle, thrusters[i].max_angle);
  }
  return x;
}

}  // namespace dockmpc::internal
