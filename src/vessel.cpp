#include "dockmpc/vessel.hpp"

#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "error.hpp"

namespace dockmpc {

const char* to_string(ThrusterStatus status) {
  switch (status) {
    case ThrusterStatus::kWorking: return "working";
    case ThrusterStatus::kLost: return "lost";
    case ThrusterStatus::kStuck: return "stuck";
  }
  return "unknown";
}

VesselParameters northern_clipper() {
  const double length = 76.2, gravity = 9.8, mass = 6000e3;
  const Eigen::Matrix3d normalisation = Eigen::Vector3d(1.0, 1.0, length).asDiagonal();
  Eigen::Matrix3d mass_bis, damping_bis;
  mass_bis << 1.1274, 0, 0, 0, 1.8902, -0.0744, 0, -0.0744, 0.1278;
  damping_bis << 0.0358, 0, 0, 0, 0.1183, -0.0124, 0, -0.0041, 0.0308;

  VesselParameters p;
  p.name = "northern_clipper";
  p.mass = mass * normalisation * mass_bis * normalisation;
  p.damping = mass * std::sqrt(gravity / length) * normalisation * damping_bis * normalisation;
  const double weight = mass * gravity;
  const double angle_limit = 170.0 * std::numbers::pi / 180.0;
  const double rate_limit = 2.0 * std::numbers::pi / 30.0;
  p.thrusters = {
      {"azimuth_1", ThrusterKind::kAzimuth, -35.0, 7.0, 0.0, 0.0, weight / 30.0, -angle_limit,
       angle_limit, rate_limit},
      {"azimuth_2", ThrusterKind::kAzimuth, -35.0, -7.0, 0.0, 0.0, weight / 30.0, -angle_limit,
       angle_limit, rate_limit},
      {"tunnel_3", ThrusterKind::kTunnel, 35.0, 0.0, std::numbers::pi / 2.0, -weight / 60.0,
       weight / 60.0, 0.0, 0.0, 0.0},
  };
  p.hull = {{-38.1, -9.0}, {-38.1, 9.0}, {28.0, 9.0}, {38.1, 0.0}, {28.0, -9.0}};
  p.safety_scale = 1.1;
  return p;
}

VesselModel::VesselModel(VesselParameters parameters) : parameters_(std::move(parameters)) {
  const VesselParameters& p = parameters_;
  if (!p.mass.allFinite()) throw_field_error("vessel.mass", "must be finite");
  if (!p.damping.allFinite()) throw_field_error("vessel.damping", "must be finite");
  Eigen::FullPivLU<Eigen::Matrix3d> lu(p.mass);
  if (!lu.isInvertible()) throw_field_error("vessel.mass", "must be invertible");
  inverse_mass_ = lu.inverse();

  const int n = static_cast<int>(p.thrusters.size());
  if (n < 1 || n > kMaxThrusters)
    throw_field_error("vessel.thrusters", "needs 1.." + std::to_string(kMaxThrusters) +
                                              " thrusters, got " + std::to_string(n));
  angle_state_.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    const Thruster& t = p.thrusters[i];
    const std::string field = "vessel.thrusters[" + std::to_string(i) + "]";
    for (double value : {t.position_x, t.position_y, t.fixed_angle, t.min_force, t.max_force,
                         t.min_angle, t.max_angle, t.max_rate})
      if (!std::isfinite(value)) throw_field_error(field, "has a non-finite number");
    if (!(t.min_force < t.max_force))
      throw_field_error(field + ".max_force", "must exceed min_force (" +
                                                  format_number(t.min_force) + "), got " +
                                                  format_number(t.max_force));
    if (t.kind == ThrusterKind::kAzimuth) {
      if (!(t.min_angle < t.max_angle))
        throw_field_error(field + ".max_angle", "must exceed min_angle (" +
                                                    format_number(t.min_angle) + "), got " +
                                                    format_number(t.max_angle));
      if (!(t.max_rate > 0.0))
        throw_field_error(field + ".max_rate", "must be positive, got " + format_number(t.max_rate));
      angle_state_[i] = kFirstAngle + static_cast<int>(azimuth_thrusters_.size());
      azimuth_thrusters_.push_back(i);
    }
  }
  if (p.hull.size() < 3)
    throw_field_error("vessel.hull", "needs at least 3 vertices, got " + std::to_string(p.hull.size()));
  for (const Eigen::Vector2d& v : p.hull)
    if (!v.allFinite()) throw_field_error("vessel.hull", "has a non-finite vertex");
  if (!(p.safety_scale >= 1.0) || !std::isfinite(p.safety_scale))
    throw_field_error("vessel.safety_scale", "must be >= 1, got " + format_number(p.safety_scale));
  for (const Eigen::Vector2d& v : p.hull) safety_boundary_.push_back(p.safety_scale * v);

  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) triples_.emplace_back(i, j, k);
}

}  // namespace dockmpc
