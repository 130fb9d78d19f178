// The boundary between DockingSolver and the solvers of its scaled NLP (in the manner of Drake's
// SolverInterface): a backend starts from a scaled guess, solves, and leaves its final iterate
// for DockingSolver to read. DockingSolver keeps what both share: the NLP, the guess's checks,
// physical units, the hand-over from one backend to the other and the sensitivity. Only
// src/ipopt/ includes Ipopt's headers.
#pragma once

#include "dockmpc/solver.hpp"

namespace dockmpc::internal {

struct BackendStart {
  const double* primal = nullptr;  // scaled, the NLP's variable order
  // Optional, all three or none (a warm start): multipliers in Ipopt's convention (solver.hpp).
  const double* constraint_multipliers = nullptr;
  const double* lower_multipliers = nullptr;
  const double* upper_multipliers = nullptr;
  double barrier = 0.0;  // InitialGuess::barrier: > 0 a warm start at this mu, 0 a cold start
  double hessian_perturbation = 0.0;  // InitialGuess::hessian_perturbation
  // This solve continues another backend's failed one from the same guess, whose barrier is
  // where that one failed: a backend's own start options stay as the user gave them.
  bool hand_over = false;

  bool with_multipliers() const { return constraint_multipliers && lower_multipliers && upper_multipliers; }
};

struct BackendEnd {
  SolveStatus status = SolveStatus::kNotSolved;
  const char* detail = "Not_Solved";  // SolveResult::detail
  int iterations = 0;
  int damped_steps = 0;  // SolveResult::damped_steps
  double solve_time_s = 0.0;
  double callback_time_s = 0.0;
  double barrier = 0.0;
  double hessian_perturbation = 0.0;  // SolveResult::hessian_perturbation
  double step_size = 0.0;             // SolveResult::step_size
  // The final iterate (scaled primal, Ipopt's multiplier convention), valid until the next
  // solve; all null when the solver returned none.
  const double* primal = nullptr;
  const double* constraint_multipliers = nullptr;
  const double* lower_multipliers = nullptr;
  const double* upper_multipliers = nullptr;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual SolverBackend kind() const = 0;
  // Never throws for a numerical failure: the status says what happened.
  virtual BackendEnd solve(const BackendStart& start) = 0;
  // Iteration and wall-time limits of the following solves.
  virtual void set_limits(int max_iterations, double max_cpu_time) = 0;
};

}  // namespace dockmpc::internal
