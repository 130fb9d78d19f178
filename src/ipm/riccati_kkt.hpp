// The Newton step of the structured interior-point solver: the condensed KKT system
//     [ H    J_E^T ] [ dz      ]   [ b_z ]
//     [ J_E  0     ] [ dlambda ] = [ b_E ],   H = W + diag(sigma_z) + delta I + J_I^T diag(sigma_I) J_I,
// solved by a Riccati recursion over the stages of StageMap (docs/formulation.md, "Structured
// interior-point solver"). W is the Hessian of the Lagrangian (scaled NLP, its pattern's order),
// J_E the equality rows' Jacobian (initial condition, collocation, continuity), J_I the
// inequality rows', sigma_z the bound barrier diagonal, sigma_I the inequality rows' condensed
// slack barrier. Per stage, the collocation states are eliminated through their square
// collocation block, then the backward sweep factors R_k + B_k^T P_{k+1} B_k by Cholesky. That
// every such block is positive definite is exactly the condition that the KKT matrix has the
// inertia (n, m_E, 0) Ipopt asks for, so a failed Cholesky is the inertia test.
//
// factor() works on the matrices only; solve() then takes any right-hand side (the Newton step,
// second-order corrections, the sensitivity) and refines its solution iteratively against the
// residual of the stage blocks. All blocks are sized at construction.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <vector>

#include "ipm/stage_map.hpp"

namespace dockmpc::internal {

class RiccatiKkt {
 public:
  enum class Factorisation { kOk, kNotPositiveDefinite, kSingular };

  explicit RiccatiKkt(const ScaledNlp& nlp);
  // assemble() writes through pointers into the stage blocks, so the object stays where it is built.
  RiccatiKkt(const RiccatiKkt&) = delete;
  RiccatiKkt& operator=(const RiccatiKkt&) = delete;

  const StageMap& map() const { return map_; }

  // hessian: W's values (lower triangle, pattern order); jacobian: all rows' values (pattern
  // order); sigma_z: one per variable; sigma_rows: one per constraint row (read on inequality rows).
  // With definite = false an R^_k that is not positive definite is factored by LU instead (for
  // the sensitivity, which needs a solve, not the inertia); kSingular if it is singular.
  Factorisation factor(const double* hessian, const double* jacobian, const double* sigma_z, const double* sigma_rows,
                       double delta, bool definite = true);
  // Solves with the last factorisation; b_E is read and dlambda written on the equality rows
  // only (inequality rows of dlambda are set to zero).
  void solve(const double* b_z, const double* b_E, double* dz, double* dlambda);
  // d(primal)/d(s_0) (scaled): the forward sweep from ds_0 with every other right-hand side zero.
  void tangent(const Eigen::Ref<const Eigen::VectorXd>& ds0, double* dz);
  // dv_0/ds_0 of the first stage (free variables of stage 0 x state, scaled): U(0)'s rows first.
  const Eigen::MatrixXd& first_gain() const { return stages_[0].K; }

 private:
  // One stage's blocks, w = [y | e] with y = [s | v]: the collocation states are e = -(e0 + E_y y).
  struct Stage {
    StageDimensions dim;
    Eigen::MatrixXd H, G, F, E;   // stage Hessian; collocation rows; continuity rows; continuity on s_{k+1}
    std::vector<int> hessian_structure;  // positions in H that an assembly writes
    // The structural nonzeros of H's and F's collocation-state columns, row by row (CSR: row r's
    // columns e are [start[r], start[r+1]) of columns): H is about 15 % full (H_se = 0, H_ee
    // block-diagonal), F holds one entry per collocation point and state.
    std::vector<int> h_coupling_start, h_coupling_columns, f_coupling_start, f_coupling_columns;
    std::vector<double> coupling_values;  // scratch: the longest such row's values
    Eigen::PartialPivLU<Eigen::MatrixXd> collocation_lu, next_state_lu;
    Eigen::MatrixXd Ey;           // G_e^-1 G_y
    Eigen::MatrixXd HT, FT;       // H T and F T, T = [I; -E_y]
    Eigen::MatrixXd reduced;      // T' H T over y
    Eigen::MatrixXd A, B;         // s_{k+1} = A s + B v + b
    Eigen::MatrixXd PA, PB, Q, S, R, K, P;
    Eigen::LLT<Eigen::MatrixXd> R_cholesky;
    Eigen::PartialPivLU<Eigen::MatrixXd> R_lu;
    bool indefinite = false;  // R^_k factored by R_lu
    // collocation_lu, Ey, FT, next_state_lu, A and B are those of the equality rows now in G, F, E.
    bool eliminated = false;
    // Vectors of one solve.
    Eigen::VectorXd r, rc, rd, e0, g, b, kvec, p, pi, w, rho, lc, ld, scratch, transposed_scratch;
    // The right-hand side as given and the solution being refined.
    Eigen::VectorXd r0, rc0, rd0, w_sum, lc_sum, ld_sum;
  };

  void assemble(const double* hessian, const double* jacobian, const double* sigma_z, const double* sigma_rows,
                double delta);

  void scatter_primal(double* dz) const;
  void forward(bool affine);
  void sweep();  // backward, forward and multiplier sweeps for the stage right-hand sides

  StageMap map_;
  int variable_count_, row_count_;
  std::vector<Stage> stages_;
  Eigen::MatrixXd initial_;  // J_ic on s_0
  Eigen::PartialPivLU<Eigen::MatrixXd> initial_lu_;
  Eigen::VectorXd r_initial_, lambda_initial_, r_initial0_, lambda_initial_sum_;
  // Where assemble() writes, recorded once from the stage map (the blocks never move): each
  // equality Jacobian entry's place in J_ic, G, F or E; each Hessian entry's place in H and, off
  // the diagonal, its mirror (nullptr on it); each variable's diagonal entry in H.
  struct JacobianTarget {
    double* place;
    int entry;
  };
  struct HessianTarget {
    double *place, *mirror;
  };
  std::vector<JacobianTarget> jacobian_targets_;
  std::vector<HessianTarget> hessian_targets_;
  std::vector<double*> diagonal_targets_;
  // Runs of consecutive inequality rows that touch the same columns of one stage (a spatial
  // node's rows: every vertex against every face), condensed together through a small dense
  // block instead of row by row into the stage Hessian.
  struct CondensationGroup {
    int stage;
    int first_column, columns;  // local columns: group_columns_[first_column + a]
    int first_row, rows;        // inequality indices first_row .. first_row + rows - 1
    // Row r's Jacobian entry for column a: group_entries_[first_entry + r * columns + a].
    int first_entry;
    bool repeats_a_column;  // a row with two entries in one column: added straight into H
  };
  std::vector<CondensationGroup> groups_;
  std::vector<int> group_columns_, group_entries_;
  std::vector<double> group_block_;  // scratch: the largest group's columns^2
  std::vector<double> group_values_, group_scaled_;  // scratch: the most entries of one group
};

}  // namespace dockmpc::internal
