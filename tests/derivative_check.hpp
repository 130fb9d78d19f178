// Oracles for derivative tests: forward-mode autodiff (Eigen's AutoDiffScalar, nested for
// second derivatives) of the same templated code, and central finite differences with step
// cbrt(eps) * max(1, |x_i|); plus a comparison |a - f| <= atol + rtol |f| that names the entry.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>
#include <unsupported/Eigen/AutoDiff>

namespace dockmpc::testing {

using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;
using ADVector = Eigen::Matrix<AD, Eigen::Dynamic, 1>;
using AD2 = Eigen::AutoDiffScalar<ADVector>;
using AD2Vector = Eigen::Matrix<AD2, Eigen::Dynamic, 1>;

inline ADVector seed(const Eigen::VectorXd& x) {
  ADVector seeded(x.size());
  for (int i = 0; i < x.size(); ++i) seeded(i) = AD(x(i), x.size(), i);
  return seeded;
}

inline AD2Vector seed_second(const Eigen::VectorXd& x) {
  const int n = static_cast<int>(x.size());
  AD2Vector seeded(n);
  for (int i = 0; i < n; ++i) {
    ADVector outer = ADVector::Zero(n);
    for (int j = 0; j < n; ++j) outer(j) = AD(0.0, Eigen::VectorXd::Zero(n));
    outer(i) = AD(1.0, Eigen::VectorXd::Zero(n));
    seeded(i) = AD2(AD(x(i), n, i), outer);
  }
  return seeded;
}

// Jacobian of a vector function f(ADVector) -> ADVector (any Eigen vector of AD).
template <class F>
Eigen::MatrixXd autodiff_jacobian(F&& f, const Eigen::VectorXd& x) {
  const auto y = f(seed(x));
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(y.size(), x.size());
  for (int i = 0; i < y.size(); ++i)
    if (y(i).derivatives().size() > 0) jacobian.row(i) = y(i).derivatives().transpose();
  return jacobian;
}

// Hessian of a scalar function f(AD2Vector) -> AD2.
template <class F>
Eigen::MatrixXd autodiff_hessian(F&& f, const Eigen::VectorXd& x) {
  const int n = static_cast<int>(x.size());
  const AD2 y = f(seed_second(x));
  Eigen::MatrixXd hessian = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < y.derivatives().size(); ++i)
    if (y.derivatives()(i).derivatives().size() > 0) hessian.row(i) = y.derivatives()(i).derivatives().transpose();
  return hessian;
}

inline double finite_difference_step(double x) {
  return std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(x));
}

// Central differences of a vector function f(const VectorXd&) -> VectorXd.
template <class F>
Eigen::MatrixXd finite_difference_jacobian(F&& f, const Eigen::VectorXd& x) {
  const Eigen::VectorXd y = f(x);
  Eigen::MatrixXd jacobian(y.size(), x.size());
  Eigen::VectorXd shifted = x;
  for (int i = 0; i < x.size(); ++i) {
    const double step = finite_difference_step(x(i));
    shifted(i) = x(i) + step;
    const Eigen::VectorXd plus = f(shifted);
    shifted(i) = x(i) - step;
    const Eigen::VectorXd minus = f(shifted);
    shifted(i) = x(i);
    jacobian.col(i) = (plus - minus) / (2.0 * step);
  }
  return jacobian;
}

// Checks |actual - expected| <= atol + rtol |expected| entry by entry; reports the first few misses.
inline void expect_matrix_near(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected, double atol,
                               double rtol, const std::string& what) {
  ASSERT_EQ(actual.rows(), expected.rows()) << what;
  ASSERT_EQ(actual.cols(), expected.cols()) << what;
  int misses = 0;
  for (int i = 0; i < actual.rows(); ++i) {
    for (int j = 0; j < actual.cols(); ++j) {
      const double a = actual(i, j), e = expected(i, j);
      if (!(std::abs(a - e) <= atol + rtol * std::abs(e))) {
        if (++misses <= 5) ADD_FAILURE() << what << " (" << i << ", " << j << "): " << a << " vs " << e;
      }
    }
  }
  EXPECT_EQ(misses, 0) << what << ": entries out of tolerance";
}

}  // namespace dockmpc::testing
