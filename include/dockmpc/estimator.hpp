// The controller's state and disturbance estimator: an extended Kalman filter on the 3-DOF model
// with a slowly varying generalised force bias b = [b_N, b_E, b_M] (a force in the NED frame [N]
// and a yaw moment [N m]), M nu_dot + D nu = T(alpha) f + R(psi)' b (VesselModel::state_derivative).
//
// Why a force bias in NED, and not a current velocity: three integrating disturbances for the
// three pose outputs make the docking offset-free in x, y and psi alike (a current alone, two
// numbers, cannot also absorb a yaw moment from wind or model error), b is what current, wind and
// model mismatch all add up to at the berth, and a bias fixed in NED stays right while the
// vessel turns (Fossen's bias model of dynamic positioning). The current's heading dependence
// through the anisotropic damping is not modelled: the filter tracks it as a slow change of b.
//
// The filter state is [x, y, psi, u, v, r, alpha..., b_N, b_E, b_M]. Each update predicts from
// the previous update under the command held since (forces and rates clipped to the thruster
// limits; RK4 sub-steps of at most 0.1 s; the covariance through the model's analytic Jacobian)
// and corrects with a full-state measurement (heading innovation wrapped to (-pi, pi]). The first
// measurement, one after a gap longer than max_gap_s, or one whose time goes backwards restarts
// the filter at that measurement (the bias estimate is kept). Nothing is allocated after
// construction. SI units, radians.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "dockmpc/command.hpp"
#include "dockmpc/vessel.hpp"

namespace dockmpc {

struct EstimatorOptions {
  bool enabled = true;  // false: the controller plans from the raw measurement with b = 0
  // Measurement noise, standard deviations (docs/formulation.md, "Disturbance estimation"):
  double position_std = 0.1;             // [m] DGNSS
  double heading_std = 1.745e-3;         // [rad] 0.1 deg, gyrocompass or GNSS compass
  double speed_std = 0.02;               // [m/s] u, v from GNSS Doppler velocity
  double yaw_rate_std = 3.5e-4;          // [rad/s] 0.02 deg/s, rate gyro
  double angle_std = 8.7e-3;             // [rad] 0.5 deg, azimuth angle feedback
  // Process noise, standard deviations of white noise per sqrt(s):
  double acceleration_std = 0.01;        // [m/s^2] on u, v (thrust lag, model mismatch)
  double yaw_acceleration_std = 1e-4;    // [rad/s^2] on r
  double angle_rate_std = 1e-3;          // [rad/s] on the azimuth angles
  double bias_force_std = 2e3;           // [N] random walk of b_N, b_E
  double bias_moment_std = 1e5;          // [N m] random walk of b_M
  // Relative uncertainty of the model's thrust and damping accelerations (mass, damping, thrust
  // lag): white noise of std model_uncertainty (|M^-1 T f| + |M^-1 D nu|) per sqrt(s) on u, v, r.
  double model_uncertainty = 0.2;
  // Prior standard deviations of b at a restart (its estimate starts at zero).
  double initial_bias_force_std = 1e5;   // [N]
  double initial_bias_moment_std = 5e6;  // [N m]
  double max_gap_s = 10.0;               // [s]

  bool IsValid(std::string* error) const;
};

class DisturbanceEstimator {
 public:
  // Throws std::invalid_argument naming the field for bad options or parameters.
  DisturbanceEstimator(const VesselParameters& vessel, const EstimatorOptions& options);
  ~DisturbanceEstimator();
  DisturbanceEstimator(const DisturbanceEstimator&) = delete;
  DisturbanceEstimator& operator=(const DisturbanceEstimator&) = delete;

  // Predicts to `time` under `held` (the command applied since the previous update) and corrects
  // with `measurement`. Returns false, changing nothing, for a measurement of the wrong size or
  // with a non-finite value, or a non-finite time.
  bool update(double time, const Eigen::VectorXd& measurement, const Command& held);
  // Forgets everything: the next update restarts at its measurement with b = 0.
  void reset();
  // The prediction applies commands as failed thrusters do: no force from a lost one, no turning
  // of a stuck azimuth (Controller::set_thruster_status).
  void set_thruster_status(int thruster, ThrusterStatus status);

  bool initialised() const;
  const Eigen::VectorXd& state() const;      // [x, y, psi, u, v, r, alpha...]
  Eigen::Vector3d disturbance() const;       // b = [b_N, b_E, b_M]
  const Eigen::MatrixXd& covariance() const; // of [state, b]

 private:
  struct Implementation;
  std::unique_ptr<Implementation> implementation_;
};

}  // namespace dockmpc
