// Gauss-Legendre collocation on the unit interval.
//
// Points tau_0 = 0 and tau_1..tau_d (the roots of the shifted Legendre polynomial of degree d),
// with the Lagrange basis l_0..l_d over those d + 1 points. The scheme promises, for every
// polynomial p of degree <= d sampled as p_r = p(tau_r):
//   sum_r derivative(r, j) p_r = p'(tau_j)            (derivative matrix, j = 0..d)
//   sum_r continuity(r)    p_r = p(1)                 (end-point interpolation)
// and, for every polynomial q of degree <= 2d - 1:
//   sum_j quadrature(j) q(tau_j) = integral_0^1 q     (quadrature(0) = 0: Gauss points only)
// Everything is computed in code for any degree 1..kMaxCollocationDegree.
#pragma once

#include <Eigen/Core>

namespace dockmpc {

inline constexpr int kMaxCollocationDegree = 9;

class CollocationScheme {
 public:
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

}  // namespace dockmpc
