#include "dockmpc/model/collocation.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace dockmpc {
namespace {

// p(t) = sum_k a_k t^k with fixed, non-trivial coefficients.
double polynomial(int degree, double t) {
  double value = 0.0;
  for (int k = 0; k <= degree; ++k) value += (0.5 + 0.25 * k) * std::pow(-1.0, k) * std::pow(t, k);
  return value;
}
double polynomial_slope(int degree, double t) {
  double value = 0.0;
  for (int k = 1; k <= degree; ++k) value += (0.5 + 0.25 * k) * std::pow(-1.0, k) * k * std::pow(t, k - 1);
  return value;
}
double polynomial_integral(int degree) {
  double value = 0.0;
  for (int k = 0; k <= degree; ++k) value += (0.5 + 0.25 * k) * std::pow(-1.0, k) / (k + 1);
  return value;
}

class CollocationExactness : public ::testing::TestWithParam<int> {};

TEST_P(CollocationExactness, QuadratureIsExactUpToDegreeTwoDMinusOne) {
  const int d = GetParam();
  const CollocationScheme scheme(d);
  EXPECT_EQ(scheme.quadrature(0), 0.0);
  for (int degree = 0; degree <= 2 * d - 1; ++degree) {
    double sum = 0.0;
    for (int j = 1; j <= d; ++j) sum += scheme.quadrature(j) * polynomial(degree, scheme.point(j));
    EXPECT_NEAR(sum, polynomial_integral(degree), 1e-12) << "d = " << d << ", degree " << degree;
  }
  // Degree 2d misses by Gauss's error term exactly, (d!)^4 / ((2d + 1) ((2d)!)^2) on [0, 1].
  double sum = 0.0;
  for (int j = 1; j <= d; ++j) sum += scheme.quadrature(j) * std::pow(scheme.point(j), 2 * d);
  const double error = std::pow(std::tgamma(d + 1.0), 4) / ((2 * d + 1) * std::pow(std::tgamma(2 * d + 1.0), 2));
  EXPECT_NEAR(1.0 / (2 * d + 1) - sum, error, 1e-3 * error);
}

TEST_P(CollocationExactness, DerivativeAndContinuityAreExactUpToDegreeD) {
  const int d = GetParam();
  const CollocationScheme scheme(d);
  EXPECT_EQ(scheme.point(0), 0.0);
  for (int j = 1; j <= d; ++j) {
    EXPECT_GT(scheme.point(j), scheme.point(j - 1));
    EXPECT_LT(scheme.point(j), 1.0);
  }
  for (int degree = 0; degree <= d; ++degree) {
    for (int j = 0; j <= d; ++j) {
      double slope = 0.0;
      for (int r = 0; r <= d; ++r) slope += scheme.derivative(r, j) * polynomial(degree, scheme.point(r));
      EXPECT_NEAR(slope, polynomial_slope(degree, scheme.point(j)), 1e-10) << "d = " << d << ", j = " << j;
    }
    double end = 0.0;
    for (int r = 0; r <= d; ++r) end += scheme.continuity(r) * polynomial(degree, scheme.point(r));
    EXPECT_NEAR(end, polynomial(degree, 1.0), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Degrees, CollocationExactness, ::testing::Range(1, 10),
                         [](const auto& info) { return "degree_" + std::to_string(info.param); });

TEST(Collocation, KnownGaussPointsForDegreeTwo) {
  const CollocationScheme scheme(2);
  EXPECT_NEAR(scheme.point(1), 0.5 - std::sqrt(3.0) / 6.0, 1e-15);
  EXPECT_NEAR(scheme.point(2), 0.5 + std::sqrt(3.0) / 6.0, 1e-15);
  EXPECT_NEAR(scheme.quadrature(1), 0.5, 1e-15);
}

TEST(Collocation, RejectsDegreesOutOfRange) {
  EXPECT_THROW(CollocationScheme(0), std::invalid_argument);
  EXPECT_THROW(CollocationScheme(10), std::invalid_argument);
}

}  // namespace
}  // namespace dockmpc
