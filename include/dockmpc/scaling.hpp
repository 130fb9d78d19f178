// How the NLP is scaled for the solvers (docs/formulation.md, "Scaling"): characteristic
// magnitudes of the variables and the objective. Both backends solve the same scaled NLP.
#pragma once

namespace dockmpc {

// Characteristic magnitudes: variables are divided by them, so that Ipopt sees order-one numbers.
struct Scaling {
  double position = 100.0;  // [m] x, y and the spatial constraint rows
  double heading = 1.0;     // [rad]
  double speed = 3.0;       // [m/s] u, v
  double yaw_rate = 0.02;   // [rad/s]
  double angle = 1.0;       // [rad] azimuth angles
  // Multiplies the objective; 0 means 1 / (T (Q_x + Q_y) position^2), the cost of holding
  // the vessel one position scale off the dock for the whole horizon.
  double objective = 0.0;
};

}  // namespace dockmpc
