// Analytic first and second derivatives of the vessel's state derivative f(x, u)
// (VesselModel::state_derivative), and the structure of their nonzeros.
//
//   x_dot = c u - s v,  y_dot = s u + c v,  psi_dot = r        (c = cos psi, s = sin psi)
//   nu_dot = M^-1 (sum_i T_i(alpha_i) f_i + R(psi)' b - D nu),  alpha_dot_a = omega_a
//   dT_i/dalpha = [-sin a, cos a, lx cos a + ly sin a],  d2T_i/dalpha2 = -T_i
//   R' b = [c b_N + s b_E, -s b_N + c b_E, b_M],  d(R' b)/dpsi = [-s b_N + c b_E, -c b_N - s b_E, 0],
//   d2(R' b)/dpsi2 = -[c b_N + s b_E, -s b_N + c b_E, 0]
// The second-order term is the contraction lambda . f for one multiplier vector lambda.
// These are the library's own analytic derivatives, for the double model; the tests check them
// against an automatic-differentiation instantiation of VesselModel::state_derivative and
// against finite differences. Header-only (dockmpc::model).
#pragma once

#include "dockmpc/model/local_blocks.hpp"
#include "dockmpc/model/vessel_model.hpp"

namespace dockmpc {

// Derivative of thruster column T_i with respect to its angle.
inline Eigen::Vector3d thrust_column_slope(const Thruster& t, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {-s, c, t.position_x * c + t.position_y * s};
}

struct DynamicsStructure {
  LocalPattern state_jacobian;    // df/dx, including its diagonal
  LocalPattern control_jacobian;  // df/du
  explicit DynamicsStructure(const VesselModel& model) {
    const int nx = model.state_size();
    for (int row = 0; row < nx; ++row) {
      std::vector<bool> used(nx, false);
      used[row] = true;  // the collocation term -C_jj X enters every diagonal
      if (row == kNorth || row == kEast) used[kHeading] = used[kSurge] = used[kSway] = true;
      if (row == kHeading) used[kYawRate] = true;
      if (row >= kSurge && row <= kYawRate) {
        for (int col = kSurge; col < nx; ++col) used[col] = true;
        used[kHeading] = true;  // the disturbance, R(psi)' b (zero without one)
      }
      for (int col = 0; col < nx; ++col)
        if (used[col]) state_jacobian.emplace_back(row, col);
    }
    for (int row = kSurge; row <= kYawRate; ++row)
      for (int i = 0; i < model.thruster_count(); ++i) control_jacobian.emplace_back(row, model.force_control(i));
    for (int a = 0; a < model.azimuth_count(); ++a)
      control_jacobian.emplace_back(kFirstAngle + a, model.rate_control(a));
  }
};

// The body-frame disturbance force R(psi)' b and its first two derivatives in psi.
struct DisturbanceForce {
  Eigen::Vector3d value, slope, curvature;
  DisturbanceForce(const Eigen::Vector3d& bias, double heading) {
    const double c = std::cos(heading), s = std::sin(heading);
    value = {c * bias(0) + s * bias(1), -s * bias(0) + c * bias(1), bias(2)};
    slope = {-s * bias(0) + c * bias(1), -c * bias(0) - s * bias(1), 0.0};
    curvature = {-value(0), -value(1), 0.0};
  }
};

// The derivative of the accelerations nu_dot with respect to the disturbance b, times `scale`:
// scale M^-1 R(psi)' (the rest of f does not depend on b). The scale (the estimator's sub-step)
// enters the product as (scale M^-1) R', the order the estimator's rounding was measured with.
inline Eigen::Matrix3d disturbance_jacobian(const VesselModel& model, double heading, double scale = 1.0) {
  const double c = std::cos(heading), s = std::sin(heading);
  Eigen::Matrix3d rotation_transpose;
  rotation_transpose << c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0;
  return scale * model.inverse_mass() * rotation_transpose;
}

// df/dx and df/du at (x, u) under the disturbance b.
template <class DerivedX, class DerivedU>
void dynamics_jacobian(const VesselModel& model, const Eigen::MatrixBase<DerivedX>& x,
                       const Eigen::MatrixBase<DerivedU>& u, const Eigen::Vector3d& bias, StateMatrix& dfdx,
                       StateByControl& dfdu) {
  const int nx = model.state_size(), nu = model.control_size();
  dfdx.setZero(nx, nx);
  dfdu.setZero(nx, nu);
  const double c = std::cos(x(kHeading)), s = std::sin(x(kHeading));
  dfdx(kNorth, kHeading) = -s * x(kSurge) - c * x(kSway);
  dfdx(kNorth, kSurge) = c;
  dfdx(kNorth, kSway) = -s;
  dfdx(kEast, kHeading) = c * x(kSurge) - s * x(kSway);
  dfdx(kEast, kSurge) = s;
  dfdx(kEast, kSway) = c;
  dfdx(kHeading, kYawRate) = 1.0;
  const Eigen::Matrix3d& inverse_mass = model.inverse_mass();
  dfdx.block<3, 3>(kSurge, kSurge) = -inverse_mass * model.damping();
  dfdx.block<3, 1>(kSurge, kHeading) = inverse_mass * DisturbanceForce(bias, x(kHeading)).slope;
  for (int i = 0; i < model.thruster_count(); ++i) {
    const double angle = model.thruster_angle(x, i);
    dfdu.block<3, 1>(kSurge, model.force_control(i)) = inverse_mass * model.thrust_column(i, angle);
    if (model.angle_state(i) >= 0)
      dfdx.block<3, 1>(kSurge, model.angle_state(i)) =
          inverse_mass * thrust_column_slope(model.parameters().thrusters[i], angle) * u(model.force_control(i));
  }
  for (int a = 0; a < model.azimuth_count(); ++a) dfdu(kFirstAngle + a, model.rate_control(a)) = 1.0;
}

// Adds weight * d2(lambda . f) to the state-state block (lower triangle suffices; the full
// symmetric block is written) and to the control-state block; the control-control block is zero.
template <class DerivedX, class DerivedU, class DerivedL>
void add_dynamics_hessian(const VesselModel& model, const Eigen::MatrixBase<DerivedX>& x,
                          const Eigen::MatrixBase<DerivedU>& u, const Eigen::Vector3d& bias,
                          const Eigen::MatrixBase<DerivedL>& lambda, double weight, StateMatrix& hxx,
                          ControlByState& hux) {
  const double c = std::cos(x(kHeading)), s = std::sin(x(kHeading));
  const double ln = weight * lambda(kNorth), le = weight * lambda(kEast);
  hxx(kHeading, kHeading) += ln * (-c * x(kSurge) + s * x(kSway)) + le * (-s * x(kSurge) - c * x(kSway));
  const double heading_surge = -ln * s + le * c, heading_sway = -ln * c - le * s;
  hxx(kSurge, kHeading) += heading_surge;
  hxx(kHeading, kSurge) += heading_surge;
  hxx(kSway, kHeading) += heading_sway;
  hxx(kHeading, kSway) += heading_sway;
  const Eigen::Vector3d mu = weight * model.inverse_mass().transpose() * lambda.template segment<3>(kSurge);
  hxx(kHeading, kHeading) += mu.dot(DisturbanceForce(bias, x(kHeading)).curvature);
  for (int i = 0; i < model.thruster_count(); ++i) {
    const int angle_state = model.angle_state(i);
    if (angle_state < 0) continue;
    const double angle = x(angle_state);
    const double force = u(model.force_control(i));
    hxx(angle_state, angle_state) -= force * mu.dot(model.thrust_column(i, angle));
    hux(model.force_control(i), angle_state) +=
        mu.dot(thrust_column_slope(model.parameters().thrusters[i], angle));
  }
}

}  // namespace dockmpc
