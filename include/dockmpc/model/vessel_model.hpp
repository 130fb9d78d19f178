// The vessel: a 3-DOF surface-vessel model M nu_dot + D nu = T(alpha) f (+ R(psi)' b, a
// disturbance), eta_dot = J(psi) nu,
// with its thrusters and hull as data (PROBLEM.md section 1).
//
// Augmented state x = [x, y, psi, u, v, r, alpha_a...] (one angle per azimuth thruster, in the
// order the azimuths appear in the thruster list); controls u = [f_1..f_n, omega_a...] (one force
// per thruster in list order, then one angle rate per azimuth). NED frame, x north, y east, psi
// from north towards east; body frame x forward, y starboard. SI units, radians.
//
// The model is a template on the scalar of its numbers (mass, damping, thruster positions),
// BasicVesselModel<Scalar>, and its functions are templates on the scalars of their arguments
// (state, control, disturbance), so that the same code runs in double and in an
// automatic-differentiation scalar, with respect to the state or to the parameters. With double
// it allocates nothing (fixed maximum sizes). Header-only: part of the CMake target
// dockmpc::model, which needs Eigen and nothing else.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dockmpc/model/field_error.hpp"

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
inline const char* to_string(ThrusterStatus status) {
  switch (status) {
    case ThrusterStatus::kWorking: return "working";
    case ThrusterStatus::kLost: return "lost";
    case ThrusterStatus::kStuck: return "stuck";
  }
  return "unknown";
}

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
inline VesselParameters northern_clipper() {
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

namespace internal {
// The scalar of an expression mixing a Model scalar with an Argument scalar: double gives way to
// the other; two different non-double scalars do not mix.
template <class Model, class Argument>
struct Promote {
  static_assert(std::is_same_v<Argument, double> || std::is_same_v<Model, Argument>,
                "a vessel model mixes only with double or its own scalar");
  using type = Model;
};
template <class Argument>
struct Promote<double, Argument> {
  using type = Argument;
};
// Marks a model's construction from parameters another model has validated.
struct ValidatedParameters {};
}  // namespace internal
template <class Model, class... Arguments>
struct PromotedScalar;
template <class Model>
struct PromotedScalar<Model> {
  using type = Model;
};
template <class Model, class First, class... Rest>
struct PromotedScalar<Model, First, Rest...> {
  using type = typename PromotedScalar<typename internal::Promote<Model, First>::type, Rest...>::type;
};
template <class... Scalars>
using Promoted = typename PromotedScalar<Scalars...>::type;

// a . (b x c). In double, Eigen's own dot and cross (the rounding the library's results were
// measured with); in any other scalar term by term, each product a Scalar before it is summed,
// because Eigen's cross of autodiff numbers refers to temporaries that are gone.
template <class Scalar>
Scalar triple_product(const Eigen::Matrix<Scalar, 3, 1>& a, const Eigen::Matrix<Scalar, 3, 1>& b,
                      const Eigen::Matrix<Scalar, 3, 1>& c) {
  if constexpr (std::is_same_v<Scalar, double>) {
    return a.dot(b.cross(c));
  } else {
    const Scalar cross_0 = Scalar(Scalar(b(1) * c(2)) - Scalar(b(2) * c(1)));
    const Scalar cross_1 = Scalar(Scalar(b(2) * c(0)) - Scalar(b(0) * c(2)));
    const Scalar cross_2 = Scalar(Scalar(b(0) * c(1)) - Scalar(b(1) * c(0)));
    return Scalar(Scalar(Scalar(a(0) * cross_0) + Scalar(a(1) * cross_1)) + Scalar(a(2) * cross_2));
  }
}

// The model built from parameters: validated once, with everything the hot paths need
// precomputed (M^-1, the azimuth map, the thruster triples of the Cauchy-Binet sum). Its numbers
// (M, M^-1, D, thruster positions and fixed angles) are of type Scalar: a model of an
// automatic-differentiation scalar differentiates the dynamics with respect to them
// (set_mass, set_damping, set_thruster_position). The structure (thrusters, limits, hull) is
// the double VesselParameters it was built from.
template <class Scalar>
class BasicVesselModel {
 public:
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;

  // Throws std::invalid_argument naming the field and value when the parameters are unusable.
  explicit BasicVesselModel(VesselParameters parameters);

  // The same vessel with its numbers converted to another scalar (as Eigen's cast).
  template <class Other>
  BasicVesselModel<Other> cast() const {
    BasicVesselModel<Other> other(parameters_, internal::ValidatedParameters{});
    other.mass_ = mass_.template cast<Other>();
    other.inverse_mass_ = inverse_mass_.template cast<Other>();
    other.damping_ = damping_.template cast<Other>();
    for (int i = 0; i < thruster_count(); ++i) {
      other.position_x_[i] = Other(position_x_[i]);
      other.position_y_[i] = Other(position_y_[i]);
      other.fixed_angle_[i] = Other(fixed_angle_[i]);
    }
    return other;
  }

  // Parameters of this scalar in place of the ones built from VesselParameters (for example
  // automatic-differentiation variables in system identification). parameters() keeps the
  // double values it was built from.
  void set_mass(const Matrix3& mass) {
    mass_ = mass;
    inverse_mass_ = mass.inverse();
  }
  void set_damping(const Matrix3& damping) { damping_ = damping; }
  void set_thruster_position(int thruster, const Scalar& x, const Scalar& y) {
    position_x_[thruster] = x;
    position_y_[thruster] = y;
  }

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

  const Matrix3& mass() const { return mass_; }
  const Matrix3& inverse_mass() const { return inverse_mass_; }
  const Matrix3& damping() const { return damping_; }
  const std::vector<Eigen::Vector2d>& safety_boundary() const { return safety_boundary_; }
  // Thruster triples (i < j < k) of the Cauchy-Binet expansion of det(T W^-1 T^T).
  const std::vector<Eigen::Vector3i>& thruster_triples() const { return triples_; }

  // Angle of thruster i in state x.
  template <class Derived>
  Promoted<Scalar, typename Derived::Scalar> thruster_angle(const Eigen::MatrixBase<Derived>& x, int i) const {
    using Result = Promoted<Scalar, typename Derived::Scalar>;
    return angle_state_[i] < 0 ? Result(fixed_angle_[i]) : Result(x(angle_state_[i]));
  }

  // Column i of T(alpha) for angle a: [cos a, sin a, lx sin a - ly cos a].
  template <class Angle>
  Eigen::Matrix<Promoted<Scalar, Angle>, 3, 1> thrust_column(int i, const Angle& angle) const {
    using std::cos;
    using std::sin;
    using Result = Promoted<Scalar, Angle>;
    const Angle c = cos(angle), s = sin(angle);
    return {Result(c), Result(s), Result(Result(position_x_[i] * s) - Result(position_y_[i] * c))};
  }

  // tau = T(alpha) f in the body frame [N, N, N m].
  template <class DerivedX, class DerivedU>
  Eigen::Matrix<Promoted<Scalar, typename DerivedX::Scalar, typename DerivedU::Scalar>, 3, 1> thrust(
      const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedU>& u) const {
    using Result = Promoted<Scalar, typename DerivedX::Scalar, typename DerivedU::Scalar>;
    Eigen::Matrix<Result, 3, 1> tau = Eigen::Matrix<Result, 3, 1>::Zero();
    for (int i = 0; i < thruster_count(); ++i) {
      const Eigen::Matrix<Result, 3, 1> column = thrust_column(i, thruster_angle(x, i));
      for (int k = 0; k < 3; ++k) tau(k) += Result(column(k) * u(i));
    }
    return tau;
  }

  // x_dot = [J(psi) nu, M^-1 (T(alpha) f + R(psi)' b - D nu), omega], with b a slowly varying
  // disturbance: a force in the NED frame [N, N] and a yaw moment [N m] (Fossen's bias model of
  // current and wind; zero for the nominal model).
  template <class DerivedX, class DerivedU, class DerivedB>
  StateVector<Promoted<Scalar, typename DerivedX::Scalar, typename DerivedU::Scalar, typename DerivedB::Scalar>>
  state_derivative(const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedU>& u,
                   const Eigen::MatrixBase<DerivedB>& bias) const {
    using Result = Promoted<Scalar, typename DerivedX::Scalar, typename DerivedU::Scalar, typename DerivedB::Scalar>;
    using std::cos;
    using std::sin;
    StateVector<Result> x_dot(state_size());
    using StateScalar = typename DerivedX::Scalar;
    const StateScalar c = cos(x(kHeading)), s = sin(x(kHeading));
    x_dot(kNorth) = c * x(kSurge) - s * x(kSway);
    x_dot(kEast) = s * x(kSurge) + c * x(kSway);
    x_dot(kHeading) = x(kYawRate);
    // M^-1 (tau + R' b - D nu), written out term by term so that numbers of different scalars
    // combine: every term becomes a Result before it is added, because an autodiff number
    // without derivatives (a constant) is made coherent with one that has them only as a
    // Result, not as an unevaluated expression.
    Eigen::Matrix<Result, 3, 1> net = thrust(x, u);
    net(0) += Result(c * bias(0));
    net(0) += Result(s * bias(1));
    net(1) -= Result(s * bias(0));
    net(1) += Result(c * bias(1));
    net(2) += Result(bias(2));
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) net(row) -= Result(damping_(row, col) * x(kSurge + col));
    for (int row = 0; row < 3; ++row) {
      Result acceleration(0.0);
      for (int col = 0; col < 3; ++col) acceleration += Result(inverse_mass_(row, col) * net(col));
      x_dot(kSurge + row) = acceleration;
    }
    for (int a = 0; a < azimuth_count(); ++a) x_dot(kFirstAngle + a) = u(rate_control(a));
    return x_dot;
  }

  // The nominal model: no disturbance.
  template <class DerivedX, class DerivedU>
  auto state_derivative(const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedU>& u) const {
    return state_derivative(x, u, Eigen::Vector3d::Zero());
  }

  // det(T(alpha) W^-1 T(alpha)^T) by Cauchy-Binet: the sum over thruster triples of
  // det[T_i T_j T_k]^2 / (w_i w_j w_k), over the working thrusters only (`lost`, if given, marks
  // the others). Zero for fewer than three.
  template <class Derived>
  Promoted<Scalar, typename Derived::Scalar> manoeuvrability(const Eigen::MatrixBase<Derived>& x,
                                                             const Eigen::VectorXd& thruster_weights,
                                                             const std::vector<bool>* lost = nullptr) const {
    using Result = Promoted<Scalar, typename Derived::Scalar>;
    Result sum(0.0);
    for (const Eigen::Vector3i& triple : triples_) {
      if (lost && ((*lost)[triple(0)] || (*lost)[triple(1)] || (*lost)[triple(2)])) continue;
      const auto a = thrust_column(triple(0), thruster_angle(x, triple(0)));
      const auto b = thrust_column(triple(1), thruster_angle(x, triple(1)));
      const auto c = thrust_column(triple(2), thruster_angle(x, triple(2)));
      const Result det = triple_product(a, b, c);
      sum += det * det / (thruster_weights(triple(0)) * thruster_weights(triple(1)) *
                          thruster_weights(triple(2)));
    }
    return sum;
  }

 private:
  template <class Other>
  friend class BasicVesselModel;
  // The structure of parameters already validated by a model of another scalar; the numbers
  // are set by cast().
  BasicVesselModel(VesselParameters parameters, internal::ValidatedParameters);
  void build_structure();

  VesselParameters parameters_;
  Matrix3 mass_;
  Matrix3 inverse_mass_;
  Matrix3 damping_;
  std::array<Scalar, kMaxThrusters> position_x_{};
  std::array<Scalar, kMaxThrusters> position_y_{};
  std::array<Scalar, kMaxThrusters> fixed_angle_{};
  std::vector<int> angle_state_;
  std::vector<int> azimuth_thrusters_;
  std::vector<Eigen::Vector2d> safety_boundary_;
  std::vector<Eigen::Vector3i> triples_;
};

// The model the library runs: numbers in double.
using VesselModel = BasicVesselModel<double>;

template <class Scalar>
BasicVesselModel<Scalar>::BasicVesselModel(VesselParameters parameters, internal::ValidatedParameters) : parameters_(std::move(parameters)) {
  build_structure();
}

template <class Scalar>
BasicVesselModel<Scalar>::BasicVesselModel(VesselParameters parameters) : parameters_(std::move(parameters)) {
  const VesselParameters& p = parameters_;
  if (!p.mass.allFinite()) throw_field_error("vessel.mass", "must be finite");
  if (!p.damping.allFinite()) throw_field_error("vessel.damping", "must be finite");
  Eigen::FullPivLU<Eigen::Matrix3d> lu(p.mass);
  if (!lu.isInvertible()) throw_field_error("vessel.mass", "must be invertible");

  const int n = static_cast<int>(p.thrusters.size());
  if (n < 1 || n > kMaxThrusters)
    throw_field_error("vessel.thrusters", "needs 1.." + std::to_string(kMaxThrusters) +
                                              " thrusters, got " + std::to_string(n));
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
    }
  }
  if (p.hull.size() < 3)
    throw_field_error("vessel.hull", "needs at least 3 vertices, got " + std::to_string(p.hull.size()));
  for (const Eigen::Vector2d& v : p.hull)
    if (!v.allFinite()) throw_field_error("vessel.hull", "has a non-finite vertex");
  if (!(p.safety_scale >= 1.0) || !std::isfinite(p.safety_scale))
    throw_field_error("vessel.safety_scale", "must be >= 1, got " + format_number(p.safety_scale));

  build_structure();
  const Eigen::Matrix3d inverse_mass = lu.inverse();
  mass_ = p.mass.template cast<Scalar>();
  inverse_mass_ = inverse_mass.template cast<Scalar>();
  damping_ = p.damping.template cast<Scalar>();
  for (int i = 0; i < n; ++i) {
    position_x_[i] = Scalar(p.thrusters[i].position_x);
    position_y_[i] = Scalar(p.thrusters[i].position_y);
    fixed_angle_[i] = Scalar(p.thrusters[i].fixed_angle);
  }
}

template <class Scalar>
void BasicVesselModel<Scalar>::build_structure() {
  const VesselParameters& p = parameters_;
  const int n = static_cast<int>(p.thrusters.size());
  angle_state_.assign(n, -1);
  for (int i = 0; i < n; ++i)
    if (p.thrusters[i].kind == ThrusterKind::kAzimuth) {
      angle_state_[i] = kFirstAngle + static_cast<int>(azimuth_thrusters_.size());
      azimuth_thrusters_.push_back(i);
    }
  for (const Eigen::Vector2d& v : p.hull) safety_boundary_.push_back(p.safety_scale * v);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) triples_.emplace_back(i, j, k);
}

}  // namespace dockmpc
