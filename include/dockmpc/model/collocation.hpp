// Gauss-Legendre collocation on the unit interval.
//
// Points tau_0 = 0 and tau_1..tau_d (the roots of the shifted Legendre polynomial of degree d),
// with the Lagrange basis l_0..l_d over those d + 1 points. The scheme promises, for every
// polynomial p of degree <= d sampled as p_r = p(tau_r):
//   sum_r derivative(r, j) p_r = p'(tau_j)            (derivative matrix, j = 0..d)
//   sum_r continuity(r)    p_r = p(1)                 (end-point interpolation)
// and, for every polynomial q of degree <= 2d - 1:
//   sum_j quadrature(j) q(tau_j) = integral_0^1 q     (quadrature(0) = 0: Gauss points only)
// Everything is computed in code for any degree 1..kMaxCollocationDegree. Header-only
// (dockmpc::model).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace dockmpc {

inline constexpr int kMaxCollocationDegree = 9;

class CollocationScheme {
 public:
  // Throws std::invalid_argument for a degree outside 1..kMaxCollocationDegree.
  explicit CollocationScheme(int degree);

  int degree() const { return degree_; }
  double point(int r) const { return points_(r); }           // tau_r, r = 0..d
  double derivative(int r, int j) const { return derivative_(r, j); }  // l_r'(tau_j)
  double continuity(int r) const { return continuity_(r); }  // l_r(1)
  double quadrature(int j) const { return quadrature_(j); }  // integral of l_j over [0, 1]
  // Value of the Lagrange basis l_r at any tau (used to re-sample a trajectory).
  double basis(int r, double tau) const;

 private:
  int degree_;
  Eigen::VectorXd points_;
  Eigen::MatrixXd derivative_;
  Eigen::VectorXd continuity_;
  Eigen::VectorXd quadrature_;
};

namespace internal {

// Legendre polynomial P_n(x) on [-1, 1] and its derivative, by the three-term recurrence.
inline void legendre(int n, double x, double& value, double& slope) {
  double previous = 1.0, current = x;
  if (n == 0) {
    value = 1.0;
    slope = 0.0;
    return;
  }
  for (int k = 2; k <= n; ++k) {
    const double next = ((2.0 * k - 1.0) * x * current - (k - 1.0) * previous) / k;
    previous = current;
    current = next;
  }
  value = current;
  slope = n * (x * current - previous) / (x * x - 1.0);
}

}  // namespace internal

inline CollocationScheme::CollocationScheme(int degree) : degree_(degree) {
  if (degree < 1 || degree > kMaxCollocationDegree) {
    throw std::invalid_argument("collocation degree must be in 1.." +
                                std::to_string(kMaxCollocationDegree) + ", got " +
                                std::to_string(degree));
  }
  const int d = degree;
  points_ = Eigen::VectorXd::Zero(d + 1);
  quadrature_ = Eigen::VectorXd::Zero(d + 1);
  // Newton's method on P_d from the Chebyshev-like first guess; roots come out descending on
  // [-1, 1], so they are stored reversed to ascend on [0, 1].
  for (int i = 1; i <= d; ++i) {
    double x = std::cos(std::numbers::pi * (i - 0.25) / (d + 0.5));
    double value = 0.0, slope = 0.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      internal::legendre(d, x, value, slope);
      const double step = value / slope;
      x -= step;
      if (std::abs(step) < 1e-16) break;
    }
    internal::legendre(d, x, value, slope);
    const int r = d + 1 - i;
    points_(r) = 0.5 * (1.0 + x);
    quadrature_(r) = 1.0 / ((1.0 - x * x) * slope * slope);  // 2 / (...) on [-1, 1], halved
  }

  // Barycentric weights give the differentiation matrix without forming polynomials.
  Eigen::VectorXd weights = Eigen::VectorXd::Ones(d + 1);
  for (int r = 0; r <= d; ++r)
    for (int s = 0; s <= d; ++s)
      if (s != r) weights(r) /= (points_(r) - points_(s));
  derivative_ = Eigen::MatrixXd::Zero(d + 1, d + 1);
  for (int j = 0; j <= d; ++j) {
    double diagonal = 0.0;
    for (int r = 0; r <= d; ++r) {
      if (r == j) continue;
      derivative_(r, j) = (weights(r) / weights(j)) / (points_(j) - points_(r));
      diagonal -= derivative_(r, j);
    }
    derivative_(j, j) = diagonal;
  }
  continuity_ = Eigen::VectorXd::Zero(d + 1);
  for (int r = 0; r <= d; ++r) continuity_(r) = basis(r, 1.0);
}

inline double CollocationScheme::basis(int r, double tau) const {
  double value = 1.0;
  for (int s = 0; s <= degree_; ++s)
    if (s != r) value *= (tau - points_(s)) / (points_(r) - points_(s));
  return value;
}

}  // namespace dockmpc
