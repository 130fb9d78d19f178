// The plant: the vessel model integrated by RK4 on sub-steps (at most max_substep seconds),
// with the command held constant over each call of advance() (zero-order hold).
//
// The plant's azimuth angles follow the commanded rates, clipped to the rate limit and stopped at
// the angle limits; forces are clipped to their limits and, with a thrust time constant, follow
// the command as a first-order lag. Optional disturbances: an ocean current (NED, constant or
// slowly turning; the damping acts on the velocity relative to the water), a constant wind force
// (NED), model mismatch (scale factors on M and D) and seeded Gaussian measurement noise.
// State layout as VesselModel: [x, y, psi, u, v, r, alpha...]. SI units, radians.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <random>
#include <vector>

#include "dockmpc/command.hpp"
#include "dockmpc/range_sensor.hpp"
#include "dockmpc/vessel.hpp"

namespace dockmpc {

struct Disturbances {
  Eigen::Vector2d current = Eigen::Vector2d::Zero();   // water velocity, NED [m/s]
  double current_turn_rate = 0.0;                       // rotation of the current direction [rad/s]
  Eigen::Vector2d wind_force = Eigen::Vector2d::Zero();  // NED [N]
  double mass_scale = 1.0;                              // plant M = mass_scale * model M
  double damping_scale = 1.0;                           // plant D = damping_scale * model D
  double thrust_time_constant = 0.0;                    // [s], 0 = thrust follows the command at once
  // Standard deviations of the measurement noise per state component; empty = no noise.
  Eigen::VectorXd measurement_noise;
  unsigned seed = 1;
};

class PlantSimulator {
 public:
  // Throws std::invalid_argument for non-finite or non-positive disturbance parameters.
  PlantSimulator(const VesselParameters& vessel, const Disturbances& disturbances, double max_substep = 0.1);

  void reset(const Eigen::VectorXd& state, double time = 0.0);
  // Integrates for `duration` seconds under `command`; calls `observe(time, state)` after every
  // sub-step (for checks at every plant step).
  void advance(const Command& command, double duration,
               const std::function<void(double, const Eigen::VectorXd&)>& observe = {});

  // A thruster failure from now on: kLost gives no thrust whatever is commanded; kStuck freezes
  // an azimuth's angle (its thrust still follows the command). Throws std::invalid_argument for
  // a thruster out of range or a stuck fixed-angle thruster.
  void set_thruster_status(int thruster, ThrusterStatus status);
  ThrusterStatus thruster_status(int thruster) const { return status_[thruster]; }

  double time() const { return time_; }
  const Eigen::VectorXd& state() const { return state_; }
  const Eigen::VectorXd& applied_forces() const { return forces_; }
  // The state as a sensor reports it: the true state plus the configured noise.
  Eigen::VectorXd measure();
  // What current and wind put on the vessel at rest at its present heading, in the form of the
  // controller's disturbance b: [NED force [N, N], yaw moment [N m]] (for comparing estimates).
  Eigen::Vector3d disturbance_force() const;
  const VesselModel& model() const { return model_; }
  // What a range sensor at the vessel's origin returns from the land now (scan_land).
  void scan(const std::vector<LandPolygon>& land, const RangeSensorOptions& sensor, RangeScan& scan) const;

 private:
  Eigen::VectorXd derivative(const Eigen::VectorXd& state, const Eigen::VectorXd& forces,
                             const Eigen::VectorXd& rates, double time) const;
  Eigen::Vector3d current_in_body(double heading, double time) const;  // [u_c, v_c, 0]

  VesselModel model_;
  Disturbances disturbances_;
  double max_substep_;
  Eigen::Matrix3d plant_inverse_mass_, plant_damping_;
  Eigen::VectorXd state_, forces_;
  std::vector<ThrusterStatus> status_;
  double time_ = 0.0;
  std::mt19937 random_;
};

}  // namespace dockmpc
