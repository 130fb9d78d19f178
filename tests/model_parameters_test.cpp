// The templated model on its own (built against dockmpc::model only, no library): a model of
// an automatic-differentiation scalar differentiates the dynamics with respect to its
// parameters and the disturbance, checked against closed forms and finite differences; the
// estimator's analytic d f / d b against autodiff of the same code.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "derivative_check.hpp"
#include "dockmpc/model/dynamics_derivatives.hpp"
#include "dockmpc/model/vessel_model.hpp"

namespace dockmpc {
namespace {

using namespace dockmpc::testing;

// A point with every term of f active: moving, turning, azimuths off their rest angles,
// forces of both signs, a current's bias.
struct Point {
  Eigen::VectorXd x{8}, u{5};
  Eigen::Vector3d bias{6e4, -8e4, 2.5e6};
  Point() {
    x << 12.0, -4.0, 0.7, 1.3, -0.4, 0.02, 0.9, -2.1;
    u << 1.4e6, 0.8e6, -0.5e6, 0.05, -0.1;
  }
};

// The accelerations nu_dot of f as a plain vector.
template <class Model, class DerivedB>
auto accelerations(const Model& model, const Point& p, const Eigen::MatrixBase<DerivedB>& bias) {
  return model.state_derivative(p.x, p.u, bias).template segment<3>(kSurge).eval();
}

TEST(TemplatedModel, AnAutodiffModelComputesTheDoubleModelsValues) {
  const VesselModel model(northern_clipper());
  const BasicVesselModel<AD> ad_model = model.cast<AD>();
  const Point p;
  const Eigen::VectorXd expected = model.state_derivative(p.x, p.u, p.bias);
  const auto actual = ad_model.state_derivative(p.x, p.u, p.bias);
  ASSERT_EQ(actual.size(), expected.size());
  // Same operations in the same order on the value parts: equal to the last bit. Where the
  // compiler fuses multiplies and adds (-mavx2 -mfma) it may fuse in one instantiation and not in
  // the other: then within 4 units in the last place, and the manoeuvrability (a determinant,
  // whose cancellation leaves 1.0e-13 of 30.08 so fused) within 10x that.
  const double manoeuvrability = model.manoeuvrability(p.x, Eigen::VectorXd(Eigen::Vector3d::Ones()));
  const double ad_manoeuvrability = ad_model.manoeuvrability(p.x, Eigen::Vector3d::Ones()).value();
#if defined(__FMA__)
  for (int i = 0; i < expected.size(); ++i) EXPECT_DOUBLE_EQ(actual(i).value(), expected(i)) << "entry " << i;
  EXPECT_NEAR(ad_manoeuvrability, manoeuvrability, 3e-14 * std::abs(manoeuvrability));
#else
  for (int i = 0; i < expected.size(); ++i) EXPECT_EQ(actual(i).value(), expected(i)) << "entry " << i;
  EXPECT_EQ(ad_manoeuvrability, manoeuvrability);
#endif
}

// d nu_dot / d(a 3x3 parameter's nine entries, column-major as Eigen stores them), by autodiff
// of a model of autodiff numbers and by differences of double models; `set(model, value)` puts
// the parameter into a model of either scalar.
template <class Set>
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> matrix_parameter_jacobians(const VesselModel& model, const Point& p,
                                                                       const Eigen::Matrix3d& value, Set set) {
  const Eigen::VectorXd entries = Eigen::Map<const Eigen::VectorXd>(value.data(), 9);
  const Eigen::MatrixXd ad = autodiff_jacobian(
      [&](const ADVector& e) {
        BasicVesselModel<AD> ad_model = model.cast<AD>();
        set(ad_model, Eigen::Map<const Eigen::Matrix<AD, 3, 3>>(e.data()));
        return accelerations(ad_model, p, p.bias);
      },
      entries);
  const Eigen::MatrixXd fd = finite_difference_jacobian(
      [&](const Eigen::VectorXd& e) {
        VesselModel shifted = model;
        set(shifted, Eigen::Map<const Eigen::Matrix3d>(e.data()));
        return Eigen::VectorXd(accelerations(shifted, p, p.bias));
      },
      entries);
  return {ad, fd};
}

// The 3 x 9 matrix whose column 3 j + i is -M^-1 e_i w_j: both closed forms below.
Eigen::MatrixXd minus_inverse_mass_times(const VesselModel& model, const Eigen::Vector3d& w) {
  Eigen::MatrixXd columns(3, 9);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) columns.col(3 * j + i) = -model.inverse_mass().col(i) * w(j);
  return columns;
}

// nu_dot = M^-1 (tau + R' b - D nu): d nu_dot / d D_ij = -M^-1 e_i nu_j.
TEST(TemplatedModel, DerivativesWithRespectToDampingMatchTheClosedFormAndDifferences) {
  const VesselModel model(northern_clipper());
  const Point p;
  const auto [ad, fd] = matrix_parameter_jacobians(model, p, model.damping(),
                                                   [](auto& m, const auto& d) { m.set_damping(d); });
  const Eigen::MatrixXd closed_form = minus_inverse_mass_times(model, p.x.segment<3>(kSurge));
  const double scale = closed_form.cwiseAbs().maxCoeff();
  expect_matrix_near(ad, closed_form, 1e-14 * scale, 1e-13, "d nu_dot / dD, autodiff vs closed form");
  // The entries of D that are zero get steps of 6e-6 N s/m against forces of 1e6 N: measured
  // 7.6e-6 of the largest entry.
  expect_matrix_near(fd, closed_form, 1e-4 * scale, 1e-7, "d nu_dot / dD, differences vs closed form");
}

// d M^-1 / d M_ij = -M^-1 E_ij M^-1, so d nu_dot / d M_ij = -M^-1 e_i (nu_dot)_j.
TEST(TemplatedModel, DerivativesWithRespectToMassMatchTheClosedFormAndDifferences) {
  const VesselModel model(northern_clipper());
  const Point p;
  const Eigen::Vector3d nu_dot = accelerations(model, p, p.bias);
  const auto [ad, fd] =
      matrix_parameter_jacobians(model, p, model.mass(), [](auto& m, const auto& mass) { m.set_mass(mass); });
  const Eigen::MatrixXd closed_form = minus_inverse_mass_times(model, nu_dot);
  const double scale = closed_form.cwiseAbs().maxCoeff();
  expect_matrix_near(ad, closed_form, 1e-14 * scale, 1e-12, "d nu_dot / dM, autodiff vs closed form");
  // As for D: the zero entries of M get small steps; measured 1.0e-4 of the largest entry.
  expect_matrix_near(fd, closed_form, 1e-3 * scale, 1e-5, "d nu_dot / dM, differences vs closed form");
}

// The yaw moment of thruster i is (lx sin a - ly cos a) f_i.
TEST(TemplatedModel, DerivativesWithRespectToThrusterPositionsMatchTheClosedFormAndDifferences) {
  const VesselModel model(northern_clipper());
  const Point p;
  for (int i = 0; i < model.thruster_count(); ++i) {
    const Thruster& t = model.parameters().thrusters[i];
    const Eigen::VectorXd position = Eigen::Vector2d(t.position_x, t.position_y);
    const Eigen::MatrixXd ad = autodiff_jacobian(
        [&](const ADVector& l) {
          BasicVesselModel<AD> ad_model = model.cast<AD>();
          ad_model.set_thruster_position(i, l(0), l(1));
          return accelerations(ad_model, p, p.bias);
        },
        position);
    const Eigen::MatrixXd fd = finite_difference_jacobian(
        [&](const Eigen::VectorXd& l) {
          VesselModel shifted = model;
          shifted.set_thruster_position(i, l(0), l(1));
          return Eigen::VectorXd(accelerations(shifted, p, p.bias));
        },
        position);
    const double angle = model.thruster_angle(p.x, i), force = p.u(model.force_control(i));
    Eigen::MatrixXd closed_form(3, 2);
    closed_form.col(0) = model.inverse_mass().col(2) * std::sin(angle) * force;
    closed_form.col(1) = -model.inverse_mass().col(2) * std::cos(angle) * force;
    expect_matrix_near(ad, closed_form, 1e-20, 1e-13, "d nu_dot / d position, autodiff vs closed form");
    expect_matrix_near(fd, closed_form, 1e-12, 1e-7, "d nu_dot / d position, differences vs closed form");
    // The manoeuvrability measure of the same columns, autodiff against differences.
    const Eigen::VectorXd weights = Eigen::Vector3d::Ones();
    const Eigen::MatrixXd ad_measure = autodiff_jacobian(
        [&](const ADVector& l) {
          BasicVesselModel<AD> ad_model = model.cast<AD>();
          ad_model.set_thruster_position(i, l(0), l(1));
          return Eigen::Matrix<AD, 1, 1>(ad_model.manoeuvrability(p.x, weights));
        },
        position);
    const Eigen::MatrixXd fd_measure = finite_difference_jacobian(
        [&](const Eigen::VectorXd& l) {
          VesselModel shifted = model;
          shifted.set_thruster_position(i, l(0), l(1));
          return Eigen::VectorXd::Constant(1, shifted.manoeuvrability(p.x, weights));
        },
        position);
    expect_matrix_near(ad_measure, fd_measure, 1e-9, 1e-8, "d manoeuvrability / d position");
  }
}

// The estimator's transition block for the bias, M^-1 R(psi)', against autodiff of
// state_derivative in the bias and against differences, at headings all round.
TEST(TemplatedModel, TheEstimatorsDisturbanceJacobianMatchesAutodiffAndDifferences) {
  const VesselModel model(northern_clipper());
  Point p;
  for (double heading : {-3.1, -1.2, 0.0, 0.7, 2.4, 3.14159}) {
    p.x(kHeading) = heading;
    const Eigen::Matrix3d analytic = disturbance_jacobian(model, heading);
    const Eigen::MatrixXd ad =
        autodiff_jacobian([&](const ADVector& b) { return accelerations(model, p, b); }, Eigen::VectorXd(p.bias));
    const Eigen::MatrixXd fd = finite_difference_jacobian(
        [&](const Eigen::VectorXd& b) { return Eigen::VectorXd(accelerations(model, p, b)); }, Eigen::VectorXd(p.bias));
    expect_matrix_near(analytic, ad, 1e-22, 1e-13, "d nu_dot / db vs autodiff");
    expect_matrix_near(analytic, fd, 1e-15, 1e-6, "d nu_dot / db vs differences");
    // The rest of f does not depend on b.
    const Eigen::MatrixXd whole = autodiff_jacobian(
        [&](const ADVector& b) { return model.state_derivative(p.x, p.u, b).eval(); }, Eigen::VectorXd(p.bias));
    EXPECT_EQ(whole.topRows(3).norm(), 0.0);
    EXPECT_EQ(whole.bottomRows(2).norm(), 0.0);
    // The estimator's scaled form is the same matrix, scaled.
    expect_matrix_near(disturbance_jacobian(model, heading, 0.1), 0.1 * analytic, 1e-24, 1e-15, "scaled");
  }
}

TEST(TemplatedModel, SetMassRecomputesTheInverse) {
  VesselModel model(northern_clipper());
  const Eigen::Matrix3d doubled = 2.0 * model.mass();
  model.set_mass(doubled);
  expect_matrix_near(model.inverse_mass() * doubled, Eigen::Matrix3d::Identity(), 1e-15, 0.0, "M^-1 M");
}

}  // namespace
}  // namespace dockmpc
