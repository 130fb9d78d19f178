// One optimal docking trajectory: the direct-collocation NLP of a DockingProblem solved by Ipopt.
//
// A DockingSolver is built once per problem (validation, the NLP's sparsity, Ipopt's set-up) and
// then solved from any initial state [x, y, psi, u, v, r, alpha...] (SI units, radians), from the
// trivial guess or from a supplied primal (and optionally dual) starting point. solve() never
// throws for a numerical failure: the status says what happened.
//
// Primal vectors are in physical units in the NLP's variable order (docs/formulation.md); the
// multipliers are those of the scaled NLP that Ipopt sees, for handing back as a warm start.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>

#include "dockmpc/problem.hpp"

namespace dockmpc {

// Characteristic magnitudes: variables are divided by them, so that Ipopt sees order-one numbers.
struct Scaling {
  double position = 100.0;  // [m] x, y and the spatial constraint rows
  double heading = 1.0;     // [rad]
  double speed = 3.0;       // [m/s] u, v
  double yaw_rate = 0.02;   // [rad/s]
  double angle = 1.0;       // [rad] azimuth angles
  // Multiplies the objective; 0 means 1 / (T (Q_x + Q_y) position^2), the cost of holding
  // the vessel one position scale off the dock for the whole horizon.
  double objective = 0.0;
};

struct SolverOptions {
  double tolerance = 1e-8;         // Ipopt's tol (scaled NLP)
  int max_iterations = 500;
  double max_cpu_time = 1e6;       // [s]
  int print_level = 0;             // Ipopt's print_level
  Scaling scaling;
  // Any other Ipopt option, passed through by name.
  std::map<std::string, std::string> ipopt_string_options;
  std::map<std::string, int> ipopt_integer_options;
  std::map<std::string, double> ipopt_numeric_options;

  bool IsValid(std::string* error) const;
};

// Samples of a solution on the time grid: the state nodes (interval starts, collocation points,
// the final node) and, per node, the control of the interval it lies in (the last interval's
// for the final node).
struct Trajectory {
  Eigen::VectorXd time;     // [s] from the start of the horizon
  Eigen::MatrixXd states;   // one row per node
  Eigen::MatrixXd controls; // one row per node
};

struct NlpSize {
  int variables = 0;
  int constraints = 0;
  int jacobian_nonzeros = 0;
  int hessian_nonzeros = 0;
};

struct InitialGuess {
  Eigen::VectorXd primal;  // physical units, NLP order
  // Optional: all three, from a previous SolveResult, turn on Ipopt's warm_start_init_point.
  Eigen::VectorXd constraint_multipliers;
  Eigen::VectorXd lower_bound_multipliers;
  Eigen::VectorXd upper_bound_multipliers;
};

struct SolveResult {
  std::string status = "Not_Solved";  // Ipopt's name of its return status, e.g. Solve_Succeeded
  int iterations = 0;
  double objective = 0.0;         // the cost of PROBLEM.md section 2, physical units
  double solve_time_s = 0.0;      // wall time of the whole solve
  double callback_time_s = 0.0;   // of which in dockmpc's function and derivative evaluations
  Eigen::VectorXd primal;
  Eigen::VectorXd constraint_multipliers;
  Eigen::VectorXd lower_bound_multipliers;
  Eigen::VectorXd upper_bound_multipliers;
  Trajectory trajectory;

  bool succeeded() const { return status == "Solve_Succeeded" || status == "Solved_To_Acceptable_Level"; }
};

// How the first control of a solution changes with the initial state, from the KKT system at
// that solution (docs/formulation.md, "Sensitivity"): the gain of the feedback
// u = U(0) + gain (x_measured - x0).
struct Sensitivity {
  Eigen::MatrixXd gain;         // dU(0)/dx0: one row per control, one column per state (SI units)
  // d(primal)/dx0: the whole solution's derivative, one row per NLP variable (physical units,
  // NLP order), one column per state (the tangential predictor of the whole plan); gain is its
  // U(0) rows.
  Eigen::MatrixXd primal_derivative;
  double factor_time_s = 0.0;   // assembling and numerically factoring the KKT matrix (UMFPACK)
  double solve_time_s = 0.0;    // the solves for primal_derivative, one per state (gain included)
  int kkt_dimension = 0;
  int kkt_nonzeros = 0;
};

class DockingSolver {
 public:
  // Throws std::invalid_argument naming the field for a bad problem or options.
  explicit DockingSolver(const DockingProblem& problem, const SolverOptions& options = {});
  ~DockingSolver();
  DockingSolver(const DockingSolver&) = delete;
  DockingSolver& operator=(const DockingSolver&) = delete;

  SolveResult solve(const Eigen::VectorXd& initial_state);
  SolveResult solve(const Eigen::VectorXd& initial_state, const InitialGuess& guess);

  // Every state node equal to the initial state, every control zero (PROBLEM.md section 7).
  Eigen::VectorXd trivial_guess(const Eigen::VectorXd& initial_state) const;
  // A previous solution shifted forward by `delta` seconds (docs/formulation.md, warm start),
  // with X(0,0) set to `initial_state`; with_duals also shifts the multipliers.
  InitialGuess shifted_guess(const SolveResult& previous, double delta, const Eigen::VectorXd& initial_state,
                             bool with_duals) const;
  // Fills `sensitivity` for `solution`, a result of this solver's last successful solve() (the
  // KKT matrix is evaluated at its primal-dual point). Returns false, leaving the gain as it
  // was, when the solution does not fit this solver or the KKT matrix cannot be factored.
  // The gain's storage is allocated on the first call only.
  bool sensitivity(const SolveResult& solution, Sensitivity& sensitivity);

  // The state of a solution at `time` [s] from its start (its collocation polynomials; the
  // final state beyond the horizon), written into `state` (state_size() entries, not resized).
  void state_at(const SolveResult& solution, double time, Eigen::Ref<Eigen::VectorXd> state) const;

  NlpSize size() const;
  int state_size() const;
  int control_size() const;

  // Changes Ipopt options between solves (e.g. an iteration limit for one step).
  void set_ipopt_option(const std::string& name, const std::string& value);
  void set_ipopt_option(const std::string& name, int value);
  void set_ipopt_option(const std::string& name, double value);

 private:
  struct Implementation;
  std::unique_ptr<Implementation> implementation_;
};

}  // namespace dockmpc
