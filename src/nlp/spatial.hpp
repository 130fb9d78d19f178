// One spatial constraint row: face (a, b) of the region and vertex v of the safety boundary,
//   g(x, y, psi) = a . (R(psi) v + [x, y]) - b <= 0,
// with dg/dpsi = a . R'(psi) v and d2g/dpsi2 = -a . R(psi) v;
// and the motion margin m added to it where the transcription asks for continuous-time safety
// (docs/formulation.md, "Safe between the nodes"): with the vertex's velocity in the body frame
// w = [u - r v_y, v + r v_x], a vertex moving at constant body velocity and yaw rate sweeps a
// circular arc of radius |w| / |r|, which leaves the chord between two nodes h apart by at most
// its sagitta (|w| / |r|)(1 - cos(r h / 2)) <= |w| |r| h^2 / 8; so
//   m(u, v, r) = h^2 / 8 sqrt(|w|^2 r^2 + eps^2),
// smooth, never below that bound, eps [m/s^2] rounding the kink at r = 0.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace dockmpc::internal {

template <class Scalar>
Scalar spatial_margin(const Eigen::Vector2d& normal, double offset, const Eigen::Vector2d& vertex,
                      const Scalar& north, const Scalar& east, const Scalar& heading) {
  using std::cos;
  using std::sin;
  const Scalar c = cos(heading), s = sin(heading);
  return normal.x() * (c * vertex.x() - s * vertex.y() + north) +
         normal.y() * (s * vertex.x() + c * vertex.y() + east) - offset;
}

struct SpatialDerivatives {
  double heading;         // dg/dpsi
  double heading_second;  // d2g/dpsi2
};

inline SpatialDerivatives spatial_derivatives(const Eigen::Vector2d& normal, const Eigen::Vector2d& vertex,
                                              double heading) {
  const double c = std::cos(heading), s = std::sin(heading);
  const double rotated_x = c * vertex.x() - s * vertex.y(), rotated_y = s * vertex.x() + c * vertex.y();
  return {normal.x() * -rotated_y + normal.y() * rotated_x, -(normal.x() * rotated_x + normal.y() * rotated_y)};
}

// eps of the motion margin: at rest it adds h^2 / 8 * eps (4 cm at the default grid's widest
// spacing of 3.9 s); its curvature in r at r = 0 is h^2 / 8 |w|^2 / eps.
inline constexpr double kMotionMarginFloor = 0.02;  // [m/s^2]

template <class Scalar>
Scalar motion_margin(double spacing, const Eigen::Vector2d& vertex, const Scalar& surge, const Scalar& sway,
                     const Scalar& yaw_rate) {
  using std::sqrt;
  const Scalar wx = surge - yaw_rate * vertex.y(), wy = sway + yaw_rate * vertex.x();
  const Scalar q = (wx * wx + wy * wy) * yaw_rate * yaw_rate;
  return spacing * spacing / 8.0 * sqrt(q + kMotionMarginFloor * kMotionMarginFloor);
}

// The motion margin's gradient and Hessian in (u, v, r).
struct MotionMarginDerivatives {
  Eigen::Vector3d gradient;
  Eigen::Matrix3d hessian;
};

inline MotionMarginDerivatives motion_margin_derivatives(double spacing, const Eigen::Vector2d& vertex, double surge,
                                                         double sway, double yaw_rate) {
  const Eigen::Vector2d w(surge - yaw_rate * vertex.y(), sway + yaw_rate * vertex.x());
  const Eigen::Vector2d dw_dr(-vertex.y(), vertex.x());
  const double r = yaw_rate, speed2 = w.squaredNorm(), along = w.dot(dw_dr);
  const double q = speed2 * r * r;
  // q = r^2 |w|^2: its gradient and Hessian in (u, v, r).
  const Eigen::Vector3d dq(2.0 * w.x() * r * r, 2.0 * w.y() * r * r, 2.0 * r * speed2 + 2.0 * r * r * along);
  Eigen::Matrix3d d2q;
  d2q << 2.0 * r * r, 0.0, 2.0 * dw_dr.x() * r * r + 4.0 * w.x() * r,  //
      0.0, 2.0 * r * r, 2.0 * dw_dr.y() * r * r + 4.0 * w.y() * r,       //
      0.0, 0.0, 2.0 * speed2 + 8.0 * r * along + 2.0 * r * r * dw_dr.squaredNorm();
  d2q(2, 0) = d2q(0, 2);
  d2q(2, 1) = d2q(1, 2);
  const double scale = spacing * spacing / 8.0, root = std::sqrt(q + kMotionMarginFloor * kMotionMarginFloor);
  // m = scale sqrt(q + eps^2): dm = scale dq / (2 root), d2m = scale (d2q / (2 root) - dq dq' / (4 root^3)).
  return {scale * dq / (2.0 * root), scale * (d2q / (2.0 * root) - dq * dq.transpose() / (4.0 * root * root * root))};
}

}  // namespace dockmpc::internal
