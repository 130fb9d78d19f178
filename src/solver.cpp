#include "dockmpc/solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <sstream>
#include <tuple>
#include <stdexcept>

#include "dockmpc/geometry.hpp"
#include "dockmpc/model/field_error.hpp"
#include "ipm/interior_point.hpp"
#include "ipopt/ipopt_adapter.hpp"
#include "nlp/scaled_nlp.hpp"
#include "sensitivity/kkt_sensitivity.hpp"
#include "nlp/time_grid.hpp"
#include "warm_start.hpp"

namespace dockmpc {
namespace {

std::string status_name(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "Unknown_Status";
}

SolveStatus outcome_of(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return SolveStatus::kSolved;
    case Ipopt::Solved_To_Acceptable_Level: return SolveStatus::kSolvedAcceptably;
    case Ipopt::Maximum_Iterations_Exceeded: return SolveStatus::kMaximumIterations;
    case Ipopt::Maximum_CpuTime_Exceeded: return SolveStatus::kMaximumTime;
    case Ipopt::Infeasible_Problem_Detected: return SolveStatus::kInfeasible;
    case Ipopt::Restoration_Failed:
    case Ipopt::Search_Direction_Becomes_Too_Small: return SolveStatus::kNoProgress;
    default: return SolveStatus::kFailed;
  }
}

// The Riccati backend's ends, named as Ipopt names the same ends.
std::pair<SolveStatus, const char*> outcome_of(internal::InteriorPointStatus status) {
  using internal::InteriorPointStatus;
  switch (status) {
    case InteriorPointStatus::kSolved: return {SolveStatus::kSolved, "Solve_Succeeded"};
    case InteriorPointStatus::kSolvedAcceptably: return {SolveStatus::kSolvedAcceptably, "Solved_To_Acceptable_Level"};
    case InteriorPointStatus::kMaximumIterations: return {SolveStatus::kMaximumIterations, "Maximum_Iterations_Exceeded"};
    case InteriorPointStatus::kMaximumTime: return {SolveStatus::kMaximumTime, "Maximum_CpuTime_Exceeded"};
    case InteriorPointStatus::kRestorationNeeded: return {SolveStatus::kNoProgress, "Restoration_Needed"};
    case InteriorPointStatus::kInertiaFailure: return {SolveStatus::kFailed, "Error_In_Step_Computation"};
    case InteriorPointStatus::kEvaluationError: return {SolveStatus::kFailed, "Invalid_Number_Detected"};
  }
  return {SolveStatus::kFailed, "Unknown_Status"};
}

// The grid a solution or a guess lives on: the problem's, with its first interval (0: uniform).
internal::TimeGrid grid_of(const internal::DockingNlp& nlp, double first_interval) {
  internal::TimeGrid grid = nlp.grid();
  grid.first = first_interval > 0.0 ? first_interval : nlp.interval_length();
  return grid;
}

}  // namespace

const char* to_string(SolverBackend backend) { return backend == SolverBackend::kIpopt ? "ipopt" : "riccati"; }

const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::kNotSolved: return "Not_Solved";
    case SolveStatus::kSolved: return "Solve_Succeeded";
    case SolveStatus::kSolvedAcceptably: return "Solved_To_Acceptable_Level";
    case SolveStatus::kMaximumIterations: return "Maximum_Iterations_Exceeded";
    case SolveStatus::kMaximumTime: return "Maximum_CpuTime_Exceeded";
    case SolveStatus::kInfeasible: return "Infeasible_Problem_Detected";
    case SolveStatus::kNoProgress: return "Restoration_Failed";
    case SolveStatus::kInvalidInput: return "Invalid_Input";
    case SolveStatus::kFailed: return "Error";
  }
  return "Unknown_Status";
}

bool SolverOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) return fail("solver.tolerance: must be > 0, got " + format_number(tolerance));
  if (max_iterations < 0) return fail("solver.max_iterations: must be >= 0, got " + std::to_string(max_iterations));
  if (!(max_cpu_time > 0.0)) return fail("solver.max_cpu_time: must be > 0, got " + format_number(max_cpu_time));
  if (print_level < 0 || print_level > 12) return fail("solver.print_level: must be in 0..12, got " + std::to_string(print_level));
  const std::pair<const char*, double> scales[] = {{"position", scaling.position}, {"heading", scaling.heading},
                                                   {"speed", scaling.speed},       {"yaw_rate", scaling.yaw_rate},
                                                   {"angle", scaling.angle}};
  for (const auto& [name, value] : scales)
    if (!(value > 0.0) || !std::isfinite(value))
      return fail(std::string("solver.scaling.") + name + ": must be finite and > 0, got " + format_number(value));
  if (!(scaling.objective >= 0.0) || !std::isfinite(scaling.objective))
    return fail("solver.scaling.objective: must be finite and >= 0, got " + format_number(scaling.objective));
  if (!(riccati.barrier_init > 0.0) || !std::isfinite(riccati.barrier_init))
    return fail("solver.riccati.barrier_init: must be finite and > 0, got " + format_number(riccati.barrier_init));
  return true;
}

// The Ipopt options that place a starting point, with the values a cold start uses: Ipopt's
// defaults, or what the user gave (SolverOptions::ipopt_numeric_options, set_ipopt_option).
// A guess with a barrier overrides them for its solve only (IpoptStart::apply).
struct IpoptStart {
  std::map<std::string, double> cold = {{"mu_init", 0.1},
                                         {"bound_push", 1e-2},
                                         {"bound_frac", 1e-2},
                                         {"warm_start_bound_push", 1e-3},
                                         {"warm_start_slack_bound_push", 1e-3},
                                         {"warm_start_mult_bound_push", 1e-3}};

  // Keeps a user's value of one of these options as the cold start's.
  void remember(const std::string& name, double value) {
    if (auto it = cold.find(name); it != cold.end()) it->second = value;
  }

  // A guess's barrier (InitialGuess::barrier) in Ipopt's terms: mu_init, and the pushes of the
  // start inside its bounds (warm_start_*_bound_push with multipliers, bound_push and bound_frac
  // without them); no barrier, the cold start's values.
  void apply(Ipopt::OptionsList& options, double barrier, bool with_duals) const {
    for (const auto& [name, value] : cold) options.SetNumericValue(name, value);
    if (!(barrier > 0.0)) return;
    options.SetNumericValue("mu_init", barrier);
    options.SetNumericValue("warm_start_bound_push", barrier);
    options.SetNumericValue("warm_start_slack_bound_push", barrier);
    options.SetNumericValue("warm_start_mult_bound_push", barrier);
    if (!with_duals) {
      options.SetNumericValue("bound_push", barrier);
      options.SetNumericValue("bound_frac", barrier);
    }
  }
};

struct DockingSolver::Implementation {
  Implementation(const DockingProblem& problem, const SolverOptions& options)
      : nlp(problem, options.scaling),
        adapter(new internal::IpoptAdapter(nlp)),
        application(IpoptApplicationFactory()),
        kkt(nlp),
        ipm(nlp),
        backend(options.backend),
        riccati(options.riccati) {
    ipm_options.tolerance = options.tolerance;
    ipm_options.max_iterations = options.max_iterations;
    ipm_options.max_cpu_time = options.max_cpu_time;
    ipm_options.print_level = options.print_level;
    ipm_options.adaptive_barrier = options.riccati.adaptive_barrier;
    ipm_options.barrier_oracle =
        options.riccati.probing_oracle ? internal::BarrierOracle::kProbing : internal::BarrierOracle::kQualityFunction;
    auto& o = *application->Options();
    o.SetStringValue("sb", "yes");
    o.SetIntegerValue("print_level", options.print_level);
    o.SetNumericValue("tol", options.tolerance);
    o.SetIntegerValue("max_iter", options.max_iterations);
    o.SetNumericValue("max_cpu_time", options.max_cpu_time);
    o.SetStringValue("linear_solver", "mumps");
    o.SetStringValue("hessian_approximation", "exact");
    // The NLP arrives scaled to order one (ScaledNlp); Ipopt's own gradient scaling would undo that.
    o.SetStringValue("nlp_scaling_method", "none");
    // Measured on the reference case (docs/benchmarks.md): the adaptive barrier update and
    // MUMPS's AMD ordering need the fewest iterations and the least time per iteration.
    o.SetStringValue("mu_strategy", "adaptive");
    o.SetIntegerValue("mumps_pivot_order", 0);
    for (const auto& [name, value] : options.ipopt_string_options) o.SetStringValue(name, value);
    for (const auto& [name, value] : options.ipopt_integer_options) o.SetIntegerValue(name, value);
    for (const auto& [name, value] : options.ipopt_numeric_options) {
      o.SetNumericValue(name, value);
      ipopt_start.remember(name, value);
    }
    if (application->Initialize() != Ipopt::Solve_Succeeded)
      throw std::invalid_argument("solver.ipopt_options: Ipopt rejected the options");
  }

  internal::ScaledNlp nlp;
  Ipopt::SmartPtr<internal::IpoptAdapter> adapter;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> application;
  internal::KktSensitivity kkt;
  internal::InteriorPointSolver ipm;
  SolverBackend backend;
  RiccatiOptions riccati;
  internal::InteriorPointOptions ipm_options;
  IpoptStart ipopt_start;
  std::vector<double> scaled_primal;
  Eigen::VectorXd state_direction;

  // `hand_over`: Ipopt solves after the Riccati backend gave up from this guess, with its start
  // options as the user gave them or not set at all (the guess's barrier is where the Riccati
  // backend failed). Not set is not the same as set to the documented default: measured,
  // setting them so changed a hand-over's iterates (breakwater_water run 0 at 300 s).
  SolveResult solve_with_ipopt(const InitialGuess& guess, bool hand_over = false);
  SolveResult solve_with_riccati(const InitialGuess& guess);
  bool has_duals(const InitialGuess& guess) const {
    const internal::NlpLayout& layout = nlp.nlp().layout();
    return guess.constraint_multipliers.size() == layout.constraint_count() &&
           guess.lower_bound_multipliers.size() == layout.variable_count() &&
           guess.upper_bound_multipliers.size() == layout.variable_count();
  }
  void fill_solution(const double* scaled, const double* lambda, const double* z_lower, const double* z_upper,
                     SolveResult& result);
};

DockingSolver::DockingSolver(const DockingProblem& problem, const SolverOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  implementation_ = std::make_unique<Implementation>(problem, options);
}

DockingSolver::~DockingSolver() = default;

int DockingSolver::state_size() const { return implementation_->nlp.nlp().layout().state_size(); }
void DockingSolver::set_disturbance(const Eigen::Vector3d& bias) { implementation_->nlp.nlp().set_disturbance(bias); }
Eigen::Vector3d DockingSolver::disturbance() const { return implementation_->nlp.nlp().disturbance(); }

bool DockingSolver::set_thruster_status(int thruster, ThrusterStatus status) {
  internal::DockingNlp& nlp = implementation_->nlp.nlp();
  if (thruster < 0 || thruster >= nlp.model().thruster_count()) return false;
  if (status == ThrusterStatus::kStuck && nlp.model().angle_state(thruster) < 0) return false;
  nlp.set_thruster_status(thruster, status);
  return true;
}

void DockingSolver::set_dock_pose(const Eigen::Vector3d& pose) { implementation_->nlp.nlp().set_dock_pose(pose); }

int DockingSolver::spatial_node_count() const { return implementation_->nlp.nlp().spatial_node_count(); }
int DockingSolver::region_faces() const { return implementation_->nlp.nlp().face_capacity(); }

double DockingSolver::spatial_node_time(int node, double first_interval_s) const {
  const internal::DockingNlp& nlp = implementation_->nlp.nlp();
  return nlp.spatial_node_time(node, grid_of(nlp, first_interval_s));
}

bool DockingSolver::set_node_region(int node, const ConvexRegion& region) {
  return implementation_->nlp.nlp().set_node_region(node, region);
}

bool DockingSolver::set_region(const ConvexRegion& region) { return implementation_->nlp.nlp().set_region(region); }

int DockingSolver::cost_node_count() const { return implementation_->nlp.nlp().cost_node_count(); }

double DockingSolver::cost_node_time(int node, double first_interval_s) const {
  const internal::DockingNlp& nlp = implementation_->nlp.nlp();
  return nlp.cost_node_time(node, grid_of(nlp, first_interval_s));
}

bool DockingSolver::set_node_target(int node, const Eigen::Vector3d& pose) {
  return implementation_->nlp.nlp().set_node_target(node, pose);
}

void DockingSolver::use_dock_pose_targets() { implementation_->nlp.nlp().use_dock_pose_targets(); }

int DockingSolver::control_size() const { return implementation_->nlp.nlp().layout().control_size(); }

bool DockingSolver::sensitivity(const SolveResult& solution, Sensitivity& sensitivity) {
  Implementation& im = *implementation_;
  internal::ScaledNlp& nlp = im.nlp;
  const internal::NlpLayout& layout = nlp.nlp().layout();
  const int n = layout.variable_count(), m = layout.constraint_count();
  if (!solution.succeeded() || solution.primal.size() != n || solution.constraint_multipliers.size() != m ||
      solution.lower_bound_multipliers.size() != n || solution.upper_bound_multipliers.size() != n)
    return false;
  im.scaled_primal.resize(n);
  nlp.to_scaled(solution.primal.data(), im.scaled_primal.data());
  nlp.nlp().set_first_interval(grid_of(nlp.nlp(), solution.first_interval_s).first);
  if (sensitivity.gain.rows() != layout.control_size() || sensitivity.gain.cols() != layout.state_size())
    sensitivity.gain = Eigen::MatrixXd::Zero(layout.control_size(), layout.state_size());
  if (sensitivity.primal_derivative.rows() != n || sensitivity.primal_derivative.cols() != layout.state_size())
    sensitivity.primal_derivative = Eigen::MatrixXd::Zero(n, layout.state_size());
  if (im.backend == SolverBackend::kRiccati) {
    // The same barrier KKT matrix, factored by the Riccati recursion; each column of
    // d(primal)/dx0 is one forward sweep from ds_0 = e_j / s_x(j).
    const auto start = std::chrono::steady_clock::now();
    const bool factored = im.ipm.factor_at(im.scaled_primal.data(), solution.constraint_multipliers.data(),
                                           solution.lower_bound_multipliers.data(),
                                           solution.upper_bound_multipliers.data());
    sensitivity.factor_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // The same KKT matrix as the UMFPACK path's, whose structure is recorded at construction.
    sensitivity.kkt_dimension = im.kkt.dimension();
    sensitivity.kkt_nonzeros = im.kkt.nonzeros();
    if (!factored) return false;
    const auto solve_start = std::chrono::steady_clock::now();
    const std::vector<double>& scale = nlp.variable_scale();
    im.state_direction.setZero(layout.state_size());
    for (int j = 0; j < layout.state_size(); ++j) {
      im.state_direction.setZero();
      im.state_direction(j) = 1.0 / scale[layout.initial_state() + j];
      im.ipm.kkt().tangent(im.state_direction, im.scaled_primal.data());
      for (int i = 0; i < n; ++i) sensitivity.primal_derivative(i, j) = scale[i] * im.scaled_primal[i];
    }
    if (!sensitivity.primal_derivative.allFinite()) return false;
    sensitivity.gain = sensitivity.primal_derivative.middleRows(layout.control(0), layout.control_size());
    sensitivity.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_start).count();
    return true;
  }
  double bound_relax_factor = 1e-8;
  im.application->Options()->GetNumericValue("bound_relax_factor", bound_relax_factor, "");
  const bool ok = im.kkt.compute(im.scaled_primal.data(), solution.constraint_multipliers.data(),
                                 solution.lower_bound_multipliers.data(), solution.upper_bound_multipliers.data(),
                                 bound_relax_factor, sensitivity.primal_derivative);
  if (ok) sensitivity.gain = sensitivity.primal_derivative.middleRows(layout.control(0), layout.control_size());
  sensitivity.factor_time_s = im.kkt.factor_time_s();
  sensitivity.solve_time_s = ok ? im.kkt.solve_time_s() : 0.0;
  sensitivity.kkt_dimension = im.kkt.dimension();
  sensitivity.kkt_nonzeros = im.kkt.nonzeros();
  return ok;
}

void DockingSolver::state_at(const SolveResult& solution, double time, Eigen::Ref<Eigen::VectorXd> state) const {
  const internal::DockingNlp& nlp = implementation_->nlp.nlp();
  assert(solution.primal.size() == nlp.layout().variable_count() && state.size() == nlp.layout().state_size());
  internal::sample_state(nlp.layout(), nlp.scheme(), grid_of(nlp, solution.first_interval_s), solution.primal, time,
                         state.data());
}

NlpSize DockingSolver::size() const {
  const internal::ScaledNlp& nlp = implementation_->nlp;
  return {nlp.variable_count(), nlp.constraint_count(), nlp.jacobian_pattern().size(), nlp.hessian_pattern().size()};
}

Eigen::VectorXd DockingSolver::trivial_guess(const Eigen::VectorXd& initial_state) const {
  const internal::NlpLayout& layout = implementation_->nlp.nlp().layout();
  Eigen::VectorXd guess = Eigen::VectorXd::Zero(layout.variable_count());
  for (int k = 0; k <= layout.intervals(); ++k)
    for (int j = 0; j <= (k == layout.intervals() ? 0 : layout.degree()); ++j)
      guess.segment(layout.state(k, j), layout.state_size()) = initial_state;
  implementation_->nlp.nlp().initialise_slacks(guess.data());
  return guess;
}

// Velocities from central differences of the pose over +-0.5 s: a starting point for the solver,
// not a derivative of the NLP.
Eigen::VectorXd DockingSolver::path_guess(const Eigen::VectorXd& initial_state,
                                          const std::function<Eigen::Vector3d(double)>& pose_at) const {
  const internal::DockingNlp& nlp = implementation_->nlp.nlp();
  const internal::NlpLayout& layout = nlp.layout();
  Eigen::VectorXd guess = trivial_guess(initial_state);
  const internal::TimeGrid grid = grid_of(nlp, 0.0);
  constexpr double kHalfStep = 0.5;  // [s]
  for (int k = 0; k <= layout.intervals(); ++k)
    for (int j = (k == 0 ? 1 : 0); j <= (k == layout.intervals() ? 0 : layout.degree()); ++j) {
      const double t = k == layout.intervals() ? grid.end() : grid.start(k) + nlp.scheme().point(j) * grid.length(k);
      const Eigen::Vector3d pose = pose_at(t);
      const Eigen::Vector3d rate = (pose_at(t + kHalfStep) - pose_at(t - kHalfStep)) / (2.0 * kHalfStep);
      if (!pose.allFinite() || !rate.allFinite()) continue;
      const Eigen::Vector2d body_velocity = to_body(pose(2), rate.head<2>());
      double* x = guess.data() + layout.state(k, j);
      x[kNorth] = pose(0);
      x[kEast] = pose(1);
      x[kHeading] = pose(2);
      x[kSurge] = body_velocity.x();
      x[kSway] = body_velocity.y();
      x[kYawRate] = rate(2);
    }
  nlp.initialise_slacks(guess.data());
  return guess;
}

InitialGuess DockingSolver::shifted_guess(const SolveResult& previous, double delta, const Eigen::VectorXd& initial_state,
                                          bool with_duals, bool fixed_grid) const {
  const internal::DockingNlp& nlp = implementation_->nlp.nlp();
  const internal::NlpLayout& layout = nlp.layout();
  InitialGuess guess;
  if (previous.primal.size() != layout.variable_count() || initial_state.size() != layout.state_size()) {
    guess.primal = trivial_guess(initial_state.size() == layout.state_size() ? initial_state
                                                                              : Eigen::VectorXd::Zero(layout.state_size()));
    return guess;
  }
  const internal::TimeGrid from = grid_of(nlp, previous.first_interval_s);
  // On a fixed grid the first interval keeps at least one shift's length, so that the control
  // sent now is still the plan's first one at the next sample.
  const internal::TimeGrid to = fixed_grid ? internal::fixed_grid_shift(from, delta, delta) : grid_of(nlp, 0.0);
  guess.first_interval_s = to.first;
  internal::shift_primal(layout, nlp.scheme(), from, to, previous.primal, delta, initial_state(kHeading), guess.primal);
  guess.primal.segment(layout.initial_state(), layout.state_size()) = initial_state;
  nlp.initialise_slacks(guess.primal.data());
  if (with_duals && previous.constraint_multipliers.size() == layout.constraint_count())
    internal::shift_duals(layout, from, to, delta, previous.constraint_multipliers,
                          previous.lower_bound_multipliers, previous.upper_bound_multipliers,
                          guess.constraint_multipliers, guess.lower_bound_multipliers, guess.upper_bound_multipliers);
  return guess;
}

SolveResult DockingSolver::solve(const Eigen::VectorXd& initial_state) {
  InitialGuess guess;
  guess.primal = trivial_guess(initial_state.size() == state_size() ? initial_state
                                                                    : Eigen::VectorXd::Zero(state_size()));
  return solve(initial_state, guess);
}

void DockingSolver::set_ipopt_option(const std::string& name, const std::string& value) {
  implementation_->application->Options()->SetStringValue(name, value);
}
void DockingSolver::set_ipopt_option(const std::string& name, int value) {
  implementation_->application->Options()->SetIntegerValue(name, value);
}
void DockingSolver::set_ipopt_option(const std::string& name, double value) {
  implementation_->application->Options()->SetNumericValue(name, value);
  implementation_->ipopt_start.remember(name, value);
}

SolveResult DockingSolver::solve(const Eigen::VectorXd& initial_state, const InitialGuess& guess) {
  Implementation& im = *implementation_;
  const internal::NlpLayout& layout = im.nlp.nlp().layout();
  SolveResult result;
  result.backend = im.backend;
  if (initial_state.size() != layout.state_size() || !initial_state.allFinite()) {
    result.detail = "Invalid_Initial_State";
    result.status = SolveStatus::kInvalidInput;
    return result;
  }
  if (guess.primal.size() != layout.variable_count() || !guess.primal.allFinite()) {
    result.detail = "Invalid_Initial_Guess";
    result.status = SolveStatus::kInvalidInput;
    return result;
  }
  // The dock heading on the branch the guess ends on: the trivial guess turns the short way, and
  // a warm start keeps turning the way its plan does. (Unwrapped near the measured heading, a
  // dock heading half a turn away flipped branch with every wobble of the heading, and each
  // warm start then faced a plan a whole turn wrong: Lundevagen, 180 deg from its start.)
  im.nlp.nlp().set_initial_state(initial_state, guess.primal(layout.final_state() + kHeading));
  // Any first interval up to the whole horizon T is a valid grid (the fixed-grid shift keeps it
  // within [delta, T/N + delta)).
  const double horizon = im.nlp.nlp().layout().intervals() * im.nlp.nlp().interval_length();
  if (!(guess.first_interval_s >= 0.0) || guess.first_interval_s > horizon) {
    result.detail = "Invalid_Initial_Guess";
    result.status = SolveStatus::kInvalidInput;
    return result;
  }
  im.nlp.nlp().set_first_interval(grid_of(im.nlp.nlp(), guess.first_interval_s).first);
  if (im.backend == SolverBackend::kIpopt) return im.solve_with_ipopt(guess);
  result = im.solve_with_riccati(guess);
  if (result.status == SolveStatus::kNoProgress || result.status == SolveStatus::kFailed) {
    if (!im.riccati.hand_over_to_ipopt) return result;
    // Hand-over: Ipopt solves from the same guess, within what is left of the time budget.
    const double left = im.ipm_options.max_cpu_time - result.solve_time_s;
    if (left <= 0.0) return result;
    im.application->Options()->SetNumericValue("max_cpu_time", left);
    SolveResult ipopt = im.solve_with_ipopt(guess, /*hand_over=*/true);
    im.application->Options()->SetNumericValue("max_cpu_time", im.ipm_options.max_cpu_time);
    ipopt.handed_over = true;
    ipopt.first_interval_s = result.first_interval_s;
    ipopt.iterations += result.iterations;
    ipopt.solve_time_s += result.solve_time_s;
    ipopt.callback_time_s += result.callback_time_s;
    return ipopt;
  }
  return result;
}

SolveResult DockingSolver::Implementation::solve_with_riccati(const InitialGuess& guess) {
  const internal::NlpLayout& layout = nlp.nlp().layout();
  SolveResult result;
  result.backend = SolverBackend::kRiccati;
  scaled_primal.resize(layout.variable_count());
  nlp.to_scaled(guess.primal.data(), scaled_primal.data());
  const bool with_duals = has_duals(guess);
  internal::InteriorPointStart start;
  start.primal = scaled_primal.data();
  if (with_duals) {
    start.constraint_multipliers = guess.constraint_multipliers.data();
    start.lower_multipliers = guess.lower_bound_multipliers.data();
    start.upper_multipliers = guess.upper_bound_multipliers.data();
  }
  internal::InteriorPointOptions options = ipm_options;
  options.barrier_init = riccati.barrier_init;
  if (guess.barrier > 0.0) {
    options.barrier_init = guess.barrier;
    options.bound_push = options.bound_fraction = guess.barrier;
    options.multiplier_push = guess.barrier;
  }
  const auto start_time = std::chrono::steady_clock::now();
  const internal::InteriorPointStatus status = ipm.solve(options, start);
  result.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  result.callback_time_s = ipm.evaluation_time_s();
  result.barrier = ipm.barrier();
  std::tie(result.status, result.detail) = outcome_of(status);
  result.iterations = ipm.iterations();
  fill_solution(ipm.primal().data(), ipm.constraint_multipliers().data(), ipm.lower_multipliers().data(),
                ipm.upper_multipliers().data(), result);
  return result;
}

SolveResult DockingSolver::Implementation::solve_with_ipopt(const InitialGuess& guess, bool hand_over) {
  const internal::NlpLayout& layout = nlp.nlp().layout();
  SolveResult result;
  result.backend = SolverBackend::kIpopt;
  internal::IpoptAdapter& ipopt = *adapter;
  ipopt.start_primal().resize(layout.variable_count());
  nlp.to_scaled(guess.primal.data(), ipopt.start_primal().data());
  const bool with_duals = has_duals(guess);
  if (with_duals) {
    ipopt.start_constraint_multipliers().assign(guess.constraint_multipliers.data(),
                                                guess.constraint_multipliers.data() + layout.constraint_count());
    ipopt.start_lower_multipliers().assign(guess.lower_bound_multipliers.data(),
                                           guess.lower_bound_multipliers.data() + layout.variable_count());
    ipopt.start_upper_multipliers().assign(guess.upper_bound_multipliers.data(),
                                           guess.upper_bound_multipliers.data() + layout.variable_count());
  }
  application->Options()->SetStringValue("warm_start_init_point", with_duals ? "yes" : "no");
  if (!hand_over) ipopt_start.apply(*application->Options(), guess.barrier, with_duals);
  ipopt.reset_statistics();

  const auto start = std::chrono::steady_clock::now();
  Ipopt::ApplicationReturnStatus status;
  try {
    status = application->OptimizeTNLP(adapter);
  } catch (...) {
    status = Ipopt::NonIpopt_Exception_Thrown;
  }
  result.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.callback_time_s = ipopt.callback_seconds();
  result.barrier = ipopt.final_barrier();
  result.detail = status_name(status);
  result.status = outcome_of(status);
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> statistics = application->Statistics(); Ipopt::IsValid(statistics))
    result.iterations = statistics->IterationCount();
  if (ipopt.final_primal().size() != static_cast<std::size_t>(layout.variable_count())) return result;
  fill_solution(ipopt.final_primal().data(), ipopt.final_constraint_multipliers().data(),
                ipopt.final_lower_multipliers().data(), ipopt.final_upper_multipliers().data(), result);
  return result;
}

// The solution in physical units (primal, objective, trajectory on the grid it was solved on)
// and the scaled NLP's multipliers, from either backend's final iterate.
void DockingSolver::Implementation::fill_solution(const double* scaled, const double* lambda, const double* z_lower,
                                                  const double* z_upper, SolveResult& result) {
  const internal::NlpLayout& layout = nlp.nlp().layout();
  result.primal.resize(layout.variable_count());
  nlp.to_physical(scaled, result.primal.data());
  result.objective = nlp.nlp().objective(result.primal.data());
  result.spatial_slack_m = nlp.nlp().largest_spatial_slack(result.primal.data());
  result.constraint_multipliers = Eigen::Map<const Eigen::VectorXd>(lambda, layout.constraint_count());
  result.lower_bound_multipliers = Eigen::Map<const Eigen::VectorXd>(z_lower, layout.variable_count());
  result.upper_bound_multipliers = Eigen::Map<const Eigen::VectorXd>(z_upper, layout.variable_count());
  const CollocationScheme& scheme = nlp.nlp().scheme();
  const internal::TimeGrid& grid = nlp.nlp().grid();
  result.first_interval_s = grid.first;
  const int nodes = layout.intervals() * (layout.degree() + 1) + 1;
  Trajectory& trajectory = result.trajectory;
  trajectory.time.resize(nodes);
  trajectory.states.resize(nodes, layout.state_size());
  trajectory.controls.resize(nodes, layout.control_size());
  int row = 0;
  for (int k = 0; k < layout.intervals(); ++k) {
    for (int j = 0; j <= layout.degree(); ++j, ++row) {
      trajectory.time(row) = grid.start(k) + scheme.point(j) * grid.length(k);
      trajectory.states.row(row) = result.primal.segment(layout.state(k, j), layout.state_size()).transpose();
      trajectory.controls.row(row) = result.primal.segment(layout.control(k), layout.control_size()).transpose();
    }
  }
  trajectory.time(row) = grid.end();
  trajectory.states.row(row) = result.primal.segment(layout.final_state(), layout.state_size()).transpose();
  trajectory.controls.row(row) = result.primal.segment(layout.control(layout.intervals() - 1), layout.control_size()).transpose();
}

SolverBackend DockingSolver::backend() const { return implementation_->backend; }

void DockingSolver::set_limits(int max_iterations, double max_cpu_time) {
  Implementation& im = *implementation_;
  im.ipm_options.max_iterations = max_iterations;
  im.ipm_options.max_cpu_time = max_cpu_time;
  im.application->Options()->SetIntegerValue("max_iter", max_iterations);
  im.application->Options()->SetNumericValue("max_cpu_time", max_cpu_time);
}

}  // namespace dockmpc
