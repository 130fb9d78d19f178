// One spatial constraint row: face (a, b) of the region and vertex v of the safety boundary,
//   g(x, y, psi) = a . (R(psi) v + [x, y]) - b <= 0,
// with dg/dpsi = a . R'(psi) v and d2g/dpsi2 = -a . R(psi) v;
// and the motion margin m added to it where the transcription asks for continuous-time safety
// (docs/formulation.md, "Safe between the nodes"): with the vertex's velocity in the body frame
// w = [u - r v_y, v + r v_x], a vertex moving at constant body velocity and yaw rate sweeps a
// circular arc of radius |w| / |r|, which leaves the chord between two nodes h apart by at most
// its sagitta (|w| / |r|)(1 - cos(r h / 2)) <= |w| |r| h^2 / 8; so
//   m(u, v, r) = h^2 / 8 sqrt(|w|^2 r^2 + eps^2),
// smooth, never below that bound, eps [m/s^2] rounding the kink at r = 0;
// and the braking distance B added to it where the transcription keeps a fault envelope
// (docs/formulation.md, "A speed envelope that survives a lost thruster"): with the vessel's
// speed towards the face w = a . R(psi) [u, v], the vessel left after any single thruster
// failure needs t_r w + w^2 / (2 a_b) to stop that motion (reaction time t_r, deceleration a_b);
// with q = (w + sqrt(w^2 + eps^2)) / 2, a smooth max(w, 0) never below it,
//   B(psi, u, v) = t_r q + q^2 / (2 a_b).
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

// eps of the braking distance [m/s]: at rest B = t_r eps / 2 (14 cm with t_r = 14 s); its
// curvature at w = 0 is t_r / (2 eps) + 1 / (4 a_b).
inline constexpr double kBrakingSpeedFloor = 0.02;

struct BrakingEnvelope {
  double reaction_time = 0.0;  // t_r [s]
  double deceleration = 0.0;   // a_b [m/s^2]; 0: no envelope
  bool enabled() const { return deceleration > 0.0; }
};

template <class Scalar>
Scalar braking_distance(const BrakingEnvelope& envelope, const Eigen::Vector2d& normal, const Scalar& heading,
                        const Scalar& surge, const Scalar& sway) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const Scalar c = cos(heading), s = sin(heading);
  const Scalar towards = normal.x() * (c * surge - s * sway) + normal.y() * (s * surge + c * sway);
  const Scalar q = 0.5 * (towards + sqrt(towards * towards + kBrakingSpeedFloor * kBrakingSpeedFloor));
  return envelope.reaction_time * q + q * q / (2.0 * envelope.deceleration);
}

// The braking distance's gradient and Hessian in (psi, u, v).
struct BrakingDerivatives {
  Eigen::Vector3d gradient;
  Eigen::Matrix3d hessian;
};

inline BrakingDerivatives braking_derivatives(const BrakingEnvelope& envelope, const Eigen::Vector2d& normal,
                                              double heading, double surge, double sway) {
  const double c = std::cos(heading), s = std::sin(heading);
  // w = a . R(psi) nu: its gradient in (psi, u, v); d2w/dpsi2 = -w, d2w/dpsi du = dw/dv,
  // d2w/dpsi dv = -dw/du, the rest zero.
  const double du = normal.x() * c + normal.y() * s, dv = -normal.x() * s + normal.y() * c;
  const double w = du * surge + dv * sway;
  const Eigen::Vector3d dw(normal.x() * (-s * surge - c * sway) + normal.y() * (c * surge - s * sway), du, dv);
  Eigen::Matrix3d d2w;
  d2w << -w, dv, -du,  //
      dv, 0.0, 0.0,     //
      -du, 0.0, 0.0;
  const double root = std::sqrt(w * w + kBrakingSpeedFloor * kBrakingSpeedFloor);
  const double q = 0.5 * (w + root), dq = 0.5 * (1.0 + w / root);
  const double d2q = 0.5 * kBrakingSpeedFloor * kBrakingSpeedFloor / (root * root * root);
  const double a = envelope.deceleration, slope = envelope.reaction_time + q / a;
  // B(q(w)): dB/dw = (t_r + q / a) q', d2B/dw2 = q'^2 / a + (t_r + q / a) q''.
  const double first = slope * dq, second = dq * dq / a + slope * d2q;
  return {first * dw, second * dw * dw.transpose() + first * d2w};
}

}  // namespace dockmpc::internal
