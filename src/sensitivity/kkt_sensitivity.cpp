#include "sensitivity/kkt_sensitivity.hpp"

#include "sensitivity/solution_barrier_terms.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace dockmpc::internal {
namespace {

// The smallest multiplier an inequality row's D is divided by: a row with a zero multiplier
// gets D = distance / 1e-20, i.e. it leaves the variables free.
constexpr double kSmallestMultiplier = 1e-20;

struct RecordingSink {
  std::vector<Eigen::Triplet<double>>* entries;
  void operator()(int row, int col, double) { entries->emplace_back(row, col, 0.0); }
};

// Adds each value into the matrix entry recorded for its place in the fill order (the Hessian
// diagonal and Sigma_x land on the same entry).
struct AccumulatingSink {
  double* values;
  const int* position;
  int count = 0;
  void operator()(int, int, double value) { values[position[count++]] += value; }
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

KktSensitivity::KktSensitivity(ScaledNlp& nlp) : nlp_(nlp) {
  const int n = nlp.variable_count(), m = nlp.constraint_count();
  variable_lower_.resize(n);
  variable_upper_.resize(n);
  constraint_lower_.resize(m);
  constraint_upper_.resize(m);
  nlp.bounds(variable_lower_.data(), variable_upper_.data(), constraint_lower_.data(), constraint_upper_.data());
  hessian_.assign(nlp.hessian_pattern().size(), 0.0);
  jacobian_.assign(nlp.jacobian_pattern().size(), 0.0);
  bound_diagonal_.assign(n, 0.0);
  constraint_diagonal_.assign(m, 0.0);
  constraint_values_.assign(m, 0.0);

  std::vector<Eigen::Triplet<double>> entries;
  RecordingSink recorder{&entries};
  fill(recorder);
  matrix_.resize(n + m, n + m);
  matrix_.setFromTriplets(entries.begin(), entries.end());
  matrix_.makeCompressed();
  value_position_.resize(entries.size());
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const int col = entries[e].col();
    const int* first = matrix_.innerIndexPtr() + matrix_.outerIndexPtr()[col];
    const int* last = matrix_.innerIndexPtr() + matrix_.outerIndexPtr()[col + 1];
    value_position_[e] = static_cast<int>(std::lower_bound(first, last, entries[e].row()) - matrix_.innerIndexPtr());
  }

  // d(KKT conditions)/dx0: only the initial-condition rows z(X00) - x0 / s_x depend on x0.
  const NlpLayout& layout = nlp.nlp().layout();
  right_hand_side_ = Eigen::MatrixXd::Zero(n + m, layout.state_size());
  for (int j = 0; j < layout.state_size(); ++j)
    right_hand_side_(n + layout.initial_condition() + j, j) = 1.0 / nlp.variable_scale()[layout.initial_state() + j];
  solution_ = Eigen::MatrixXd::Zero(n + m, layout.state_size());
  // The solves need no iterative refinement: measured against re-solved finite differences the
  // gain is as accurate without it (2e-4), and each solve is six times cheaper.
  factorisation_.umfpackControl()(UMFPACK_IRSTEP) = 0;
}

// Every structural entry, every time: the Hessian (both triangles), Sigma_x on the diagonal,
// the Jacobian and its transpose, -D on the constraint diagonal (zero for equality rows).
template <class Sink>
void KktSensitivity::fill(Sink& sink) const {
  const int n = nlp_.variable_count(), m = nlp_.constraint_count();
  const SparsityPattern& hessian = nlp_.hessian_pattern();
  for (int e = 0; e < hessian.size(); ++e) {
    sink(hessian.rows[e], hessian.cols[e], hessian_[e]);
    if (hessian.rows[e] != hessian.cols[e]) sink(hessian.cols[e], hessian.rows[e], hessian_[e]);
  }
  for (int i = 0; i < n; ++i) sink(i, i, bound_diagonal_[i]);
  const SparsityPattern& jacobian = nlp_.jacobian_pattern();
  for (int e = 0; e < jacobian.size(); ++e) {
    sink(n + jacobian.rows[e], jacobian.cols[e], jacobian_[e]);
    sink(jacobian.cols[e], n + jacobian.rows[e], jacobian_[e]);
  }
  for (int i = 0; i < m; ++i) sink(n + i, n + i, -constraint_diagonal_[i]);
}

void KktSensitivity::update_barrier_terms(const double* z, const double* lambda, const double* z_lower,
                                          const double* z_upper, double bound_relax_factor) {
  const int m = nlp_.constraint_count();
  // The bounds as they are now: they follow the initial state and the thrusters' status.
  nlp_.bounds(variable_lower_.data(), variable_upper_.data(), constraint_lower_.data(), constraint_upper_.data());
  solution_barrier_terms(nlp_.variable_count(), m, z, constraint_values_.data(), lambda, z_lower, z_upper,
                         variable_lower_.data(), variable_upper_.data(), constraint_lower_.data(),
                         constraint_upper_.data(), bound_relax_factor, bound_diagonal_.data(),
                         constraint_diagonal_.data());
  // D = 1 / sigma on inequality rows (a zero multiplier leaves the row free), 0 on equalities.
  for (int i = 0; i < m; ++i)
    constraint_diagonal_[i] = constraint_lower_[i] == constraint_upper_[i]
                                  ? 0.0
                                  : 1.0 / std::max(constraint_diagonal_[i], kSmallestMultiplier);
}

bool KktSensitivity::compute(const double* z, const double* lambda, const double* z_lower, const double* z_upper,
                             double bound_relax_factor, Eigen::MatrixXd& primal_derivative) {
  const auto start = std::chrono::steady_clock::now();
  nlp_.set_point(z);
  if (!nlp_.jacobian_values(jacobian_.data()) || !nlp_.hessian_values(1.0, lambda, hessian_.data())) return false;
  nlp_.constraints(constraint_values_.data());
  update_barrier_terms(z, lambda, z_lower, z_upper, bound_relax_factor);
  std::fill(matrix_.valuePtr(), matrix_.valuePtr() + matrix_.nonZeros(), 0.0);
  AccumulatingSink writer{matrix_.valuePtr(), value_position_.data()};
  fill(writer);
  if (!analysed_) {
    factorisation_.analyzePattern(matrix_);
    analysed_ = factorisation_.info() == Eigen::Success;
  }
  if (analysed_) factorisation_.factorize(matrix_);
  factor_time_s_ = seconds_since(start);
  if (!analysed_ || factorisation_.info() != Eigen::Success) return false;

  const auto solve_start = std::chrono::steady_clock::now();
  solution_ = factorisation_.solve(right_hand_side_);
  solve_time_s_ = seconds_since(solve_start);
  if (factorisation_.info() != Eigen::Success) return false;

  const auto primal_rows = solution_.topRows(nlp_.variable_count());
  if (!primal_rows.allFinite()) return false;
  const Eigen::Map<const Eigen::VectorXd> scale(nlp_.variable_scale().data(), nlp_.variable_count());
  primal_derivative = scale.asDiagonal() * primal_rows;
  return true;
}

}  // namespace dockmpc::internal
