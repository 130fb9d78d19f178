#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <type_traits>

#include "derivative_check.hpp"
#include "dockmpc/problem.hpp"
#include "dockmpc/vessel.hpp"
#include "dockmpc/model/dynamics_derivatives.hpp"
#include "nlp/spatial.hpp"
#include "nlp/stage_cost.hpp"

namespace dockmpc {
namespace {

using namespace dockmpc::testing;

constexpr double kPi = std::numbers::pi;

TEST(NorthernClipper, MassAndDampingByHand) {
  const VesselParameters p = northern_clipper();
  const double m = 6000e3, L = 76.2, g = 9.8;
  // M = m N Mbis N, N = diag(1, 1, L)
  EXPECT_DOUBLE_EQ(p.mass(0, 0), m * 1.1274);
  EXPECT_DOUBLE_EQ(p.mass(1, 1), m * 1.8902);
  EXPECT_DOUBLE_EQ(p.mass(1, 2), m * -0.0744 * L);
  EXPECT_DOUBLE_EQ(p.mass(2, 1), m * -0.0744 * L);
  EXPECT_DOUBLE_EQ(p.mass(2, 2), m * 0.1278 * L * L);
  EXPECT_EQ(p.mass(0, 1), 0.0);
  // D = m sqrt(g / L) N Dbis N, not symmetric
  const double scale = m * std::sqrt(g / L);
  EXPECT_DOUBLE_EQ(p.damping(0, 0), scale * 0.0358);
  EXPECT_DOUBLE_EQ(p.damping(1, 1), scale * 0.1183);
  EXPECT_DOUBLE_EQ(p.damping(1, 2), scale * -0.0124 * L);
  EXPECT_DOUBLE_EQ(p.damping(2, 1), scale * -0.0041 * L);
  EXPECT_DOUBLE_EQ(p.damping(2, 2), scale * 0.0308 * L * L);
  EXPECT_NEAR(p.thrusters[0].max_force, m * g / 30.0, 1e-6);
  EXPECT_NEAR(p.thrusters[2].min_force, -m * g / 60.0, 1e-6);
  EXPECT_NEAR(p.thrusters[0].max_angle, 170.0 * kPi / 180.0, 1e-15);
  EXPECT_NEAR(p.thrusters[1].max_rate, 2.0 * kPi / 30.0, 1e-15);
}

TEST(NorthernClipper, StateDerivativeByHand) {
  const VesselModel model(northern_clipper());
  ASSERT_EQ(model.state_size(), 8);
  ASSERT_EQ(model.control_size(), 5);
  Eigen::VectorXd x(8), u(5);
  x << 10, 20, 0.3, 1.5, -0.4, 0.01, 0.2, -0.5;
  u << 4e5, 6e5, -2e5, 0.05, -0.1;
  const auto x_dot = model.state_derivative(x, u);
  EXPECT_NEAR(x_dot(0), std::cos(0.3) * 1.5 + std::sin(0.3) * 0.4, 1e-12);
  EXPECT_NEAR(x_dot(1), std::sin(0.3) * 1.5 - std::cos(0.3) * 0.4, 1e-12);
  EXPECT_DOUBLE_EQ(x_dot(2), 0.01);
  // tau by the table of thrusters, then M nu_dot = tau - D nu solved independently.
  const double a1 = 0.2, a2 = -0.5;
  Eigen::Vector3d tau(4e5 * std::cos(a1) + 6e5 * std::cos(a2) - 2e5 * std::cos(kPi / 2),
                      4e5 * std::sin(a1) + 6e5 * std::sin(a2) - 2e5,
                      4e5 * (-35 * std::sin(a1) - 7 * std::cos(a1)) + 6e5 * (-35 * std::sin(a2) + 7 * std::cos(a2)) -
                          2e5 * 35);
  const VesselParameters p = northern_clipper();
  const Eigen::Vector3d nu(1.5, -0.4, 0.01);
  const Eigen::Vector3d expected = p.mass.fullPivLu().solve(tau - p.damping * nu);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(x_dot(3 + i), expected(i), 1e-12 * (1 + std::abs(expected(i))));
  EXPECT_DOUBLE_EQ(x_dot(6), 0.05);
  EXPECT_DOUBLE_EQ(x_dot(7), -0.1);
}

TEST(NorthernClipper, ManoeuvrabilityIsDeterminantOfTWTt) {
  const VesselModel model(northern_clipper());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(8);
  x(6) = 0.7;
  x(7) = -1.9;
  Eigen::Matrix3d T;
  for (int i = 0; i < 3; ++i) T.col(i) = model.thrust_column(i, model.thruster_angle(x, i));
  const Eigen::Vector3d w(1.0, 2.0, 0.5);
  const double expected = (T * w.cwiseInverse().asDiagonal() * T.transpose()).determinant();
  EXPECT_NEAR(model.manoeuvrability(x, Eigen::VectorXd(w)), expected, 1e-9 * std::abs(expected));
  // At alpha = 0 by hand: T = [[1, 1, 0], [0, 0, 1], [-7, 7, 35]], det T = -14.
  x(6) = x(7) = 0.0;
  EXPECT_NEAR(model.manoeuvrability(x, Eigen::VectorXd::Ones(3)), 196.0, 1e-9);
}

// Points where the derivatives are checked: seeded random ones and the edge cases.
std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> check_points(const VesselModel& model) {
  std::mt19937 random(1234);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const auto& t = model.parameters().thrusters;
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> points;
  for (int n = 0; n < 6; ++n) {
    Eigen::VectorXd x(8), u(5);
    x << 300 * uniform(random), 200 * uniform(random), kPi * uniform(random), 3 * uniform(random),
        uniform(random), 0.05 * uniform(random), 2.9 * uniform(random), 2.9 * uniform(random);
    u << t[0].max_force * (0.5 + 0.5 * uniform(random)), t[1].max_force * (0.5 + 0.5 * uniform(random)),
        t[2].max_force * uniform(random), 0.2 * uniform(random), 0.2 * uniform(random);
    points.emplace_back(x, u);
  }
  const double limit = t[0].max_angle;
  Eigen::VectorXd x(8), u(5);
  u << t[0].max_force, t[1].max_force, t[2].min_force, t[0].max_rate, -t[1].max_rate;
  x << 10, -5, kPi, 0, 0, 0, limit, -limit;  // psi = pi, zero speed, angles and forces at their limits
  points.emplace_back(x, u);
  x(2) = -kPi;
  x(6) = -limit + 1e-6;
  points.emplace_back(x, u);
  x << 0, 0, 0.1, 1, 0.2, 0.01, kPi / 2, kPi / 2;  // both azimuths sideways: near-singular T
  points.emplace_back(x, u);
  x(6) = x(7) = 0.0;  // both azimuths aft-pointing and parallel
  points.emplace_back(x, Eigen::VectorXd::Zero(5));
  return points;
}

// No disturbance, and a force bias of the size a 0.3 m/s current puts on Northern Clipper.
std::vector<Eigen::Vector3d> check_biases() { return {Eigen::Vector3d::Zero(), Eigen::Vector3d(6e4, -8e4, 2.5e6)}; }

TEST(ModelDerivatives, DynamicsJacobianMatchesAutodiffAndFiniteDifferences) {
  const VesselModel model(northern_clipper());
  for (const Eigen::Vector3d& bias : check_biases())
  for (const auto& [x, u] : check_points(model)) {
    StateMatrix dfdx;
    StateByControl dfdu;
    dynamics_jacobian(model, x, u, bias, dfdx, dfdu);
    Eigen::VectorXd xu(13);
    xu << x, u;
    const Eigen::MatrixXd ad = autodiff_jacobian(
        [&](const ADVector& z) { return ADVector(model.state_derivative(z.head(8), z.tail(5), bias)); }, xu);
    const Eigen::MatrixXd fd = finite_difference_jacobian(
        [&](const Eigen::VectorXd& z) { return Eigen::VectorXd(model.state_derivative(z.head(8), z.tail(5), bias)); },
        xu);
    Eigen::MatrixXd analytic(8, 13);
    analytic << Eigen::MatrixXd(dfdx), Eigen::MatrixXd(dfdu);
    expect_matrix_near(analytic, ad, 1e-14, 1e-12, "df/d(x,u) vs autodiff");
    expect_matrix_near(analytic, fd, 1e-8, 1e-6, "df/d(x,u) vs finite differences");
  }
}

TEST(ModelDerivatives, DynamicsHessianMatchesAutodiff) {
  const VesselModel model(northern_clipper());
  Eigen::VectorXd lambda(8);
  lambda << 0.3, -1.2, 0.7, 2.0, -0.5, 1.1, 0.9, -0.4;
  for (const Eigen::Vector3d& bias : check_biases())
  for (const auto& [x, u] : check_points(model)) {
    StateMatrix hxx = StateMatrix::Zero(8, 8);
    ControlByState hux = ControlByState::Zero(5, 8);
    add_dynamics_hessian(model, x, u, bias, lambda, 1.0, hxx, hux);
    Eigen::VectorXd xu(13);
    xu << x, u;
    const Eigen::MatrixXd ad = autodiff_hessian(
        [&](const AD2Vector& z) {
          const auto f = model.state_derivative(z.head(8), z.tail(5), bias);
          AD2 sum(0.0);
          for (int i = 0; i < 8; ++i) sum += lambda(i) * f(i);
          return sum;
        },
        xu);
    Eigen::MatrixXd analytic = Eigen::MatrixXd::Zero(13, 13);
    analytic.topLeftCorner(8, 8) = hxx;
    analytic.bottomLeftCorner(5, 8) = hux;
    analytic.topRightCorner(8, 5) = Eigen::MatrixXd(hux).transpose();
    expect_matrix_near(analytic, ad, 1e-14, 1e-12, "d2(lambda . f) vs autodiff");
    // Finite differences of the analytic Jacobian's contraction lambda^T df/d(x,u).
    const Eigen::MatrixXd fd = finite_difference_jacobian(
        [&](const Eigen::VectorXd& z) {
          StateMatrix a;
          StateByControl b;
          dynamics_jacobian(model, z.head(8), z.tail(5), bias, a, b);
          Eigen::VectorXd gradient(13);
          gradient << Eigen::MatrixXd(a).transpose() * lambda, Eigen::MatrixXd(b).transpose() * lambda;
          return gradient;
        },
        xu);
    expect_matrix_near(analytic, fd, 1e-8, 1e-6, "d2(lambda . f) vs finite differences");
  }
}

TEST(ModelDerivatives, StageCostGradientAndHessianMatchAutodiff) {
  const VesselModel model(northern_clipper());
  CostWeights weights = resolved_weights(CostWeights{}, model.parameters());
  weights.thruster_weights << 1.0, 2.0, 0.5;  // exercise W != I
  weights.berth_weight = 40.0;  // the berth pull, its radius of the order of the points' distances
  weights.berth_radius = 8.0;
  internal::StageCost cost(model, weights);
  cost.set_berth(Eigen::Vector2d(5.0, -3.0));
  const Eigen::Vector3d target(12.0, 7.0, kPi / 3);  // a route point, away from the berth
  for (const auto& [x, u] : check_points(model)) {
    Eigen::VectorXd xu(13);
    xu << x, u;
    StateVector<double> gx = StateVector<double>::Zero(8);
    ControlVector<double> gu = ControlVector<double>::Zero(5);
    cost.add_gradient(x, u, target, 1.0, gx, gu);
    Eigen::VectorXd analytic_gradient(13);
    analytic_gradient << Eigen::VectorXd(gx), Eigen::VectorXd(gu);
    const Eigen::MatrixXd ad_gradient = autodiff_jacobian(
        [&](const ADVector& z) {
          ADVector value(1);
          value(0) = cost.value(z.head(8), z.tail(5), target);
          return value;
        },
        xu);
    expect_matrix_near(analytic_gradient.transpose(), ad_gradient, 1e-12, 1e-12, "dL vs autodiff");
    const Eigen::MatrixXd fd_gradient = finite_difference_jacobian(
        [&](const Eigen::VectorXd& z) { return Eigen::VectorXd::Constant(1, cost.value(z.head(8), z.tail(5), target)); }, xu);
    expect_matrix_near(analytic_gradient.transpose(), fd_gradient, 1e-6, 1e-6, "dL vs finite differences");

    StateMatrix hxx = StateMatrix::Zero(8, 8);
    ControlMatrix huu = ControlMatrix::Zero(5, 5);
    cost.add_hessian(x, 1.0, hxx, huu);
    Eigen::MatrixXd analytic = Eigen::MatrixXd::Zero(13, 13);
    analytic.topLeftCorner(8, 8) = hxx;
    analytic.bottomRightCorner(5, 5) = huu;
    const Eigen::MatrixXd ad = autodiff_hessian([&](const AD2Vector& z) { return cost.value(z.head(8), z.tail(5), target); }, xu);
    expect_matrix_near(analytic, ad, 1e-14, 1e-11, "d2L vs autodiff");
  }
}

TEST(ModelDerivatives, SpatialConstraintMatchesAutodiff) {
  const Eigen::Vector2d normal = Eigen::Vector2d(0.6, -0.8);
  const Eigen::Vector2d vertex(41.91, -9.9);
  for (double heading : {-kPi, -1.0, 0.0, 0.4, kPi / 2, kPi}) {
    Eigen::VectorXd z(3);
    z << 12.0, -7.0, heading;
    const internal::SpatialDerivatives d = internal::spatial_derivatives(normal, vertex, heading);
    const Eigen::MatrixXd ad = autodiff_jacobian(
        [&](const ADVector& w) {
          ADVector g(1);
          g(0) = internal::spatial_margin(normal, 3.0, vertex, w(0), w(1), w(2));
          return g;
        },
        z);
    EXPECT_NEAR(ad(0, 0), normal.x(), 1e-15);
    EXPECT_NEAR(ad(0, 1), normal.y(), 1e-15);
    EXPECT_NEAR(d.heading, ad(0, 2), 1e-12);
    const Eigen::MatrixXd ad2 = autodiff_hessian(
        [&](const AD2Vector& w) { return internal::spatial_margin(normal, 3.0, vertex, w(0), w(1), w(2)); }, z);
    EXPECT_NEAR(d.heading_second, ad2(2, 2), 1e-12);
    EXPECT_EQ(ad2(0, 0), 0.0);
    const double step = 1e-5;
    const double fd = (internal::spatial_margin(normal, 3.0, vertex, 12.0, -7.0, heading + step) -
                       internal::spatial_margin(normal, 3.0, vertex, 12.0, -7.0, heading - step)) / (2 * step);
    EXPECT_NEAR(d.heading, fd, 1e-6);
  }
}

// A scalar function of three variables, templated on the scalar (`value(a, b, c)`), and its
// hand-written gradient and Hessian (`derivatives(a, b, c)` with .gradient and .hessian), against
// autodiff of the same function and central differences at `x`.
template <class Value, class Derivatives>
void expect_derivatives_match(const Value& value, const Derivatives& derivatives, const Eigen::Vector3d& x,
                              double gradient_tolerance, double hessian_tolerance, const std::string& what) {
  const auto d = derivatives(x(0), x(1), x(2));
  const Eigen::VectorXd z = x;
  const Eigen::MatrixXd ad = autodiff_jacobian(
      [&](const ADVector& w) {
        ADVector g(1);
        g(0) = value(w(0), w(1), w(2));
        return g;
      },
      z);
  expect_matrix_near(d.gradient.transpose(), ad, gradient_tolerance, 1e-12, what + " gradient vs autodiff");
  const Eigen::MatrixXd ad2 = autodiff_hessian([&](const AD2Vector& w) { return value(w(0), w(1), w(2)); }, z);
  expect_matrix_near(d.hessian, ad2, hessian_tolerance, 1e-11, what + " Hessian vs autodiff");
  const double step = 1e-6;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d up = x, down = x;
    up(i) += step;
    down(i) -= step;
    const double fd = (value(up(0), up(1), up(2)) - value(down(0), down(1), down(2))) / (2 * step);
    EXPECT_NEAR(d.gradient(i), fd, 1e-6 * (1.0 + std::abs(fd))) << what << " component " << i;
    const Eigen::Vector3d fd_row =
        (derivatives(up(0), up(1), up(2)).gradient - derivatives(down(0), down(1), down(2)).gradient) / (2 * step);
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(d.hessian(i, j), fd_row(j), 1e-4 * (1.0 + std::abs(fd_row(j)))) << what << " " << i << j;
  }
}

// The motion margin's gradient and Hessian in (u, v, r), against autodiff of the same templated
// function and central differences, at rest, at r = 0 (the rounded kink), and spinning.
TEST(ModelDerivatives, MotionMarginMatchesAutodiffAndFiniteDifferences) {
  const Eigen::Vector2d vertex(41.91, -9.9);
  const double spacing = 3.87;
  for (const Eigen::Vector3d& nu : {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(2.5, -0.3, 0.0),
                                    Eigen::Vector3d(1.0, 0.2, 1e-4), Eigen::Vector3d(-0.4, 0.6, -0.12),
                                    Eigen::Vector3d(6.0, 0.0, 0.05)})
    expect_derivatives_match(
        [&](const auto& u, const auto& v, const auto& r) { return internal::motion_margin(spacing, vertex, u, v, r); },
        [&](double u, double v, double r) { return internal::motion_margin_derivatives(spacing, vertex, u, v, r); }, nu,
        1e-13, 1e-11, "motion margin");
}

// The Jacobian's gradient-only braking_gradient gives the gradient of braking_derivatives (the
// Hessian's) to the bit, over headings and speeds towards and away from the face.
void expect_braking_gradient_is_the_derivatives_own(const internal::BrakingEnvelope& envelope, const Eigen::Vector2d& normal) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> heading(-kPi, kPi), speed(-4.0, 4.0);
  for (int trial = 0; trial < 200; ++trial) {
    const internal::Rotation<double> rotation = internal::rotation_of(heading(random));
    const double u = speed(random), v = 0.25 * speed(random);
    const Eigen::Vector3d gradient = internal::braking_gradient(envelope, normal, rotation, u, v);
    const Eigen::Vector3d full = internal::braking_derivatives(envelope, normal, rotation, u, v).gradient;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(gradient(i), full(i)) << "trial " << trial << " component " << i;
  }
}

// The fault envelope's braking distance: gradient and Hessian in (psi, u, v) against autodiff of
// the same templated function and central differences, at rest, moving away from the face, across
// w = 0 (the rounded kink) and fast towards it.
TEST(ModelDerivatives, BrakingDistanceMatchesAutodiffAndFiniteDifferences) {
  const internal::BrakingEnvelope envelope{14.2, 0.15};
  const Eigen::Vector2d normal = Eigen::Vector2d(0.6, -0.8);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.3, 0.0, 0.0), Eigen::Vector3d(2.0, -1.5, 0.2),
                                   Eigen::Vector3d(-1.0, 0.01, 0.003), Eigen::Vector3d(0.7, 1.2, -0.4),
                                   Eigen::Vector3d(-2.6, -6.5, 0.0)})
    expect_derivatives_match(
        [&](const auto& psi, const auto& u, const auto& v) { return internal::braking_distance(envelope, normal, psi, u, v); },
        [&](double psi, double u, double v) { return internal::braking_derivatives(envelope, normal, psi, u, v); }, x,
        1e-12, 1e-10, "braking distance");
  expect_braking_gradient_is_the_derivatives_own(envelope, normal);
  // What it promises: never below the exact braking distance t_r max(w, 0) + max(w, 0)^2 / (2 a_b).
  for (double w = -3.0; w <= 3.0; w += 0.01) {
    const double exact = w > 0.0 ? envelope.reaction_time * w + w * w / (2.0 * envelope.deceleration) : 0.0;
    const double smooth = internal::braking_distance(envelope, Eigen::Vector2d(1.0, 0.0), 0.0, w, 0.0);
    EXPECT_GE(smooth, exact) << w;
    EXPECT_LE(smooth - exact, 0.5 * envelope.reaction_time * internal::kBrakingSpeedFloor + 1e-3) << w;
  }
}

// With room (the spatial back-off the stop may use): B~ = smooth max(B - room, 0), its derivatives
// against autodiff and central differences where B is below the room, near it and beyond it, and
// what it promises: never below max(B - room, 0), at most eps / 2 above it, and nothing at rest.
TEST(ModelDerivatives, BrakingDistanceWithRoomMatchesAutodiffAndFiniteDifferences) {
  const internal::BrakingEnvelope envelope{14.2, 0.15, 1.5};
  const Eigen::Vector2d normal = Eigen::Vector2d(0.6, -0.8);
  // w = 0, about -0.1 (B below the room), about 0.1 (B - room near 0: 14.2 x 0.1 + 0.033 = 1.45 m),
  // 0.2 and fast towards the face.
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.3, 0.0, 0.0), Eigen::Vector3d(0.0, -0.06, 0.08),
                                   Eigen::Vector3d(0.0, 0.06, -0.08), Eigen::Vector3d(0.0, 0.12, -0.16),
                                   Eigen::Vector3d(0.7, 1.2, -0.4), Eigen::Vector3d(-2.6, -6.5, 0.0)})
    expect_derivatives_match(
        [&](const auto& psi, const auto& u, const auto& v) { return internal::braking_distance(envelope, normal, psi, u, v); },
        [&](double psi, double u, double v) { return internal::braking_derivatives(envelope, normal, psi, u, v); }, x,
        1e-12, 1e-10, "braking distance with room");
  expect_braking_gradient_is_the_derivatives_own(envelope, normal);
  const internal::BrakingEnvelope without_room{envelope.reaction_time, envelope.deceleration};
  for (double w = -3.0; w <= 3.0; w += 0.01) {
    const double stop = internal::braking_distance(without_room, Eigen::Vector2d(1.0, 0.0), 0.0, w, 0.0);
    const double smooth = internal::braking_distance(envelope, Eigen::Vector2d(1.0, 0.0), 0.0, w, 0.0);
    EXPECT_GE(smooth, std::max(stop - envelope.room, 0.0)) << w;
    EXPECT_LE(smooth - std::max(stop - envelope.room, 0.0), 0.5 * internal::kBrakingRoomFloor + 1e-12) << w;
  }
  // At rest the room takes the 14 cm of the speed floor: eps^2 / (4 (room - B)) is under 1 mm.
  EXPECT_LT(internal::braking_distance(envelope, normal, 0.3, 0.0, 0.0), 1e-3);
}

// The path margin's bound M = A + l (Q + S) over an interval's 12 poses (degree 3): the gradients
// and Hessians of A and of Q + S against autodiff of the same templated path_curvature and
// against central differences, at rest (the floors), turning, and fast with a sharp turn; and the
// Jacobian's gradient-only mode gives the same gradients to the bit.
TEST(ModelDerivatives, PathCurvatureMatchesAutodiffAndFiniteDifferences) {
  const internal::PathMarginScheme scheme{CollocationScheme(3)};
  const double h = 9.7;
  const int n = 12;
  std::mt19937 random(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (double scale : {0.0, 1.0, 20.0}) {
    Eigen::VectorXd pose(n);
    for (int r = 0; r <= 3; ++r) {
      // Node r at time tau_r h moving along a curve, plus a disturbance of size `scale`.
      const double t = r / 3.0;
      pose(internal::pose_slot(r, 0)) = 100.0 + scale * (3.0 * t + unit(random));
      pose(internal::pose_slot(r, 1)) = -40.0 + scale * (t * t + unit(random));
      pose(internal::pose_slot(r, 2)) = 0.3 + 0.05 * scale * (t + unit(random));
    }
    if (scale == 0.0)
      for (int r = 1; r <= 3; ++r)
        for (int c = 0; c < 3; ++c) pose(internal::pose_slot(r, c)) = pose(internal::pose_slot(0, c));
    internal::PathCurvatureDerivatives d, gradients_only;
    internal::path_curvature_derivatives(scheme, h, pose.data(), d);
    internal::path_curvature_derivatives(scheme, h, pose.data(), gradients_only, false);
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(gradients_only.translation_gradient(i), d.translation_gradient(i)) << scale << " " << i;
      EXPECT_EQ(gradients_only.rotation_gradient(i), d.rotation_gradient(i)) << scale << " " << i;
    }
    auto part = [&](const auto& z, int which) {
      using Scalar = std::decay_t<decltype(z(0))>;
      std::array<Scalar, internal::kMaxPoseVariables> values;
      for (int i = 0; i < n; ++i) values[i] = z(i);
      Scalar translation, rotation;
      internal::path_curvature(scheme, h, values.data(), translation, rotation);
      return which == 0 ? translation : rotation;
    };
    for (int which = 0; which < 2; ++which) {
      const std::string what = std::string(which == 0 ? "A" : "Q + S") + " at scale " + std::to_string(scale);
      const Eigen::VectorXd gradient = which == 0 ? Eigen::VectorXd(d.translation_gradient) : Eigen::VectorXd(d.rotation_gradient);
      const Eigen::MatrixXd hessian = which == 0 ? Eigen::MatrixXd(d.translation_hessian) : Eigen::MatrixXd(d.rotation_hessian);
      const Eigen::MatrixXd ad = autodiff_jacobian(
          [&](const ADVector& z) {
            ADVector g(1);
            g(0) = part(z, which);
            return g;
          },
          pose);
      // atol 1e-10: at rest each Bernstein coefficient is a cancellation of poses of about 100
      // (about 1e-13 left), divided by the floor's root: gradients of about 1e-11 either way.
      expect_matrix_near(gradient.transpose(), ad, 1e-10, 1e-10, what + " gradient vs autodiff");
      const Eigen::MatrixXd ad2 = autodiff_hessian([&](const AD2Vector& z) { return part(z, which); }, pose);
      expect_matrix_near(hessian, ad2, 1e-12, 1e-9, what + " Hessian vs autodiff");
      const Eigen::MatrixXd fd = finite_difference_jacobian(
          [&](const Eigen::VectorXd& z) { return Eigen::VectorXd::Constant(1, part(z, which)); }, pose);
      expect_matrix_near(gradient.transpose(), fd, 1e-7, 1e-5, what + " gradient vs finite differences");
    }
  }
}

TEST(VesselModel, RejectsBadParametersNamingTheField) {
  VesselParameters p = northern_clipper();
  p.thrusters[1].max_force = -1.0;
  try {
    VesselModel model(p);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("vessel.thrusters[1].max_force"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
  }
  p = northern_clipper();
  p.mass.setZero();
  EXPECT_THROW(VesselModel{p}, std::invalid_argument);
  p = northern_clipper();
  p.hull.resize(2);
  EXPECT_THROW(VesselModel{p}, std::invalid_argument);
}

}  // namespace
}  // namespace dockmpc
