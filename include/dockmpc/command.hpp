// What a controller sends to the thrusters, and what the plant and the estimator take in.
#pragma once

#include <Eigen/Core>

namespace dockmpc {

// What the controller sends: one force per thruster [N], one rate per azimuth [rad/s].
struct Command {
  Eigen::VectorXd forces;
  Eigen::VectorXd azimuth_rates;
};

}  // namespace dockmpc
