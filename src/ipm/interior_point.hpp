// dockmpc's own primal-dual interior-point solver for the scaled docking NLP, in the manner of
// Ipopt (Waechter and Biegler 2006), with the Newton step by RiccatiKkt.
//
// The NLP min f(z) s.t. g_E(z) = b_E, g_L <= g_I(z) <= g_U, z_L <= z <= z_U becomes, with a
// slack s = g_I(z) per inequality row, the barrier problem
//     min f(z) - mu sum ln(bound distances of z and s)   s.t.  g_E(z) = b_E,  g_I(z) - s = 0,
// solved for a decreasing mu (monotone Fiacco-McCormick update, or an adaptive Mehrotra
// probing rule that falls back to it) by Newton steps on the primal-dual equations, a
// fraction-to-the-boundary rule, and Ipopt's filter line search with second-order corrections.
// Inertia correction: delta_w grows as in Ipopt until the Riccati recursion finds every reduced
// block positive definite. No feasibility restoration: when the line search cannot progress,
// the iteration is tried again with the Hessian damped (recover()), and only when that fails too
// the solver stops with kRestorationNeeded and DockingSolver hands the problem to Ipopt.
// Multipliers follow Ipopt's convention: L = f + lambda' g - zL'(z - z_L) - zU'(z_U - z), so an
// active upper-bounded row has lambda >= 0. The convergence test is Ipopt's (tol on the scaled
// overall error, with constr_viol_tol, dual_inf_tol and compl_inf_tol); bounds are relaxed by
// bound_relax_factor as Ipopt does. All storage is sized at construction.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <optional>
#include <vector>

#include "ipm/riccati_kkt.hpp"
#include "nlp/scaled_nlp.hpp"

namespace dockmpc::internal {

enum class BarrierOracle {
  kQualityFunction,  // Ipopt's default: the mu minimising a linearised KKT error (golden section)
  kProbing,          // Mehrotra's sigma = (mu_affine / mu_average)^3
};

struct InteriorPointOptions {
  double tolerance = 1e-8;
  double acceptable_tolerance = 1e-6;
  int acceptable_iterations = 15;
  double constraint_violation_tolerance = 1e-4;
  double dual_infeasibility_tolerance = 1.0;
  double complementarity_tolerance = 1e-4;
  int max_iterations = 500;
  double max_cpu_time = 1e6;  // [s] wall time of the solve
  bool adaptive_barrier = true;
  BarrierOracle barrier_oracle = BarrierOracle::kQualityFunction;
  bool least_squares_multipliers = true;  // cold starts: Ipopt's least-squares lambda
  double barrier_init = 0.1;
  double bound_push = 1e-2, bound_fraction = 1e-2;  // move the start this far inside its bounds
  double multiplier_push = 1.0;                     // smallest starting bound multiplier
  double bound_relax_factor = 1e-8;
  int print_level = 0;
};

enum class InteriorPointStatus {
  kSolved,
  kSolvedAcceptably,
  kMaximumIterations,
  kMaximumTime,
  kRestorationNeeded,   // the line search could not progress (step too small)
  kInertiaFailure,      // no regularisation made the KKT matrix's inertia right
  kEvaluationError,     // a non-finite function value at the start
};

struct InteriorPointStart {
  const double* primal = nullptr;  // scaled z
  // Optional (all or none): multipliers in the convention above.
  const double* constraint_multipliers = nullptr;
  const double* lower_multipliers = nullptr;
  const double* upper_multipliers = nullptr;
  // The last regularisation delta_w of the solve this one continues (0: a fresh search).
  double hessian_perturbation = 0.0;
};

class InteriorPointSolver {
 public:
  explicit InteriorPointSolver(ScaledNlp& nlp);

  InteriorPointStatus solve(const InteriorPointOptions& options, const InteriorPointStart& start);

  // The last iterate (scaled primal, Ipopt's multiplier convention).
  const std::vector<double>& primal() const { return x_; }
  const std::vector<double>& constraint_multipliers() const { return lambda_; }
  const std::vector<double>& lower_multipliers() const { return z_lower_; }
  const std::vector<double>& upper_multipliers() const { return z_upper_; }
  int iterations() const { return iterations_; }
  double barrier() const { return mu_; }
  // The last nonzero regularisation delta_w (InteriorPointStart::hessian_perturbation of a solve that continues this one).
  double hessian_perturbation() const { return last_delta_w_; }
  double evaluation_time_s() const { return evaluation_time_s_; }
  double linear_algebra_time_s() const { return linear_algebra_time_s_; }
  // Regularised factorisations over the last solve (inertia corrections).
  int inertia_corrections() const { return inertia_corrections_; }
  // Iterations whose step came from recover() (the line search had rejected the Newton step).
  int recoveries() const { return recoveries_; }
  // The primal step length alpha of the last iteration (0 before the first).
  double step_size() const { return step_size_; }

  // The barrier KKT matrix at a primal-dual point (scaled z, Ipopt's multipliers), factored by
  // the Riccati recursion, with the slack distances taken from g(z) as the sensitivity does
  // (reduced blocks that are not positive definite factored by LU); false when it is singular. Then kkt().first_gain() and
  // kkt().tangent() give the sensitivity to the initial state.
  bool factor_at(const double* z, const double* lambda, const double* z_lower, const double* z_upper);
  RiccatiKkt& kkt() { return kkt_; }

 private:
  void evaluate_functions(const std::vector<double>& x, std::vector<double>& g, double& f);
  void evaluate_derivatives();
  double barrier_value(const std::vector<double>& x, const std::vector<double>& s, double f) const;
  double infeasibility(const std::vector<double>& g, const std::vector<double>& s) const;
  void errors(double mu, double& dual, double& primal, double& complementarity, double& overall) const;
  bool compute_step(double mu, bool with_step = true);
  void solve_condensed(double mu, const double* soc_constraints);
  double fraction_to_boundary(double tau) const;
  double dual_fraction_to_boundary(double tau) const;
  double directional_derivative(double mu) const;
  void subtract_inequality_transposed(const double* row_weights, double* out) const;
  void add_inequality_product(const double* dz, double* rows) const;
  double average_complementarity() const;
  double probe_barrier(double mu_floor);
  double quality_function_barrier(double mu_floor, double mu_ceiling);
  void store_affine_and_centre();
  void combine_step(double mu);
  void least_squares_multipliers();
  void push_into_bounds(const InteriorPointOptions& options);
  void initialise_duals(const InteriorPointOptions& options, const InteriorPointStart& start);
  void safeguard_bound_multipliers(double mu);
  bool time_up() const;
  // The parts of one solve, in the order they run.
  struct BarrierMode {
    bool free;                    // the oracle's mu (else the monotone update)
    double fixed_mode_reference;  // the overall error when the monotone update took over
    double ceiling;               // the largest mu the quality function may choose
  };
  struct FilterEnvelope {
    double theta_min, theta_max;  // infeasibilities below which the Armijo test applies, above which nothing is accepted
  };
  void relax_bounds(const InteriorPointOptions& options);
  std::optional<InteriorPointStatus> termination(int& acceptable_count, double& overall) const;
  void update_barrier(BarrierMode& mode, double overall);
  bool line_search(double tau, const FilterEnvelope& envelope, double& alpha, bool& f_type);
  bool recover(double tau, const FilterEnvelope& envelope, double& alpha, double& alpha_dual, bool& f_type);
  void take_step(double alpha, double alpha_dual);
  template <class Self, class Visit>
  static void for_each_bound(Self& self, Visit&& visit);

  ScaledNlp& nlp_;
  RiccatiKkt kkt_;
  InteriorPointOptions options_;
  int n_, m_;
  std::vector<double> x_lower_, x_upper_, g_lower_, g_upper_;
  std::vector<int> inequality_;  // the inequality rows
  std::vector<char> is_inequality_;
  // The Jacobian entries of the inequality rows with their row and column, in pattern order: the
  // condensation's products read them as one stream.
  struct InequalityEntry {
    int entry, row, column;
  };
  std::vector<InequalityEntry> inequality_entries_;
  // Iterate.
  std::vector<double> x_, s_, lambda_, z_lower_, z_upper_, v_lower_, v_upper_;
  double f_ = 0.0;
  std::vector<double> g_, gradient_, jacobian_, hessian_;
  // Trial point.
  std::vector<double> x_trial_, s_trial_, g_trial_;
  double f_trial_ = 0.0;
  // Step and its linear algebra.
  std::vector<double> dx_, ds_, dlambda_, dz_lower_, dz_upper_, dv_lower_, dv_upper_;
  std::vector<double> sigma_x_, sigma_rows_, r_x_, r_s_, c_, c_soc_, b_x_, b_c_, jt_, row_weights_;
  // A step's vectors, kept for the affine and centring steps of the quality-function oracle.
  struct StepVectors {
    std::vector<double> dx, ds, dlambda, dz_lower, dz_upper, dv_lower, dv_upper;
    void copy_from(const InteriorPointSolver& s) {
      dx = s.dx_, ds = s.ds_, dlambda = s.dlambda_, dz_lower = s.dz_lower_, dz_upper = s.dz_upper_;
      dv_lower = s.dv_lower_, dv_upper = s.dv_upper_;
    }
    void subtract(const StepVectors& o) {
      for (auto [a, b] : {std::pair{&dx, &o.dx}, {&ds, &o.ds}, {&dlambda, &o.dlambda}, {&dz_lower, &o.dz_lower},
                          {&dz_upper, &o.dz_upper}, {&dv_lower, &o.dv_lower}, {&dv_upper, &o.dv_upper}})
        for (std::size_t i = 0; i < a->size(); ++i) (*a)[i] -= (*b)[i];
    }
  };
  StepVectors affine_, centre_;
  std::vector<double> zero_hessian_;
  std::vector<double> packed_distance_, packed_distance_affine_, packed_distance_centre_, packed_multiplier_,
      packed_multiplier_affine_, packed_multiplier_centre_;
  double delta_w_ = 0.0, last_delta_w_ = 0.0;
  double recovery_damping_ = 0.0;  // the least delta_w of the factorisation (recover())
  int recoveries_ = 0;
  double step_size_ = 0.0;  // alpha of the last step taken
  double mu_ = 0.1;
  int iterations_ = 0, inertia_corrections_ = 0;
  double evaluation_time_s_ = 0.0, linear_algebra_time_s_ = 0.0;
  std::chrono::steady_clock::time_point start_time_;
  std::vector<std::pair<double, double>> filter_, progress_filter_;
};

}  // namespace dockmpc::internal
