// The parametric sensitivity of a docking NLP solution to its initial state, from the KKT system
// at that solution (the approach of sIPOPT and of advanced-step NMPC).
//
// At Ipopt's solution z* of the scaled NLP, with multipliers lambda (constraints) and z_L, z_U
// (bounds), the barrier KKT matrix with the bound multipliers and inequality slacks eliminated
//     [ W + Sigma_x    J^T ]
//     [ J             -D   ]
// is assembled from the exact Hessian of the Lagrangian W and the exact Jacobian J, with
//     Sigma_x = z_L / (z - z_L_bound) + z_U / (z_U_bound - z)     (variable bounds),
//     D_i     = distance_i / multiplier_i                          (inequality rows; 0 for equalities),
// distances measured to the bounds as Ipopt relaxes them (bound_relax_factor). This is the matrix
// of Ipopt's own last Newton step, so no active set has to be guessed: a strongly active bound
// gives a huge Sigma (the variable is held), an inactive one a negligible Sigma (it is free), and
// near a change of the active set the gain blends the two. The initial state enters only the
// initial-condition rows g = z(X00) - x0 / s_x, hence
//     KKT [dz/dx0 ; dlambda/dx0] = [0 ; diag(1 / s_x)]   (in those rows),
// solved for all state columns at once: the derivative of the whole primal solution (every
// state node and control, physical units) with respect to x0, whose U(0) rows are the gain.
//
// The matrix is held in compressed columns whose structure is recorded once, at construction,
// from the one fill routine; later fills write values in the same order. UMFPACK (SuiteSparse)
// factors it: the symbolic analysis once, the numeric factorisation per solution.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <Eigen/UmfPackSupport>
#include <vector>

#include "nlp/scaled_nlp.hpp"

namespace dockmpc::internal {

class KktSensitivity {
 public:
  explicit KktSensitivity(ScaledNlp& nlp);

  // At the scaled solution (z, lambda, z_lower, z_upper as Ipopt reports them, solved with
  // Ipopt's `bound_relax_factor`) fills `primal_derivative` (variables x states, physical
  // units, already sized) with d(primal)/dx0. Returns false, leaving it as it was, when the
  // factorisation fails or the result is not finite.
  bool compute(const double* z, const double* lambda, const double* z_lower, const double* z_upper,
               double bound_relax_factor, Eigen::MatrixXd& primal_derivative);

  // Assembling and numerically factoring the KKT matrix; the solves for all gain columns.
  double factor_time_s() const { return factor_time_s_; }
  double solve_time_s() const { return solve_time_s_; }
  int dimension() const { return static_cast<int>(matrix_.rows()); }
  int nonzeros() const { return static_cast<int>(matrix_.nonZeros()); }

  // The KKT matrix of the last compute() (tests compare it with its definition).
  const Eigen::SparseMatrix<double>& matrix() const { return matrix_; }

 private:
  template <class Sink>
  void fill(Sink& sink) const;
  void update_barrier_terms(const double* z, const double* lambda, const double* z_lower, const double* z_upper,
                            double bound_relax_factor);

  ScaledNlp& nlp_;
  std::vector<double> variable_lower_, variable_upper_, constraint_lower_, constraint_upper_;
  // Values the fill routine reads: Hessian and Jacobian entries in their patterns' order,
  // Sigma_x per variable, D per constraint row, the constraint values.
  std::vector<double> hessian_, jacobian_, bound_diagonal_, constraint_diagonal_, constraint_values_;
  std::vector<int> value_position_;  // fill entry -> index into matrix_'s values
  Eigen::SparseMatrix<double> matrix_;
  Eigen::UmfPackLU<Eigen::SparseMatrix<double>> factorisation_;
  bool analysed_ = false;
  Eigen::MatrixXd right_hand_side_, solution_;
  double factor_time_s_ = 0.0, solve_time_s_ = 0.0;
};

}  // namespace dockmpc::internal
