// One optimal docking trajectory: the direct-collocation NLP of a DockingProblem solved by one
// of two backends on the same scaled NLP: dockmpc's structured interior-point solver (a Riccati
// recursion over the collocation intervals, SolverBackend::kRiccati, the default) or Ipopt with
// MUMPS (SolverBackend::kIpopt, the reference, and the fallback the Riccati backend hands over
// to when its line search cannot progress).
//
// A DockingSolver is built once per problem (validation, the NLP's sparsity, its backend's
// set-up, and Ipopt's too where it is the hand-over target) and then solved from any initial state [x, y, psi, u, v, r, alpha...] (SI units,
// radians), from the trivial guess or from a supplied primal (and optionally dual) starting
// point. solve() never throws for a numerical failure: the status says what happened. The dock
// heading is taken on the branch psi_d + 2 pi k nearest the guess's final heading: from the
// trivial guess the vessel turns the short way, and a warm start keeps its plan's direction.
//
// Primal vectors are in physical units in the NLP's variable order (docs/formulation.md); the
// multipliers are those of the scaled NLP, in one convention for both backends (Ipopt's):
// L = sigma f + lambda' g - z_L' (z - z_lower) - z_U' (z_upper - z), so a row or bound that holds
// from above has a positive multiplier. They are for handing back as a warm start.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "dockmpc/problem.hpp"
#include "dockmpc/region.hpp"
#include "dockmpc/scaling.hpp"

namespace dockmpc {

enum class SolverBackend {
  kRiccati,  // dockmpc's interior-point solver with the Riccati recursion over the intervals
  kIpopt,    // Ipopt 3.11 with MUMPS
};
const char* to_string(SolverBackend backend);

// Options of the Riccati backend (docs/formulation.md, "Structured interior-point solver").
struct RiccatiOptions {
  double barrier_init = 0.1;      // mu of a cold start
  bool adaptive_barrier = true;   // an oracle's mu, with Ipopt's fall-back to the monotone update
  // The adaptive update's oracle: Ipopt's quality function (the mu minimising a linearised KKT
  // error), or Mehrotra's probing rule (measured: 141 instead of 92-112 iterations cold).
  bool probing_oracle = false;
  bool hand_over_to_ipopt = true; // when its line search cannot progress, Ipopt solves from the same guess
};

struct SolverOptions {
  SolverBackend backend = SolverBackend::kRiccati;
  double tolerance = 1e-8;         // Ipopt's tol: the overall scaled KKT error, for both backends
  int max_iterations = 500;
  double max_cpu_time = 1e6;       // [s]
  int print_level = 0;             // Ipopt's print_level; > 0 prints the Riccati backend's iterations, 2 also each step's length and largest component
  Scaling scaling;
  RiccatiOptions riccati;
  // Any other Ipopt option, passed through by name (the constructor refuses one Ipopt refuses;
  // without Ipopt, see set_ipopt_option, they are not read).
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
  // Optional: all three, from a previous SolveResult, make a warm start (Ipopt's
  // warm_start_init_point; the Riccati backend starts from them).
  Eigen::VectorXd constraint_multipliers;
  Eigen::VectorXd lower_bound_multipliers;
  Eigen::VectorXd upper_bound_multipliers;
  // Where the start lies, for either backend: > 0, a warm start at this barrier parameter, the
  // start moved this far inside its bounds and no bound multiplier smaller (the Riccati
  // backend's mu and pushes; Ipopt's mu_init and warm_start_*_bound_push, and without
  // multipliers bound_push and bound_frac); 0, a cold start (the Riccati backend's
  // RiccatiOptions::barrier_init; Ipopt's values of those options: its defaults or the user's).
  // An Ipopt hand-over leaves Ipopt's start options as the user gave them, whatever the guess says.
  double barrier = 0.0;
  // Riccati backend: the Hessian regularisation delta_w its inertia correction starts from. > 0:
  // the last one of the solve this one continues (SolveResult::hessian_perturbation), as Ipopt
  // carries it from one iteration to the next, so that a plan improved a Newton step per sample
  // is regularised as one long solve would be; 0: a fresh search (1e-4, then 100 times larger
  // until the factorisation has the right inertia). Ipopt ignores it.
  double hessian_perturbation = 0.0;
  // The length of the first collocation interval [s]; 0 is the uniform T / N. A receding horizon
  // on a fixed grid shortens it by each sample (shifted_guess with fixed_grid).
  double first_interval_s = 0.0;
};

// How a solve ended, for either backend. The names (to_string) are Ipopt's where they mean the same.
enum class SolveStatus {
  kNotSolved,
  kSolved,                  // Solve_Succeeded
  kSolvedAcceptably,        // Solved_To_Acceptable_Level
  kMaximumIterations,       // Maximum_Iterations_Exceeded
  kMaximumTime,             // Maximum_CpuTime_Exceeded
  kInfeasible,              // Infeasible_Problem_Detected
  kNoProgress,              // Restoration_Failed / Search_Direction_Becomes_Too_Small
  kInvalidInput,            // Invalid_Initial_State / Invalid_Initial_Guess
  kFailed,                  // any other error of the linear algebra or the evaluations
};
const char* to_string(SolveStatus status);

struct SolveResult {
  SolveStatus status = SolveStatus::kNotSolved;  // how it ended
  // The backend's own word for it: Ipopt's return status, or the Riccati backend's reason in
  // Ipopt's terms ("Restoration_Needed" where status says kNoProgress), or what the caller was
  // refused ("Invalid_Initial_State"). For messages and logs; decisions use status.
  std::string detail = "Not_Solved";
  SolverBackend backend = SolverBackend::kRiccati;  // the solver that produced this result
  bool handed_over = false;       // the Riccati backend gave up and Ipopt solved from the same guess
  int iterations = 0;             // of the solver that produced the result (both, with a hand-over)
  // Riccati backend: iterations whose step was taken with the Hessian damped after the line
  // search had found none (docs/formulation.md, "Barrier update, line search, convergence").
  int damped_steps = 0;
  double objective = 0.0;         // the cost of PROBLEM.md section 2, physical units
  double spatial_slack_m = 0.0;   // the largest spatial slack [m]: how far the plan lets S_b out of its regions
  // The largest violation of a constraint's bounds (dynamics, continuity, the initial state),
  // in the scaled NLP's units (docs/formulation.md, "Scaling"): at a solution below the solver's
  // tolerance; a real-time iterate's says how far its plan is from the dynamics.
  double constraint_violation = 0.0;
  double solve_time_s = 0.0;      // wall time of the whole solve
  double callback_time_s = 0.0;   // of which in dockmpc's function and derivative evaluations
  double barrier = 0.0;           // the barrier parameter mu at the end
  // Riccati backend: the last nonzero Hessian regularisation delta_w of the solve (0: none was
  // needed, or the Ipopt backend), for InitialGuess::hessian_perturbation.
  double hessian_perturbation = 0.0;
  // The primal step length alpha of the solve's last iteration (Ipopt's alpha_pr; 0: none
  // taken); a real-time iterate's says whether its Newton step was cut short.
  double step_size = 0.0;
  double first_interval_s = 0.0;  // [s] the grid it was solved on: the first interval's length
  Eigen::VectorXd primal;
  Eigen::VectorXd constraint_multipliers;
  Eigen::VectorXd lower_bound_multipliers;
  Eigen::VectorXd upper_bound_multipliers;
  Trajectory trajectory;

  bool succeeded() const { return status == SolveStatus::kSolved || status == SolveStatus::kSolvedAcceptably; }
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
  // Assembling and numerically factoring the KKT matrix (UMFPACK with Ipopt, the Riccati
  // recursion with the Riccati backend).
  double factor_time_s = 0.0;
  double solve_time_s = 0.0;    // the solves for primal_derivative, one per state (gain included)
  int kkt_dimension = 0;
  int kkt_nonzeros = 0;
};

namespace internal {
class NlpLayout;
}

// A solution's variables by name: X(k, j), the state of interval k at its point j (0 its start,
// 1..d its collocation points; X(N, 0) the final state), and U(k), the control held over interval
// k (docs/formulation.md). The way outside the solver to read SolveResult::primal, so that no
// index formula lives outside the NLP's layout. Every index is checked (std::out_of_range names
// it). A view of the vector it was made from: valid while that lives and keeps its size.
class SolutionView {
 public:
  int intervals() const;  // N
  int degree() const;     // d
  Eigen::Map<const Eigen::VectorXd> state(int interval, int point) const;
  Eigen::Map<const Eigen::VectorXd> final_state() const;  // X(N, 0)
  Eigen::Map<const Eigen::VectorXd> control(int interval) const;

 private:
  friend class DockingSolver;
  SolutionView(const internal::NlpLayout& layout, const Eigen::VectorXd& primal) : layout_(&layout), primal_(&primal) {}
  const internal::NlpLayout* layout_;
  const Eigen::VectorXd* primal_;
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
  // A guess along a path: every state node's pose from pose_at(t) ([x, y, psi] at t seconds from
  // the start of a uniform grid), its velocities those of that motion in the body frame, the
  // azimuth angles and X(0,0) the initial state's, every control zero (a non-finite pose leaves
  // its node at the initial state).
  Eigen::VectorXd path_guess(const Eigen::VectorXd& initial_state,
                             const std::function<Eigen::Vector3d(double)>& pose_at) const;
  // A previous solution shifted forward by `delta` seconds (docs/formulation.md, warm start),
  // with X(0,0) set to `initial_state`; with_duals also shifts the multipliers. With fixed_grid
  // the interval boundaries stay where they are in time (the first interval shortens, and is
  // dropped when less than delta would be left), so that the shifted plan lies on the new grid;
  // otherwise the new grid is uniform and the plan is re-sampled on it.
  InitialGuess shifted_guess(const SolveResult& previous, double delta, const Eigen::VectorXd& initial_state,
                             bool with_duals, bool fixed_grid = false) const;
  // Fills `sensitivity` for `solution`, a result of this solver's last successful solve() or
  // one that ran out of iterations (a real-time iterate: the KKT matrix is evaluated at its
  // primal-dual point, converged or not). Returns false, leaving the gain as it
  // was, when the solution does not fit this solver or the KKT matrix cannot be factored.
  // The gain's storage is allocated on the first call only.
  bool sensitivity(const SolveResult& solution, Sensitivity& sensitivity);

  // The state of a solution at `time` [s] from its start (its collocation polynomials; the
  // final state beyond the horizon), written into `state` (state_size() entries, not resized).
  void state_at(const SolveResult& solution, double time, Eigen::Ref<Eigen::VectorXd> state) const;

  // `primal` (a SolveResult's or a guess's) by name; std::invalid_argument when it is not of
  // this solver's size.
  SolutionView view(const Eigen::VectorXd& primal) const;

  NlpSize size() const;
  int state_size() const;
  int control_size() const;

  // The disturbance b = [b_N, b_E, b_M] (NED force [N], yaw moment [N m]) the following solves
  // plan under: a parameter of the NLP (VesselModel::state_derivative), zero by default.
  void set_disturbance(const Eigen::Vector3d& bias);
  Eigen::Vector3d disturbance() const;
  // A thruster failure the following solves plan with (DockingNlp: a lost thruster's force
  // bounds [0, 0] and no singularity term; a stuck azimuth's rate bounds [0, 0]). Nothing is
  // allocated. Returns false for a thruster index out of range, or kStuck for a fixed thruster.
  bool set_thruster_status(int thruster, ThrusterStatus status);
  // The pose the following solves drive towards; the problem's dock pose until changed. Every
  // cost node's target again (see set_node_target).
  void set_dock_pose(const Eigen::Vector3d& pose);

  SolverBackend backend() const;

  // Per-node regions (docs/formulation.md, "Corridors"). Every spatial node (the collocation
  // points and interval ends after t = 0, in time order; see spatial_node_time) keeps S_b in its
  // own convex region, the problem's until changed; a region may have up to region_faces() faces
  // (DockingProblem::region_faces). The sparsity never changes and nothing is allocated. The
  // set-ups return false, changing nothing, for a node out of range or a region with too many faces.
  int spatial_node_count() const;
  int region_faces() const;
  // [s] from the start of the horizon, on the grid whose first interval is first_interval_s (0: T / N).
  double spatial_node_time(int node, double first_interval_s = 0.0) const;
  bool set_node_region(int node, const ConvexRegion& region);
  bool set_region(const ConvexRegion& region);  // every node's
  // Per-node pose targets (docs/formulation.md, "Route guidance"). The stage cost is evaluated at
  // the cost nodes (the collocation points, in time order; see cost_node_time), each drawn to its
  // own target pose [x, y, psi] in the pose term (the berth pull keeps pulling to the dock pose).
  // By default every node's target is the dock pose, its heading on the branch nearest the
  // guess's final heading; set_node_target gives one node its own, used as given (the heading
  // on the branch the caller chose) until use_dock_pose_targets or set_dock_pose. Nothing is
  // allocated; the sparsity never changes. False, changing nothing, for a node out of range or a
  // non-finite pose.
  int cost_node_count() const;
  double cost_node_time(int node, double first_interval_s = 0.0) const;
  bool set_node_target(int node, const Eigen::Vector3d& pose);
  void use_dock_pose_targets();
  // Iteration and time limits of the following solves, for either backend.
  void set_limits(int max_iterations, double max_cpu_time);

  // Changes Ipopt options between solves (the Ipopt backend, and Ipopt after a hand-over). A
  // start's options (mu_init, bound_push, bound_frac, warm_start_*_bound_push) set here are the
  // cold start's; a guess with a barrier overrides them for its solve (InitialGuess::barrier).
  // False, changing nothing, for a name Ipopt does not know or a value it refuses, and where
  // there is no Ipopt: it is built only when it is the backend or the hand-over target
  // (RiccatiOptions::hand_over_to_ipopt).
  bool set_ipopt_option(const std::string& name, const std::string& value);
  bool set_ipopt_option(const std::string& name, int value);
  bool set_ipopt_option(const std::string& name, double value);

 private:
  struct Implementation;
  std::unique_ptr<Implementation> implementation_;
};

}  // namespace dockmpc
