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
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <utility>

#include "dockmpc/model/collocation.hpp"

namespace dockmpc::internal {

// A heading's cosine and sine, computed once per node: every row of the node (each vertex
// against each face, and the braking distance towards each face) reads the same rotation.
template <class Scalar>
struct Rotation {
  Scalar cosine, sine;
};

template <class Scalar>
Rotation<Scalar> rotation_of(const Scalar& heading) {
  using std::cos;
  using std::sin;
  return {cos(heading), sin(heading)};
}

template <class Scalar>
Scalar spatial_margin(const Eigen::Vector2d& normal, double offset, const Eigen::Vector2d& vertex,
                      const Scalar& north, const Scalar& east, const Rotation<Scalar>& rotation) {
  const Scalar &c = rotation.cosine, &s = rotation.sine;
  return normal.x() * (c * vertex.x() - s * vertex.y() + north) +
         normal.y() * (s * vertex.x() + c * vertex.y() + east) - offset;
}
template <class Scalar>
Scalar spatial_margin(const Eigen::Vector2d& normal, double offset, const Eigen::Vector2d& vertex,
                      const Scalar& north, const Scalar& east, const Scalar& heading) {
  return spatial_margin(normal, offset, vertex, north, east, rotation_of(heading));
}

struct SpatialDerivatives {
  double heading;         // dg/dpsi
  double heading_second;  // d2g/dpsi2
};

// dg/dpsi = a . R'(psi) v and d2g/dpsi2 = -a . R(psi) v from psi's cosine and sine.
template <class Scalar>
std::pair<Scalar, Scalar> heading_terms(const Eigen::Vector2d& normal, const Eigen::Vector2d& vertex, const Scalar& c,
                                        const Scalar& s) {
  const Scalar rotated_x = c * vertex.x() - s * vertex.y(), rotated_y = s * vertex.x() + c * vertex.y();
  return {normal.x() * -rotated_y + normal.y() * rotated_x, -(normal.x() * rotated_x + normal.y() * rotated_y)};
}

inline SpatialDerivatives spatial_derivatives(const Eigen::Vector2d& normal, const Eigen::Vector2d& vertex,
                                              const Rotation<double>& rotation) {
  const auto [first, second] = heading_terms(normal, vertex, rotation.cosine, rotation.sine);
  return {first, second};
}
inline SpatialDerivatives spatial_derivatives(const Eigen::Vector2d& normal, const Eigen::Vector2d& vertex,
                                              double heading) {
  return spatial_derivatives(normal, vertex, rotation_of(heading));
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

// q = r^2 |w|^2 and its gradient in (u, v, r), what the margin's gradient and Hessian share.
struct MotionMarginTerms {
  Eigen::Vector2d w, dw_dr;
  double speed2, along, scale, root;
  Eigen::Vector3d dq;
};

inline MotionMarginTerms motion_margin_terms(double spacing, const Eigen::Vector2d& vertex, double surge, double sway,
                                             double yaw_rate) {
  MotionMarginTerms t;
  t.w = Eigen::Vector2d(surge - yaw_rate * vertex.y(), sway + yaw_rate * vertex.x());
  t.dw_dr = Eigen::Vector2d(-vertex.y(), vertex.x());
  const double r = yaw_rate;
  t.speed2 = t.w.squaredNorm();
  t.along = t.w.dot(t.dw_dr);
  const double q = t.speed2 * r * r;
  t.dq = Eigen::Vector3d(2.0 * t.w.x() * r * r, 2.0 * t.w.y() * r * r, 2.0 * r * t.speed2 + 2.0 * r * r * t.along);
  t.scale = spacing * spacing / 8.0;
  t.root = std::sqrt(q + kMotionMarginFloor * kMotionMarginFloor);
  return t;
}

// m = scale sqrt(q + eps^2): dm = scale dq / (2 root). The Jacobian needs only this.
inline Eigen::Vector3d motion_margin_gradient(const MotionMarginTerms& t) { return t.scale * t.dq / (2.0 * t.root); }
inline Eigen::Vector3d motion_margin_gradient(double spacing, const Eigen::Vector2d& vertex, double surge, double sway,
                                              double yaw_rate) {
  return motion_margin_gradient(motion_margin_terms(spacing, vertex, surge, sway, yaw_rate));
}

inline MotionMarginDerivatives motion_margin_derivatives(double spacing, const Eigen::Vector2d& vertex, double surge,
                                                         double sway, double yaw_rate) {
  const MotionMarginTerms t = motion_margin_terms(spacing, vertex, surge, sway, yaw_rate);
  const double r = yaw_rate;
  Eigen::Matrix3d d2q;
  d2q << 2.0 * r * r, 0.0, 2.0 * t.dw_dr.x() * r * r + 4.0 * t.w.x() * r,  //
      0.0, 2.0 * r * r, 2.0 * t.dw_dr.y() * r * r + 4.0 * t.w.y() * r,       //
      0.0, 0.0, 2.0 * t.speed2 + 8.0 * r * t.along + 2.0 * r * r * t.dw_dr.squaredNorm();
  d2q(2, 0) = d2q(0, 2);
  d2q(2, 1) = d2q(1, 2);
  // d2m = scale (d2q / (2 root) - dq dq' / (4 root^3)).
  const double root = t.root;
  return {motion_margin_gradient(t), t.scale * (d2q / (2.0 * root) - t.dq * t.dq.transpose() / (4.0 * root * root * root))};
}

// smooth max(x, 0) = (x + sqrt(x^2 + eps^2)) / 2: never below max(x, 0), at most eps / 2 above
// it, twice differentiable. The envelope's speed towards a face and its room, and the path
// margin's slope term, are each one with their own eps.
template <class Scalar>
Scalar smooth_positive(const Scalar& x, double eps) {
  using std::sqrt;
  return 0.5 * (x + sqrt(x * x + eps * eps));
}
struct SmoothPositive {
  double value, first, second;  // h(x), h'(x) = (1 + x / S) / 2, h''(x) = eps^2 / (2 S^3), S = sqrt(x^2 + eps^2)
};
inline SmoothPositive smooth_positive_derivatives(double x, double eps) {
  const double root = std::sqrt(x * x + eps * eps);
  return {0.5 * (x + root), 0.5 * (1.0 + x / root), 0.5 * eps * eps / (root * root * root)};
}

// eps of the braking distance [m/s]: at rest B = t_r eps / 2 (14 cm with t_r = 14 s); its
// curvature at w = 0 is t_r / (2 eps) + 1 / (4 a_b).
inline constexpr double kBrakingSpeedFloor = 0.02;

// eps of the smooth max(B - room, 0) [m]: it adds at most eps / 2 to the stopping distance, and
// about eps^2 / (4 room) at rest.
inline constexpr double kBrakingRoomFloor = 0.05;

struct BrakingEnvelope {
  double reaction_time = 0.0;  // t_r [s]
  double deceleration = 0.0;   // a_b [m/s^2]; 0: no envelope
  // The spatial back-off [m] (Transcription::spatial_backoff), which the stop after a failure
  // may use: the rows add B~ = smooth max(B - room, 0) >= max(B - room, 0), so that
  // a . p - b + m + B~ <= -room keeps both a . p - b + m <= -room (the plan's back-off) and
  // a . p - b + m + B <= 0 (after the failure S_b stops inside its region). 0: B~ = B.
  double room = 0.0;
  bool enabled() const { return deceleration > 0.0; }
};

template <class Scalar>
Scalar braking_distance(const BrakingEnvelope& envelope, const Eigen::Vector2d& normal, const Rotation<Scalar>& rotation,
                        const Scalar& surge, const Scalar& sway) {
  using std::sqrt;
  const Scalar &c = rotation.cosine, &s = rotation.sine;
  const Scalar towards = normal.x() * (c * surge - s * sway) + normal.y() * (s * surge + c * sway);
  const Scalar q = smooth_positive(towards, kBrakingSpeedFloor);
  const Scalar stop = envelope.reaction_time * q + q * q / (2.0 * envelope.deceleration);
  if (envelope.room == 0.0) return stop;
  return smooth_positive(Scalar(stop - envelope.room), kBrakingRoomFloor);
}
template <class Scalar>
Scalar braking_distance(const BrakingEnvelope& envelope, const Eigen::Vector2d& normal, const Scalar& heading,
                        const Scalar& surge, const Scalar& sway) {
  return braking_distance(envelope, normal, rotation_of(heading), surge, sway);
}

// The braking distance's gradient and Hessian in (psi, u, v).
struct BrakingDerivatives {
  Eigen::Vector3d gradient;
  Eigen::Matrix3d hessian;
};

// What the gradient and the Hessian share: w = a . R(psi) nu, its gradient in (psi, u, v) and
// dB/dw, with q = smooth max(w, 0).
struct BrakingTerms {
  double du, dv, w;  // dw/du, dw/dv, w
  Eigen::Vector3d dw;
  SmoothPositive q;
  double slope, first;  // t_r + q / a_b; dB/dw = slope q'
};

inline BrakingTerms braking_terms(const BrakingEnvelope& envelope, const Eigen::Vector2d& normal,
                                  const Rotation<double>& rotation, double surge, double sway) {
  const double c = rotation.cosine, s = rotation.sine;
  BrakingTerms t;
  t.du = normal.x() * c + normal.y() * s;
  t.dv = -normal.x() * s + normal.y() * c;
  t.w = t.du * surge + t.dv * sway;
  t.dw = Eigen::Vector3d(normal.x() * (-s * surge - c * sway) + normal.y() * (c * surge - s * sway), t.du, t.dv);
  t.q = smooth_positive_derivatives(t.w, kBrakingSpeedFloor);
  t.slope = envelope.reaction_time + t.q.value / envelope.deceleration;
  t.first = t.slope * t.q.first;
  return t;
}

// B~ = h(B - room)'s h' and h'' (with room > 0).
inline SmoothPositive braking_room_terms(const BrakingEnvelope& envelope, const BrakingTerms& t) {
  const double beyond = envelope.reaction_time * t.q.value + t.q.value * t.q.value / (2.0 * envelope.deceleration) - envelope.room;
  return smooth_positive_derivatives(beyond, kBrakingRoomFloor);
}

// The gradient alone (what the Jacobian needs).
inline Eigen::Vector3d braking_gradient(const BrakingEnvelope& envelope, const Eigen::Vector2d& normal,
                                        const Rotation<double>& rotation, double surge, double sway) {
  const BrakingTerms t = braking_terms(envelope, normal, rotation, surge, sway);
  const Eigen::Vector3d stop = t.first * t.dw;
  if (envelope.room == 0.0) return stop;
  return braking_room_terms(envelope, t).first * stop;
}

inline BrakingDerivatives braking_derivatives(const BrakingEnvelope& envelope, const Eigen::Vector2d& normal,
                                              const Rotation<double>& rotation, double surge, double sway) {
  const BrakingTerms t = braking_terms(envelope, normal, rotation, surge, sway);
  // d2w/dpsi2 = -w, d2w/dpsi du = dw/dv, d2w/dpsi dv = -dw/du, the rest zero.
  Eigen::Matrix3d d2w;
  d2w << -t.w, t.dv, -t.du,  //
      t.dv, 0.0, 0.0,         //
      -t.du, 0.0, 0.0;
  // B(q(w)): dB/dw = (t_r + q / a) q', d2B/dw2 = q'^2 / a + (t_r + q / a) q''.
  const double second = t.q.first * t.q.first / envelope.deceleration + t.slope * t.q.second;
  BrakingDerivatives stop{t.first * t.dw, second * t.dw * t.dw.transpose() + t.first * d2w};
  if (envelope.room == 0.0) return stop;
  // B~ = h(B - room): h' grad B, h'' grad B grad B' + h' hess B.
  const SmoothPositive h = braking_room_terms(envelope, t);
  return {h.first * stop.gradient, h.second * stop.gradient * stop.gradient.transpose() + h.first * stop.hessian};
}
inline BrakingDerivatives braking_derivatives(const BrakingEnvelope& envelope, const Eigen::Vector2d& normal,
                                              double heading, double surge, double sway) {
  return braking_derivatives(envelope, normal, rotation_of(heading), surge, sway);
}

// The path margin (docs/formulation.md, "Safe on the whole path"): a bound that holds on the plan's
// collocation polynomials themselves, not only for motion at constant velocities. Over interval
// k (length h) the state polynomial through its nodes X(k,0..d) gives every S_b vertex v (at
// radius l_v from the body origin) and face (a, b) the row function g(t) = a . (p(t) + R(psi(t)) v) - b
// with |g''| <= |p''| + l_v (psi'^2 + |psi''|) everywhere on the interval. Each of p'', psi'
// and psi'' is a polynomial whose Bernstein coefficients over [0, 1] are linear in the nodes'
// poses, and a polynomial lies within the hull of its Bernstein coefficients; so
//   M_v = A + l_v (Q + S),  A = sqrt(sum_i |c''_i(p)|^2 + eps_A^2),  S = sqrt(sum_i c''_i(psi)^2 + eps_S^2),
//   Q = sqrt(sum_i c'_i(psi)^4 + eps_Q^2)
// (c' and c'' the coefficients of the first and second time derivatives) bounds |g''| on the
// whole interval. Between two collocation points a gap dt apart, g exceeds the chord of its ends
// by at most M dt^2 / 8; from the first collocation point back to the interval start, and from
// the last one on to its end, g(t) <= g(tau_j) + max(0, +-g'(tau_j)) dt + M dt^2 / 2. The row at
// collocation point j therefore holds g(tau_j) + m_j <= -backoff with
//   m_j = curvature_j h^2 M_v + h (first_j q(-g'_j) + last_j q(g'_j)),
// curvature_j the largest of its gaps' dt^2 / 8 (between points) and dt^2 / 2 (to an interval
// end), first_j / last_j the gap to the interval's start / end for j = 1 / d (else 0), q a smooth
// max(w, 0) never below it, and g'_j = a . p'(tau_j) + psi'(tau_j) a . R'(psi_j) v the polynomial's
// own slope there. Every collocation point's rows keeping that, the vertex stays inside on the
// whole polynomial path (both ends of each chord inside a convex region keep the chord inside).
class PathMarginScheme {
 public:
  explicit PathMarginScheme(const CollocationScheme& scheme) : degree_(scheme.degree()) {
    const int d = degree_;
    derivative_.setZero(d + 1, d + 1);
    for (int r = 0; r <= d; ++r)
      for (int j = 0; j <= d; ++j) derivative_(r, j) = scheme.derivative(r, j);
    // p'(tau) has degree d - 1 and p''(tau) degree d - 2: each is the interpolant of its values at
    // the d + 1 nodes, D' p and D' D' p; its Bernstein coefficients come from its values at n + 1
    // equispaced points through the inverse Bernstein matrix.
    first_ = bernstein(scheme, d - 1, derivative_.transpose());
    if (d >= 2) second_ = bernstein(scheme, d - 2, derivative_.transpose() * derivative_.transpose());
    curvature_.setZero(d + 1);
    first_gap_.setZero(d + 1);
    last_gap_.setZero(d + 1);
    for (int j = 1; j <= d; ++j) {
      const double before = scheme.point(j) - (j == 1 ? 0.0 : scheme.point(j - 1));
      const double after = (j == d ? 1.0 : scheme.point(j + 1)) - scheme.point(j);
      const double left = j == 1 ? before * before / 2.0 : before * before / 8.0;
      const double right = j == d ? after * after / 2.0 : after * after / 8.0;
      curvature_(j) = std::max(left, right);
      if (j == 1) first_gap_(j) = before;
      if (j == d) last_gap_(j) = after;
    }
  }
  int degree() const { return degree_; }
  // Rows: the Bernstein coefficients of p'(tau) (d of them) and p''(tau) (d - 1) in the node
  // values p_0..p_d, in units of tau (divide by h and h^2 for time).
  const Eigen::MatrixXd& first() const { return first_; }
  const Eigen::MatrixXd& second() const { return second_; }
  // p'(tau_j) = sum_r slope(r, j) p_r.
  double slope(int r, int j) const { return derivative_(r, j); }
  double curvature(int j) const { return curvature_(j); }  // in units of tau^2
  double first_gap(int j) const { return first_gap_(j); }  // in units of tau
  double last_gap(int j) const { return last_gap_(j); }

 private:
  static Eigen::MatrixXd bernstein(const CollocationScheme& scheme, int n, const Eigen::MatrixXd& node_values) {
    const int d = scheme.degree();
    if (n < 0) return Eigen::MatrixXd::Zero(0, d + 1);
    Eigen::MatrixXd basis(n + 1, n + 1), values(n + 1, d + 1);
    for (int i = 0; i <= n; ++i) {
      const double t = n == 0 ? 0.5 : static_cast<double>(i) / n;
      double binomial = 1.0;
      for (int m = 0; m <= n; ++m) {
        basis(i, m) = binomial * std::pow(t, m) * std::pow(1.0 - t, n - m);
        binomial = binomial * (n - m) / (m + 1);
      }
      // The derivative's value at t: interpolated from its values at the nodes (degree <= d).
      for (int r = 0; r <= d; ++r) {
        double value = 0.0;
        for (int j = 0; j <= d; ++j) value += scheme.basis(j, t) * node_values(j, r);
        values(i, r) = value;
      }
    }
    return basis.partialPivLu().solve(values);
  }

  int degree_;
  Eigen::MatrixXd derivative_, first_, second_;
  Eigen::VectorXd curvature_, first_gap_, last_gap_;
};

// The smoothing floors of the path margin's bound: at rest it adds curvature_j h^2 (eps_A + l_v
// (eps_Q + eps_S)) plus h gap eps_q / 2 (about 4 cm for Northern Clipper's S_b on the default grid).
inline constexpr double kPathAccelerationFloor = 0.01;  // eps_A [m/s^2]
inline constexpr double kPathTurnFloor = 2e-4;          // eps_S [rad/s^2]
inline constexpr double kPathRateFloor = 1e-4;          // eps_Q [rad^2/s^2]
inline constexpr double kPathSlopeFloor = 0.02;         // eps_q [m/s] of q

// The interval's poses as one local vector: node r's [x, y, psi] at 3 r .. 3 r + 2.
inline int pose_slot(int node, int component) { return 3 * node + component; }

// M's parts A, Q + S of interval poses `pose` (3 (d + 1) values) over an interval of length h.
template <class Scalar>
void path_curvature(const PathMarginScheme& scheme, double h, const Scalar* pose, Scalar& translation, Scalar& rotation) {
  using std::sqrt;
  const int d = scheme.degree();
  // Every sum starts from a term in the poses (times 0), so that an automatic-differentiation
  // scalar carries derivatives even where a sum has no other terms (degree 1 has no p'').
  const Scalar zero = 0.0 * pose[0];
  Scalar acceleration2 = zero + kPathAccelerationFloor * kPathAccelerationFloor,
         turn2 = zero + kPathTurnFloor * kPathTurnFloor, rate4 = zero + kPathRateFloor * kPathRateFloor;
  for (int i = 0; i < scheme.second().rows(); ++i) {
    Scalar ax(0.0), ay(0.0), apsi(0.0);
    for (int r = 0; r <= d; ++r) {
      const double c = scheme.second()(i, r) / (h * h);
      ax += c * pose[pose_slot(r, 0)];
      ay += c * pose[pose_slot(r, 1)];
      apsi += c * pose[pose_slot(r, 2)];
    }
    acceleration2 += ax * ax + ay * ay;
    turn2 += apsi * apsi;
  }
  for (int i = 0; i < scheme.first().rows(); ++i) {
    Scalar rate(0.0);
    for (int r = 0; r <= d; ++r) rate += scheme.first()(i, r) / h * pose[pose_slot(r, 2)];
    rate4 += rate * rate * rate * rate;
  }
  translation = sqrt(acceleration2);
  rotation = sqrt(rate4) + sqrt(turn2);
}

// The polynomial's motion at collocation point j: p'(tau_j) and psi'(tau_j) per second, and
// psi_j's cosine and sine; what every row of that point needs for its slope g'_j.
template <class Scalar>
struct PathPoint {
  int point;
  Scalar north_rate, east_rate, turn_rate, cosine, sine;
};

// `rotation`: psi_j's, when the caller has it already (its node's rows read the same one).
template <class Scalar>
PathPoint<Scalar> path_point(const PathMarginScheme& scheme, double h, int j, const Scalar* pose,
                             const Rotation<Scalar>& rotation) {
  const Scalar zero = 0.0 * pose[0];  // see path_curvature
  PathPoint<Scalar> p{j, zero, zero, zero, rotation.cosine, rotation.sine};
  for (int r = 0; r <= scheme.degree(); ++r) {
    const double c = scheme.slope(r, j) / h;
    p.north_rate += c * pose[pose_slot(r, 0)];
    p.east_rate += c * pose[pose_slot(r, 1)];
    p.turn_rate += c * pose[pose_slot(r, 2)];
  }
  return p;
}
template <class Scalar>
PathPoint<Scalar> path_point(const PathMarginScheme& scheme, double h, int j, const Scalar* pose) {
  return path_point(scheme, h, j, pose, rotation_of(pose[pose_slot(j, 2)]));
}

// g'_j = a . p'(tau_j) + psi'(tau_j) a . R'(psi_j) v, the polynomial's slope of row (normal, vertex).
template <class Scalar>
Scalar path_slope(const PathPoint<Scalar>& p, const Eigen::Vector2d& normal, const Eigen::Vector2d& vertex) {
  return normal.x() * p.north_rate + normal.y() * p.east_rate + p.turn_rate * heading_terms(normal, vertex, p.cosine, p.sine).first;
}

// m_j of row (normal, vertex) at collocation point p.point, from M's parts.
template <class Scalar>
Scalar path_margin(const PathMarginScheme& scheme, double h, const PathPoint<Scalar>& p, const Eigen::Vector2d& normal,
                   const Eigen::Vector2d& vertex, const Scalar& translation, const Scalar& rotation) {
  const int j = p.point;
  Scalar margin = scheme.curvature(j) * h * h * (translation + vertex.norm() * rotation);
  if (scheme.first_gap(j) > 0.0 || scheme.last_gap(j) > 0.0) {
    const Scalar slope = path_slope(p, normal, vertex);
    if (scheme.first_gap(j) > 0.0) margin += h * scheme.first_gap(j) * smooth_positive(Scalar(-slope), kPathSlopeFloor);
    if (scheme.last_gap(j) > 0.0) margin += h * scheme.last_gap(j) * smooth_positive(slope, kPathSlopeFloor);
  }
  return margin;
}

// Local vectors and matrices over an interval's poses (3 (d + 1) <= 30 entries): no heap.
inline constexpr int kMaxPoseVariables = 3 * (kMaxCollocationDegree + 1);
using PoseVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxPoseVariables, 1>;
using PoseMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxPoseVariables, kMaxPoseVariables>;

// The derivatives of M's parts A and Q + S in the interval's poses.
struct PathCurvatureDerivatives {
  PoseVector translation_gradient, rotation_gradient;
  PoseMatrix translation_hessian, rotation_hessian;
};

// With `hessians` false only the gradients are written (what the Jacobian needs). Every
// coefficient row is nonzero in one pose component only, so the Gram and outer-product terms are
// formed on those components' slots alone: each entry receives the same products in the same
// order as the dense forms would (the rest are zero), so the values are the dense forms' to the bit.
inline void path_curvature_derivatives(const PathMarginScheme& scheme, double h, const double* pose,
                                       PathCurvatureDerivatives& out, bool hessians = true) {
  const int d = scheme.degree(), n = 3 * (d + 1);
  out.translation_gradient.setZero(n);
  out.rotation_gradient.setZero(n);
  if (hessians) {
    out.translation_hessian.setZero(n, n);
    out.rotation_hessian.setZero(n, n);
  }
  // Each Bernstein coefficient c_i = row_i . z (row_i sparse: one component of every node).
  auto coefficient_row = [&](const Eigen::MatrixXd& coefficients, int i, int component, double scale) {
    PoseVector row = PoseVector::Zero(n);
    for (int r = 0; r <= d; ++r) row(pose_slot(r, component)) = coefficients(i, r) * scale;
    return row;
  };
  const Eigen::Map<const Eigen::VectorXd> z(pose, n);
  // A and S: sqrt(sum_i c_i^2 + eps^2) has gradient sum c_i row_i / root and Hessian
  // sum row_i row_i' / root - g g' / root with g its gradient.
  const int second = static_cast<int>(scheme.second().rows());
  auto add_root_of_squares = [&](std::initializer_list<int> components, double floor, PoseVector& gradient, PoseMatrix& hessian) {
    double squares = floor * floor;
    PoseVector sum = PoseVector::Zero(n);
    PoseMatrix gram;
    if (hessians) gram.setZero(n, n);
    for (int i = 0; i < second; ++i)
      for (int component : components) {
        const PoseVector row = coefficient_row(scheme.second(), i, component, 1.0 / (h * h));
        const double c = row.dot(z);
        squares += c * c;
        sum += c * row;
        if (!hessians) continue;
        for (int b = 0; b <= d; ++b) {
          const int column = pose_slot(b, component);
          for (int a = 0; a <= d; ++a) gram(pose_slot(a, component), column) += row(column) * row(pose_slot(a, component));
        }
      }
    const double root = std::sqrt(squares);
    gradient += sum / root;
    if (!hessians) return;
    const double cube = root * root * root;
    for (int column_component : components)
      for (int row_component : components)
        for (int b = 0; b <= d; ++b)
          for (int a = 0; a <= d; ++a) {
            const int row = pose_slot(a, row_component), column = pose_slot(b, column_component);
            hessian(row, column) += gram(row, column) / root - sum(row) * sum(column) / cube;
          }
  };
  add_root_of_squares({0, 1}, kPathAccelerationFloor, out.translation_gradient, out.translation_hessian);
  add_root_of_squares({2}, kPathTurnFloor, out.rotation_gradient, out.rotation_hessian);
  // Q = sqrt(sum beta^4 + eps^2): dQ/dbeta_i = 2 beta_i^3 / Q, d2Q = diag(6 beta^2) / Q - (2 beta^3)(2 beta^3)' / Q^3.
  const int first = static_cast<int>(scheme.first().rows());
  std::array<PoseVector, kMaxCollocationDegree> rate_rows;
  std::array<double, kMaxCollocationDegree> beta;
  double fourth = kPathRateFloor * kPathRateFloor;
  for (int i = 0; i < first; ++i) {
    rate_rows[i] = coefficient_row(scheme.first(), i, 2, 1.0 / h);
    beta[i] = rate_rows[i].dot(z);
    fourth += beta[i] * beta[i] * beta[i] * beta[i];
  }
  const double q = std::sqrt(fourth);
  PoseVector cube = PoseVector::Zero(n);
  for (int i = 0; i < first; ++i) {
    cube += 2.0 * beta[i] * beta[i] * beta[i] * rate_rows[i];
    if (!hessians) continue;
    const double weight = 6.0 * beta[i] * beta[i] / q;
    for (int b = 0; b <= d; ++b)
      for (int a = 0; a <= d; ++a) {
        const int row = pose_slot(a, 2), column = pose_slot(b, 2);
        out.rotation_hessian(row, column) += rate_rows[i](column) * (weight * rate_rows[i](row));
      }
  }
  out.rotation_gradient += cube / q;
  if (!hessians) return;
  const double q3 = q * q * q;
  for (int b = 0; b <= d; ++b)
    for (int a = 0; a <= d; ++a) {
      const int row = pose_slot(a, 2), column = pose_slot(b, 2);
      out.rotation_hessian(row, column) -= cube(row) * cube(column) / q3;
    }
}

// The slope term's derivatives: h (first q(-g') + last q(g')) at collocation point p.point, added
// (times `weight`) into the gradient and the lower triangle of the Hessian (its upper triangle is
// left as it is) over the interval's poses, each where given.
inline void add_path_slope_derivatives(const PathMarginScheme& scheme, double h, const PathPoint<double>& p,
                                       const Eigen::Vector2d& normal, const Eigen::Vector2d& vertex, double weight,
                                       PoseVector* gradient, PoseMatrix* hessian) {
  const int j = p.point;
  if (!(scheme.first_gap(j) > 0.0 || scheme.last_gap(j) > 0.0)) return;
  const int d = scheme.degree(), n = 3 * (d + 1);
  const int heading = pose_slot(j, 2);
  // a . R'(psi_j) v and its derivative in psi_j, -a . R(psi_j) v.
  const auto [turning, turning_slope] = heading_terms(normal, vertex, p.cosine, p.sine);
  const double slope = normal.x() * p.north_rate + normal.y() * p.east_rate + p.turn_rate * turning;
  PoseVector slope_gradient(n);
  for (int r = 0; r <= d; ++r) {
    const double c = scheme.slope(r, j) / h;
    slope_gradient(pose_slot(r, 0)) = normal.x() * c;
    slope_gradient(pose_slot(r, 1)) = normal.y() * c;
    slope_gradient(pose_slot(r, 2)) = turning * c;
  }
  slope_gradient(heading) += p.turn_rate * turning_slope;
  for (int side = 0; side < 2; ++side) {
    const double gap = side == 0 ? scheme.first_gap(j) : scheme.last_gap(j);
    if (!(gap > 0.0)) continue;
    const double sign = side == 0 ? -1.0 : 1.0, w = sign * slope;
    const SmoothPositive q = smooth_positive_derivatives(w, kPathSlopeFloor);
    const double dq = q.first, d2q = q.second;
    const double scale = weight * h * gap;
    if (gradient) *gradient += (scale * dq * sign) * slope_gradient;
    if (!hessian) continue;
    // q'' g'_z g'_z' + q' sign g'_zz, with g'_zz = turning_slope (c e_psi' + e_psi c') - turn_rate turning e_psi e_psi'
    // (c: d psi'(tau_j)/d psi_r in the heading slots).
    // The lower triangle's rank-one update column by column, as Eigen's rankUpdate forms it
    // (without its call and its dynamic-size set-up for a 12-vector).
    const double factor = scale * d2q;
    for (int c = 0; c < n; ++c) {
      const double column_factor = factor * slope_gradient(c);
      for (int r = c; r < n; ++r) (*hessian)(r, c) += column_factor * slope_gradient(r);
    }
    const double first = scale * dq * sign;
    for (int r = 0; r <= d; ++r) {
      const double c = first * turning_slope * scheme.slope(r, j) / h;
      const int slot = pose_slot(r, 2);
      if (slot >= heading) (*hessian)(slot, heading) += c;
      if (slot <= heading) (*hessian)(heading, slot) += c;
    }
    (*hessian)(heading, heading) -= first * p.turn_rate * turning;
  }
}

}  // namespace dockmpc::internal
