#include "dockmpc/solver.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "dockmpc/geometry.hpp"
#include "dockmpc/model/field_error.hpp"
#include "backend/riccati_backend.hpp"
#include "ipopt/ipopt_backend.hpp"
#include "nlp/scaled_nlp.hpp"
#include "sensitivity/kkt_sensitivity.hpp"
#include "nlp/time_grid.hpp"
#include "warm_start.hpp"

namespace dockmpc {
namespace {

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

// What DockingSolver keeps beside its backends: the scaled NLP they share, the UMFPACK
// sensitivity, and the scratch of a solve. Ipopt is built only when it is the backend or the
// Riccati backend's hand-over target.
struct DockingSolver::Implementation {
  Implementation(const DockingProblem& problem, const SolverOptions& given)
      : nlp(problem, given.scaling),
        kkt(nlp),
        options(given),
        constraint_values(nlp.constraint_count()),
        constraint_lower(nlp.constraint_count()),
        constraint_upper(nlp.constraint_count()) {
    if (given.backend == SolverBackend::kRiccati) riccati = std::make_unique<internal::RiccatiBackend>(nlp, given);
    if (given.backend == SolverBackend::kIpopt || given.riccati.hand_over_to_ipopt)
      ipopt = std::make_unique<internal::IpoptBackend>(nlp, given);
    backend = riccati ? static_cast<internal::Backend*>(riccati.get()) : ipopt.get();
  }

  internal::ScaledNlp nlp;
  internal::KktSensitivity kkt;
  SolverOptions options;  // as given, with the limits set_limits left
  std::unique_ptr<internal::RiccatiBackend> riccati;
  std::unique_ptr<internal::IpoptBackend> ipopt;
  internal::Backend* backend = nullptr;  // the one solve() asks first
  std::vector<double> scaled_primal;
  // The constraints' values and bounds at a final iterate (constraint_violation), sized once.
  std::vector<double> constraint_values, constraint_lower, constraint_upper;
  Eigen::VectorXd state_direction;

  bool has_duals(const InitialGuess& guess) const {
    const internal::NlpLayout& layout = nlp.nlp().layout();
    return guess.constraint_multipliers.size() == layout.constraint_count() &&
           guess.lower_bound_multipliers.size() == layout.variable_count() &&
           guess.upper_bound_multipliers.size() == layout.variable_count();
  }
  SolveResult solve_with(internal::Backend& solver, const internal::BackendStart& start);
  void fill_solution(const internal::BackendEnd& end, SolveResult& result);
  double constraint_violation(const double* scaled_point);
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
  const bool iterate = solution.status == SolveStatus::kMaximumIterations;  // a real-time iterate's linearisation
  if (!(solution.succeeded() || iterate) || solution.primal.size() != n || solution.constraint_multipliers.size() != m ||
      solution.lower_bound_multipliers.size() != n || solution.upper_bound_multipliers.size() != n)
    return false;
  im.scaled_primal.resize(n);
  nlp.to_scaled(solution.primal.data(), im.scaled_primal.data());
  nlp.nlp().set_first_interval(grid_of(nlp.nlp(), solution.first_interval_s).first);
  if (sensitivity.gain.rows() != layout.control_size() || sensitivity.gain.cols() != layout.state_size())
    sensitivity.gain = Eigen::MatrixXd::Zero(layout.control_size(), layout.state_size());
  if (sensitivity.primal_derivative.rows() != n || sensitivity.primal_derivative.cols() != layout.state_size())
    sensitivity.primal_derivative = Eigen::MatrixXd::Zero(n, layout.state_size());
  if (im.riccati) {
    // The same barrier KKT matrix, factored by the Riccati recursion; each column of
    // d(primal)/dx0 is one forward sweep from ds_0 = e_j / s_x(j).
    const auto start = std::chrono::steady_clock::now();
    const bool factored = im.riccati->solver().factor_at(im.scaled_primal.data(), solution.constraint_multipliers.data(),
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
      im.riccati->solver().kkt().tangent(im.state_direction, im.scaled_primal.data());
      for (int i = 0; i < n; ++i) sensitivity.primal_derivative(i, j) = scale[i] * im.scaled_primal[i];
    }
    if (!sensitivity.primal_derivative.allFinite()) return false;
    sensitivity.gain = sensitivity.primal_derivative.middleRows(layout.control(0), layout.control_size());
    sensitivity.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_start).count();
    return true;
  }
  const double bound_relax_factor = im.ipopt->bound_relax_factor();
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

int SolutionView::intervals() const { return layout_->intervals(); }
int SolutionView::degree() const { return layout_->degree(); }

Eigen::Map<const Eigen::VectorXd> SolutionView::state(int interval, int point) const {
  const bool inside = (interval >= 0 && interval < layout_->intervals() && point >= 0 && point <= layout_->degree()) ||
                      (interval == layout_->intervals() && point == 0);
  if (!inside)
    throw std::out_of_range("SolutionView::state(" + std::to_string(interval) + ", " + std::to_string(point) +
                            "): intervals 0.." + std::to_string(layout_->intervals() - 1) + " have points 0.." +
                            std::to_string(layout_->degree()) + ", and interval " +
                            std::to_string(layout_->intervals()) + " point 0 only");
  return {primal_->data() + layout_->state(interval, point), layout_->state_size()};
}

Eigen::Map<const Eigen::VectorXd> SolutionView::final_state() const { return state(layout_->intervals(), 0); }

Eigen::Map<const Eigen::VectorXd> SolutionView::control(int interval) const {
  if (interval < 0 || interval >= layout_->intervals())
    throw std::out_of_range("SolutionView::control(" + std::to_string(interval) + "): intervals 0.." +
                            std::to_string(layout_->intervals() - 1));
  return {primal_->data() + layout_->control(interval), layout_->control_size()};
}

SolutionView DockingSolver::view(const Eigen::VectorXd& primal) const {
  const internal::NlpLayout& layout = implementation_->nlp.nlp().layout();
  if (primal.size() != layout.variable_count())
    throw std::invalid_argument("DockingSolver::view: a primal of " + std::to_string(layout.variable_count()) +
                                " variables, got " + std::to_string(primal.size()));
  return SolutionView(layout, primal);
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

bool DockingSolver::set_ipopt_option(const std::string& name, const std::string& value) {
  return implementation_->ipopt && implementation_->ipopt->set_option(name, value);
}
bool DockingSolver::set_ipopt_option(const std::string& name, int value) {
  return implementation_->ipopt && implementation_->ipopt->set_option(name, value);
}
bool DockingSolver::set_ipopt_option(const std::string& name, double value) {
  return implementation_->ipopt && implementation_->ipopt->set_option(name, value);
}

SolveResult DockingSolver::solve(const Eigen::VectorXd& initial_state, const InitialGuess& guess) {
  Implementation& im = *implementation_;
  const internal::NlpLayout& layout = im.nlp.nlp().layout();
  SolveResult result;
  result.backend = im.backend->kind();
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
  im.scaled_primal.resize(layout.variable_count());
  im.nlp.to_scaled(guess.primal.data(), im.scaled_primal.data());
  internal::BackendStart start;
  start.primal = im.scaled_primal.data();
  if (im.has_duals(guess)) {
    start.constraint_multipliers = guess.constraint_multipliers.data();
    start.lower_multipliers = guess.lower_bound_multipliers.data();
    start.upper_multipliers = guess.upper_bound_multipliers.data();
  }
  start.barrier = guess.barrier;
  start.hessian_perturbation = guess.hessian_perturbation;
  result = im.solve_with(*im.backend, start);
  const bool gave_up = result.status == SolveStatus::kNoProgress || result.status == SolveStatus::kFailed;
  if (!gave_up || im.backend == im.ipopt.get() || !im.ipopt) return result;
  // Hand-over: Ipopt solves from the same guess, within what is left of the time budget.
  const double left = im.options.max_cpu_time - result.solve_time_s;
  if (left <= 0.0) return result;
  im.ipopt->set_limits(im.options.max_iterations, left);
  start.hand_over = true;
  SolveResult ipopt = im.solve_with(*im.ipopt, start);
  im.ipopt->set_limits(im.options.max_iterations, im.options.max_cpu_time);
  ipopt.handed_over = true;
  ipopt.first_interval_s = result.first_interval_s;
  ipopt.iterations += result.iterations;
  ipopt.damped_steps = result.damped_steps;
  ipopt.solve_time_s += result.solve_time_s;
  ipopt.callback_time_s += result.callback_time_s;
  return ipopt;
}

SolveResult DockingSolver::Implementation::solve_with(internal::Backend& solver, const internal::BackendStart& start) {
  SolveResult result;
  result.backend = solver.kind();
  const internal::BackendEnd end = solver.solve(start);
  result.status = end.status;
  result.detail = end.detail;
  result.iterations = end.iterations;
  result.damped_steps = end.damped_steps;
  result.solve_time_s = end.solve_time_s;
  result.callback_time_s = end.callback_time_s;
  result.barrier = end.barrier;
  result.hessian_perturbation = end.hessian_perturbation;
  result.step_size = end.step_size;
  if (end.primal) fill_solution(end, result);
  return result;
}

// The largest violation of a constraint row's bounds at a scaled point, in the scaled NLP's
// units (Ipopt's constr_viol; the Riccati backend's inf_pr measures its inequalities against
// their slacks instead, which agree at a solution).
double DockingSolver::Implementation::constraint_violation(const double* scaled_point) {
  nlp.constraint_bounds(constraint_lower.data(), constraint_upper.data());
  nlp.set_point(scaled_point);
  nlp.constraints(constraint_values.data());
  double violation = 0.0;
  for (int r = 0; r < nlp.constraint_count(); ++r)
    violation = std::max({violation, constraint_lower[r] - constraint_values[r], constraint_values[r] - constraint_upper[r]});
  return violation;
}

// The solution in physical units (primal, objective, trajectory on the grid it was solved on)
// and the scaled NLP's multipliers, from either backend's final iterate.
void DockingSolver::Implementation::fill_solution(const internal::BackendEnd& end, SolveResult& result) {
  const internal::NlpLayout& layout = nlp.nlp().layout();
  result.primal.resize(layout.variable_count());
  nlp.to_physical(end.primal, result.primal.data());
  result.objective = nlp.nlp().objective(result.primal.data());
  result.spatial_slack_m = nlp.nlp().largest_spatial_slack(result.primal.data());
  result.constraint_violation = constraint_violation(end.primal);
  result.constraint_multipliers = Eigen::Map<const Eigen::VectorXd>(end.constraint_multipliers, layout.constraint_count());
  result.lower_bound_multipliers = Eigen::Map<const Eigen::VectorXd>(end.lower_multipliers, layout.variable_count());
  result.upper_bound_multipliers = Eigen::Map<const Eigen::VectorXd>(end.upper_multipliers, layout.variable_count());
  const CollocationScheme& scheme = nlp.nlp().scheme();
  const internal::TimeGrid& grid = nlp.nlp().grid();
  result.first_interval_s = grid.first;
  const SolutionView solution(layout, result.primal);
  Trajectory& trajectory = result.trajectory;
  trajectory.time.resize(layout.state_node_count());
  trajectory.states.resize(layout.state_node_count(), layout.state_size());
  trajectory.controls.resize(layout.state_node_count(), layout.control_size());
  int row = 0;
  for (int k = 0; k < layout.intervals(); ++k) {
    for (int j = 0; j <= layout.degree(); ++j, ++row) {
      trajectory.time(row) = grid.start(k) + scheme.point(j) * grid.length(k);
      trajectory.states.row(row) = solution.state(k, j).transpose();
      trajectory.controls.row(row) = solution.control(k).transpose();
    }
  }
  trajectory.time(row) = grid.end();
  trajectory.states.row(row) = solution.final_state().transpose();
  trajectory.controls.row(row) = solution.control(layout.intervals() - 1).transpose();
}

SolverBackend DockingSolver::backend() const { return implementation_->backend->kind(); }

void DockingSolver::set_limits(int max_iterations, double max_cpu_time) {
  Implementation& im = *implementation_;
  im.options.max_iterations = max_iterations;
  im.options.max_cpu_time = max_cpu_time;
  if (im.riccati) im.riccati->set_limits(max_iterations, max_cpu_time);
  if (im.ipopt) im.ipopt->set_limits(max_iterations, max_cpu_time);
}

}  // namespace dockmpc
