#include "dockmpc/controller.hpp"

#include <cmath>

#include "error.hpp"

namespace dockmpc {

const char* to_string(ControllerStatus status) {
  switch (status) {
    case ControllerStatus::kSolved: return "solved";
    case ControllerStatus::kSolvedAcceptably: return "solved_acceptably";
    case ControllerStatus::kFallback: return "fallback";
    case ControllerStatus::kSafeStop: return "safe_stop";
    case ControllerStatus::kInvalidMeasurement: return "invalid_measurement";
  }
  return "unknown";
}

bool ControllerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(sample_period > 0.0) || !std::isfinite(sample_period))
    return fail("closed_loop.sample_period_s: must be finite and > 0, got " + format_number(sample_period));
  if (!(max_solve_time > 0.0) || !std::isfinite(max_solve_time))
    return fail("closed_loop.max_solve_time_s: must be finite and > 0, got " + format_number(max_solve_time));
  if (!(cold_solve_time > 0.0) || !std::isfinite(cold_solve_time))
    return fail("closed_loop.cold_solve_time_s: must be finite and > 0, got " + format_number(cold_solve_time));
  if (cold_iterations < 1) return fail("closed_loop.cold_iterations: must be >= 1, got " + std::to_string(cold_iterations));
  if (max_iterations < 1) return fail("closed_loop.max_iterations: must be >= 1, got " + std::to_string(max_iterations));
  if (max_consecutive_failures < 0)
    return fail("closed_loop.max_consecutive_failures: must be >= 0, got " + std::to_string(max_consecutive_failures));
  if (!(spatial_slack_penalty >= 0.0) || !std::isfinite(spatial_slack_penalty))
    return fail("closed_loop.spatial_slack_penalty: must be finite and >= 0, got " + format_number(spatial_slack_penalty));
  if (!(spatial_backoff >= 0.0) || !std::isfinite(spatial_backoff))
    return fail("closed_loop.spatial_backoff_m: must be finite and >= 0, got " + format_number(spatial_backoff));
  if (!(warm_start_barrier > 0.0) || !std::isfinite(warm_start_barrier))
    return fail("closed_loop.warm_start_barrier: must be finite and > 0, got " + format_number(warm_start_barrier));
  return true;
}

namespace {

DockingProblem with_soft_constraints(DockingProblem problem, const ControllerOptions& options) {
  problem.transcription.spatial_slack_penalty = options.spatial_slack_penalty;
  problem.transcription.spatial_backoff = options.spatial_backoff;
  return problem;
}

SolverOptions with_budget(SolverOptions options, const ControllerOptions& controller) {
  options.max_iterations = controller.max_iterations;
  options.max_cpu_time = controller.max_solve_time;
  return options;
}

const ControllerOptions& checked(const ControllerOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  return options;
}

}  // namespace

struct Controller::Implementation {
  Implementation(const DockingProblem& problem, const SolverOptions& solver_options, const ControllerOptions& o)
      : options(checked(o)),
        model(problem.vessel),
        solver(with_soft_constraints(problem, o), with_budget(solver_options, o)) {
    zero_command.forces = Eigen::VectorXd::Zero(model.thruster_count());
    zero_command.azimuth_rates = Eigen::VectorXd::Zero(model.azimuth_count());
  }

  // The previous plan's command at `time`, or the safe stop when there is none.
  Command plan_command(double time) const {
    if (!has_plan) return zero_command;
    const Trajectory& t = plan.trajectory;
    const double elapsed = time - plan_time;
    int row = 0;
    while (row + 1 < t.time.size() && t.time(row + 1) <= elapsed + 1e-9) ++row;
    Command command;
    command.forces = t.controls.row(row).head(model.thruster_count()).transpose();
    command.azimuth_rates = t.controls.row(row).tail(model.azimuth_count()).transpose();
    return command;
  }

  ControllerOutput fail(ControllerStatus status, double time, ControllerOutput output) {
    ++consecutive_failures;
    const bool give_up = !has_plan || consecutive_failures > options.max_consecutive_failures;
    output.status = give_up && status == ControllerStatus::kFallback ? ControllerStatus::kSafeStop : status;
    output.command = give_up ? zero_command : plan_command(time);
    output.plan_start_time = plan_time;
    return output;
  }

  ControllerOptions options;
  VesselModel model;
  DockingSolver solver;
  Command zero_command;
  SolveResult plan;
  bool has_plan = false;
  double plan_time = 0.0;
  int consecutive_failures = 0;
  bool iteration_limit_override = false;
};

Controller::Controller(const DockingProblem& problem, const SolverOptions& solver_options,
                       const ControllerOptions& options)
    : implementation_(std::make_unique<Implementation>(problem, solver_options, options)) {}

Controller::~Controller() = default;

const Trajectory& Controller::plan() const { return implementation_->plan.trajectory; }
void Controller::reset() {
  implementation_->has_plan = false;
  implementation_->consecutive_failures = 0;
}
void Controller::set_iteration_limit(int iterations) {
  implementation_->iteration_limit_override = iterations > 0;
  if (iterations > 0) implementation_->solver.set_ipopt_option("max_iter", iterations);
}

ControllerOutput Controller::step(double time, const Eigen::VectorXd& measured_state) noexcept {
  Implementation& im = *implementation_;
  ControllerOutput output;
  try {
    if (measured_state.size() != im.model.state_size() || !measured_state.allFinite() || !std::isfinite(time))
      return im.fail(ControllerStatus::kInvalidMeasurement, time, output);

    const bool warm = im.has_plan && im.options.warm_start != WarmStart::kCold;
    const bool with_duals = warm && (im.options.warm_start == WarmStart::kShiftedPrimalDual ||
                                     im.options.warm_start == WarmStart::kPreviousPrimalDual);
    const double shift = im.options.warm_start == WarmStart::kPreviousPrimalDual ? 0.0 : time - im.plan_time;
    InitialGuess guess;
    if (warm) {
      guess = im.solver.shifted_guess(im.plan, shift, measured_state, with_duals);
    } else {
      guess.primal = im.solver.trivial_guess(measured_state);
    }
    const double barrier = warm ? im.options.warm_start_barrier : 0.1;
    im.solver.set_ipopt_option("max_cpu_time", warm ? im.options.max_solve_time : im.options.cold_solve_time);
    if (!im.iteration_limit_override)
      im.solver.set_ipopt_option("max_iter", warm ? im.options.max_iterations : im.options.cold_iterations);
    im.solver.set_ipopt_option("mu_init", barrier);
    im.solver.set_ipopt_option("warm_start_bound_push", warm ? barrier : 1e-3);
    im.solver.set_ipopt_option("warm_start_slack_bound_push", warm ? barrier : 1e-3);
    im.solver.set_ipopt_option("warm_start_mult_bound_push", warm ? barrier : 1e-3);
    if (warm && !with_duals) {
      im.solver.set_ipopt_option("bound_push", barrier);
      im.solver.set_ipopt_option("bound_frac", barrier);
    } else {
      im.solver.set_ipopt_option("bound_push", 1e-2);
      im.solver.set_ipopt_option("bound_frac", 1e-2);
    }

    SolveResult result = im.solver.solve(measured_state, guess);
    output.solver_status = result.status;
    output.iterations = result.iterations;
    output.solve_time_s = result.solve_time_s;
    if (!result.succeeded()) return im.fail(ControllerStatus::kFallback, time, output);

    output.status = result.status == "Solve_Succeeded" ? ControllerStatus::kSolved : ControllerStatus::kSolvedAcceptably;
    im.plan = std::move(result);
    im.has_plan = true;
    im.plan_time = time;
    im.consecutive_failures = 0;
    output.command = im.plan_command(time);
    output.plan_start_time = time;
    return output;
  } catch (...) {
    // Nothing escapes into the caller's loop: any failure becomes a fallback.
    try {
      return im.fail(ControllerStatus::kFallback, time, output);
    } catch (...) {
      return output;
    }
  }
}

}  // namespace dockmpc
