#include "dockmpc/simulator.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "command_limits.hpp"
#include "dockmpc/geometry.hpp"
#include "dockmpc/model/field_error.hpp"
#include "rk4.hpp"

namespace dockmpc {

PlantSimulator::PlantSimulator(const VesselParameters& vessel, const Disturbances& disturbances, double max_substep)
    : model_(vessel), disturbances_(disturbances), max_substep_(max_substep), random_(disturbances.seed) {
  if (!(max_substep > 0.0) || !std::isfinite(max_substep))
    throw_field_error("simulation.max_substep_s", "must be finite and > 0, got " + format_number(max_substep));
  if (!(disturbances.mass_scale > 0.0) || !std::isfinite(disturbances.mass_scale))
    throw_field_error("disturbances.mass_scale", "must be finite and > 0, got " + format_number(disturbances.mass_scale));
  if (!(disturbances.damping_scale >= 0.0) || !std::isfinite(disturbances.damping_scale))
    throw_field_error("disturbances.damping_scale",
                      "must be finite and >= 0, got " + format_number(disturbances.damping_scale));
  if (!(disturbances.thrust_time_constant >= 0.0) || !std::isfinite(disturbances.thrust_time_constant))
    throw_field_error("disturbances.thrust_time_constant_s",
                      "must be finite and >= 0, got " + format_number(disturbances.thrust_time_constant));
  if (!disturbances.current.allFinite() || !disturbances.wind_force.allFinite() ||
      !std::isfinite(disturbances.current_turn_rate))
    throw_field_error("disturbances", "current and wind must be finite");
  if (disturbances.measurement_noise.size() != 0 && disturbances.measurement_noise.size() != model_.state_size())
    throw_field_error("disturbances.measurement_noise", "needs one standard deviation per state (" +
                                                            std::to_string(model_.state_size()) + "), got " +
                                                            std::to_string(disturbances.measurement_noise.size()));
  plant_inverse_mass_ = (disturbances.mass_scale * vessel.mass).inverse();
  plant_damping_ = disturbances.damping_scale * vessel.damping;
  state_ = Eigen::VectorXd::Zero(model_.state_size());
  forces_ = Eigen::VectorXd::Zero(model_.thruster_count());
  status_.assign(model_.thruster_count(), ThrusterStatus::kWorking);
}

void PlantSimulator::set_thruster_status(int thruster, ThrusterStatus status) {
  if (thruster < 0 || thruster >= model_.thruster_count())
    throw_field_error("faults.thruster", "no thruster " + std::to_string(thruster) + " (the vessel has " +
                                             std::to_string(model_.thruster_count()) + ")");
  if (status == ThrusterStatus::kStuck && model_.angle_state(thruster) < 0)
    throw_field_error("faults.mode", "thruster " + model_.parameters().thrusters[thruster].name +
                                         " has a fixed angle and cannot be stuck");
  status_[thruster] = status;
}

void PlantSimulator::reset(const Eigen::VectorXd& state, double time) {
  if (state.size() != model_.state_size() || !state.allFinite())
    throw std::invalid_argument("simulator: the initial state needs " + std::to_string(model_.state_size()) +
                                " finite numbers");
  state_ = state;
  time_ = time;
  forces_.setZero();
}

Eigen::VectorXd PlantSimulator::derivative(const Eigen::VectorXd& x, const Eigen::VectorXd& forces,
                                           const Eigen::VectorXd& rates, double time) const {
  Eigen::VectorXd x_dot(x.size());
  const Eigen::Vector2d velocity = to_ned(x(kHeading), x.segment<2>(kSurge));
  x_dot(kNorth) = velocity.x();
  x_dot(kEast) = velocity.y();
  x_dot(kHeading) = x(kYawRate);
  const Eigen::Vector3d current_body = current_in_body(x(kHeading), time);
  const Eigen::Vector2d wind = to_body(x(kHeading), disturbances_.wind_force);
  const Eigen::Vector3d wind_body(wind.x(), wind.y(), 0.0);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model_.control_size());
  u.head(model_.thruster_count()) = forces;
  const Eigen::Vector3d tau = model_.thrust(x, u);
  const Eigen::Vector3d relative = x.segment<3>(kSurge) - current_body;
  x_dot.segment<3>(kSurge) = plant_inverse_mass_ * (tau + wind_body - plant_damping_ * relative);
  for (int a = 0; a < model_.azimuth_count(); ++a) x_dot(kFirstAngle + a) = rates(a);
  return x_dot;
}

void PlantSimulator::advance(const Command& command, double duration,
                             const std::function<void(double, const Eigen::VectorXd&)>& observe) {
  const auto& thrusters = model_.parameters().thrusters;
  Eigen::VectorXd target = Eigen::VectorXd::Zero(model_.thruster_count());
  Eigen::VectorXd rates = Eigen::VectorXd::Zero(model_.azimuth_count());
  for (int i = 0; i < model_.thruster_count(); ++i) {
    target(i) = i < command.forces.size() ? internal::applied_force(model_, i, command.forces(i), status_[i]) : 0.0;
    if (status_[i] == ThrusterStatus::kLost) forces_(i) = 0.0;  // no lag on the way down: the drive is gone
  }
  for (int a = 0; a < model_.azimuth_count(); ++a)
    rates(a) = a < command.azimuth_rates.size()
                   ? internal::applied_rate(model_, a, command.azimuth_rates(a), status_[model_.azimuth_thruster(a)])
                   : 0.0;
  const int steps = internal::substep_count(duration, max_substep_);
  const double h = duration / steps;
  for (int step = 0; step < steps; ++step) {
    // Thrust lag, exact for a constant target over the sub-step.
    if (disturbances_.thrust_time_constant > 0.0)
      forces_ = target + (forces_ - target) * std::exp(-h / disturbances_.thrust_time_constant);
    else
      forces_ = target;
    // Rates stop at the angle limits: an angle at its limit does not move further out.
    Eigen::VectorXd step_rates = rates;
    for (int a = 0; a < model_.azimuth_count(); ++a) {
      const Thruster& t = thrusters[model_.azimuth_thruster(a)];
      const double angle = state_(kFirstAngle + a);
      const double headroom = step_rates(a) > 0 ? t.max_angle - angle : angle - t.min_angle;
      step_rates(a) = std::copysign(std::min(std::abs(step_rates(a)), std::max(0.0, headroom) / h), step_rates(a));
    }
    state_ = internal::rk4_step(
        [&](const Eigen::VectorXd& x, double t) { return derivative(x, forces_, step_rates, t); }, state_, time_, h);
    time_ += h;
    if (observe) observe(time_, state_);
  }
}

Eigen::Vector3d PlantSimulator::current_in_body(double heading, double time) const {
  // The current in NED, turned slowly, then seen in the body frame.
  const Eigen::Vector2d current = Eigen::Rotation2Dd(disturbances_.current_turn_rate * time) * disturbances_.current;
  const Eigen::Vector2d body = to_body(heading, current);
  return {body.x(), body.y(), 0.0};
}

Eigen::Vector3d PlantSimulator::disturbance_force() const {
  // The damping of the water's motion past the hull.
  const Eigen::Vector3d body = plant_damping_ * current_in_body(state_(kHeading), time_);
  const Eigen::Vector2d ned = to_ned(state_(kHeading), body.head<2>());
  return {ned.x() + disturbances_.wind_force.x(), ned.y() + disturbances_.wind_force.y(), body.z()};
}

Eigen::VectorXd PlantSimulator::measure() {
  Eigen::VectorXd measured = state_;
  if (disturbances_.measurement_noise.size() == 0) return measured;
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < measured.size(); ++i) measured(i) += disturbances_.measurement_noise(i) * normal(random_);
  return measured;
}

void PlantSimulator::scan(const std::vector<LandPolygon>& land, const RangeSensorOptions& sensor, RangeScan& out) const {
  scan_land(land, state_.head<2>(), sensor, out);
}

}  // namespace dockmpc
