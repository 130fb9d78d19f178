// The vessel: a 3-DOF surface-vessel model M nu_dot + D nu = T(alpha) f (+ R(psi)' b, a
// disturbance), eta_dot = J(psi) nu,
// with its thrusters and hull as data (PROBLEM.md section 1).
//
// Augmented state x = [x, y, psi, u, v, r, alpha_a...] (one angle per azimuth thruster, in the
// order the azimuths appear in the thruster list); controls u = [f_1..f_n, omega_a...] (one force
// per thruster in list order, then one angle rate per azimuth). NED frame, x north, y east, psi
// from north towards east; body frame x forward, y starboard. SI units, radians.
//
// The model functions are templates on the scalar so that tests can instantiate them with an
// automatic-differentiation scalar; with double they allocate nothing (fixed maximum sizes).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

namespace dockmpc {

inline constexpr int kMaxThrusters = 8;
inline constexpr int kMaxStates = 6 + kMaxThrusters;
inline constexpr int kMaxControls = 2 * kMaxThrusters;

template <class Scalar>
using StateVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, 0, kMaxStates, 1>;
template <class Scalar>
using ControlVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, 0, kMaxControls, 1>;

// Indices of the rigid-body part of the augmented state.
enum StateIndex : int { kNorth = 0, kEast = 1, kHeading = 2, kSurge = 3, kSway = 4, kYawRate = 5,
                        kFirstAngle = 6 };

enum class ThrusterKind { kAzimuth, kTunnel, kFixed };

// What a thruster's drive reports: working; lost (no thrust at all); stuck (an azimuth whose
// angle is frozen, its thrust still commandable).
enum class ThrusterStatus { kWorking, kLost, kStuck };
const char* to_string(ThrusterStatus status);

// One thruster. Azimuth thrusters turn (angle state, rate control); tunnel and fixed thrusters
// push along `fixed_angle`. Column i of T(alpha) is [cos a, sin a, lx sin a - ly cos a].
struct Thruster {
  std::string name;
  ThrusterKind kind = ThrusterKind::kAzimuth;
  double position_x = 0.0;   // body frame [m], forward
  double position_y = 0.0;   // body frame [m], starboard
  double fixed_angle = 0.0;  // [rad], tunnel and fixed thrusters only
  double min_force = 0.0;    // [N]
  double max_force = 0.0;    // [N]
  double min_angle = 0.0;    // [rad], azimuth only
  double max_angle = 0.0;    // [rad], azimuth only
  double max_rate = 0.0;     // [rad/s], azimuth only, |alpha_dot| <= max_rate
};

struct VesselParameters {
  std::string name;
  Eigen::Matrix3d mass = Eigen::Matrix3d::Identity();     // M [kg, kg m, kg m^2]
  Eigen::Matrix3d damping = Eigen::Matrix3d::Zero();      // D, need not be symmetric
  std::vector<Thruster> thrusters;
  std::vector<Eigen::Vector2d> hull;                      // S_v, body frame [m], convex
  double safety_scale = 1.1;                              // S_b = safety_scale * S_v
};

// SV Northern Clipper from Fossen's MSS toolbox with the thrusters of the paper (table A.1),
// thrust limits m g / 30 (azimuth) and m g / 60 (tunnel), and the 18 m-beam hull of
// PROBLEM.md section 7.
VesselParameters northern_clipper();

// The model built from parameters: validated once, with everything the hot paths need
// precomputed (M^-1, the azimuth map, the thruster triples of the Cauchy-Binet sum).
class VesselModel {
 public:
  // Throws std::invalid_argument naming the field and value when the parameters are unusable.
  explicit VesselModel(VesselParameters parameters);

  const VesselParameters& parameters() const { return parameters_; }
  int thruster_count() const { return static_cast<int>(parameters_.thrusters.size()); }
  int azimuth_count() const { return static_cast<int>(azimuth_thrusters_.size()); }
  int state_size() const { return 6 + azimuth_count(); }
  int control_size() const { return thruster_count() + azimuth_count(); }

  // Where thruster i's quantities live; angle_state(i) is -1 for a fixed-angle thruster.
  int angle_state(int thruster) const { return angle_state_[thruster]; }
  int force_control(int thruster) const { return thruster; }
  int rate_control(int azimuth) const { return thruster_count() + azimuth; }
  int azimuth_thruster(int azimuth) const { return azimuth_thrusters_[azimuth]; }

  const Eigen::Matrix3d& inverse_mass() const { return inverse_mass_; }
  const std::vector<Eigen::Vector2d>& safety_boundary() const { return safety_boundary_; }
  // Thruster triples (i < j < k) of the Cauchy-Binet expansion of det(T W^-1 T^T).
  const std::vector<Eigen::Vector3i>& thruster_triples() const { return triples_; }

  // Angle of thruster i in state x.
  template <class Derived>
  typename Derived::Scalar thruster_angle(const Eigen::MatrixBase<Derived>& x, int i) const {
    using Scalar = typename Derived::Scalar;
    return angle_state_[i] < 0 ? Scalar(parameters_.thrusters[i].fixed_angle) : x(angle_state_[i]);
  }

  // Column i of T(alpha) for angle a: [cos a, sin a, lx sin a - ly cos a].
  template <class Scalar>
  Eigen::Matrix<Scalar, 3, 1> thrust_column(int i, const Scalar& angle) const {
    using std::cos;
    using std::sin;
    const Thruster& t = parameters_.thrusters[i];
    const Scalar c = cos(angle), s = sin(angle);
    return {c, s, t.position_x * s - t.position_y * c};
  }

  // tau = T(alpha) f in the body frame [N, N, N m].
  template <class DerivedX, class DerivedU>
  Eigen::Matrix<typename DerivedX::Scalar, 3, 1> thrust(const Eigen::MatrixBase<DerivedX>& x,
                                                        const Eigen::MatrixBase<DerivedU>& u) const {
    using Scalar = typename DerivedX::Scalar;
    Eigen::Matrix<Scalar, 3, 1> tau = Eigen::Matrix<Scalar, 3, 1>::Zero();
    for (int i = 0; i < thruster_count(); ++i) tau += thrust_column(i, thruster_angle(x, i)) * u(i);
    return tau;
  }

  // x_dot = [J(psi) nu, M^-1 (T(alpha) f + R(psi)' b - D nu), omega], with b a slowly varying
  // disturbance: a force in the NED frame [N, N] and a yaw moment [N m] (Fossen's bias model of
  // current and wind; zero for the nominal model).
  template <class DerivedX, class DerivedU>
  StateVector<typename DerivedX::Scalar> state_derivative(const Eigen::MatrixBase<DerivedX>& x,
                                                          const Eigen::MatrixBase<DerivedU>& u,
                                                          const Eigen::Vector3d& bias = Eigen::Vector3d::Zero()) const {
    using Scalar = typename DerivedX::Scalar;
    using std::cos;
    using std::sin;
    StateVector<Scalar> x_dot(state_size());
    const Scalar c = cos(x(kHeading)), s = sin(x(kHeading));
    x_dot(kNorth) = c * x(kSurge) - s * x(kSway);
    x_dot(kEast) = s * x(kSurge) + c * x(kSway);
    x_dot(kHeading) = x(kYawRate);
    // M^-1 (tau + R' b - D nu), written out so that the double matrices combine with any scalar type.
    const Eigen::Matrix<Scalar, 3, 1> tau = thrust(x, u);
    Eigen::Matrix<Scalar, 3, 1> net;
    net(0) = tau(0) + c * bias(0) + s * bias(1);
    net(1) = tau(1) - s * bias(0) + c * bias(1);
    net(2) = tau(2) + bias(2);
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) net(row) -= parameters_.damping(row, col) * x(kSurge + col);
    for (int row = 0; row < 3; ++row) {
      Scalar acceleration(0.0);
      for (int col = 0; col < 3; ++col) acceleration += inverse_mass_(row, col) * net(col);
      x_dot(kSurge + row) = acceleration;
    }
    for (int a = 0; a < azimuth_count(); ++a) x_dot(kFirstAngle + a) = u(rate_control(a));
    return x_dot;
  }

  // det(T(alpha) W^-1 T(alpha)^T) by Cauchy-Binet: the sum over thruster triples of
  // det[T_i T_j T_k]^2 / (w_i w_j w_k), over the working thrusters only (`lost`, if given, marks
  // the others). Zero for fewer than three.
  template <class Derived>
  typename Derived::Scalar manoeuvrability(const Eigen::MatrixBase<Derived>& x, const Eigen::VectorXd& thruster_weights,
                                           const std::vector<bool>* lost = nullptr) const {
    using Scalar = typename Derived::Scalar;
    Scalar sum(0.0);
    for (const Eigen::Vector3i& triple : triples_) {
      if (lost && ((*lost)[triple(0)] || (*lost)[triple(1)] || (*lost)[triple(2)])) continue;
      const auto a = thrust_column(triple(0), thruster_angle(x, triple(0)));
      const auto b = thrust_column(triple(1), thruster_angle(x, triple(1)));
      const auto c = thrust_column(triple(2), thruster_angle(x, triple(2)));
      const Scalar det = a.dot(b.cross(c));
      sum += det * det / (thruster_weights(triple(0)) * thruster_weights(triple(1)) *
                          thruster_weights(triple(2)));
    }
    return sum;
  }

 private:
  VesselParameters parameters_;
  Eigen::Matrix3d inverse_mass_;
  std::vector<int> angle_state_;
  std::vector<int> azimuth_thrusters_;
  std::vector<Eigen::Vector2d> safety_boundary_;
  std::vector<Eigen::Vector3i> triples_;
};

}  // namespace dockmpc
