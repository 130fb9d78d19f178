#include "dockmpc/controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <vector>

#include "braking_stop.hpp"
#include "command_limits.hpp"
#include "dockmpc/geometry.hpp"
#include "dockmpc/land.hpp"
#include "dockmpc/model/field_error.hpp"
#include "prediction.hpp"
#include "regions/geometry.hpp"
#include "regions/region_planner.hpp"

namespace dockmpc {

const char* to_string(ControllerStatus status) {
  switch (status) {
    case ControllerStatus::kSolved: return "solved";
    case ControllerStatus::kSolvedAcceptably: return "solved_acceptably";
    case ControllerStatus::kRealTimeIterate: return "real_time_iterate";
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
  if (real_time_iterations < 0 || real_time_iterations > 100)
    return fail("closed_loop.real_time_iterations: must lie within [0, 100], got " + std::to_string(real_time_iterations));
  if (!(real_time_max_violation > 0.0) || !std::isfinite(real_time_max_violation))
    return fail("closed_loop.real_time_max_violation: must be finite and > 0, got " +
                format_number(real_time_max_violation));
  if (!(real_time_short_step >= 0.0 && real_time_short_step <= 1.0))
    return fail("closed_loop.real_time_short_step: must lie within [0, 1], got " + format_number(real_time_short_step));
  if (max_consecutive_failures < 0)
    return fail("closed_loop.max_consecutive_failures: must be >= 0, got " + std::to_string(max_consecutive_failures));
  if (!(speed_slack_penalty >= 0.0) || !std::isfinite(speed_slack_penalty))
    return fail("closed_loop.speed_slack_penalty: must be finite and >= 0, got " + format_number(speed_slack_penalty));
  if (!(spatial_slack_penalty >= 0.0) || !std::isfinite(spatial_slack_penalty))
    return fail("closed_loop.spatial_slack_penalty: must be finite and >= 0, got " + format_number(spatial_slack_penalty));
  if (!(spatial_backoff >= 0.0) || !std::isfinite(spatial_backoff))
    return fail("closed_loop.spatial_backoff_m: must be finite and >= 0, got " + format_number(spatial_backoff));
  if (!(warm_start_barrier > 0.0) || !std::isfinite(warm_start_barrier))
    return fail("closed_loop.warm_start_barrier: must be finite and > 0, got " + format_number(warm_start_barrier));
  if (hold_after_plans < 1)
    return fail("closed_loop.hold_after_plans: must be >= 1, got " + std::to_string(hold_after_plans));
  if (!(hold_distance > 0.0) || !std::isfinite(hold_distance))
    return fail("closed_loop.hold_distance_m: must be finite and > 0, got " + format_number(hold_distance));
  if (!(hold_heading > 0.0) || !std::isfinite(hold_heading))
    return fail("closed_loop.hold_heading_deg: must be finite and > 0, got " + format_number(hold_heading * 180.0 / std::numbers::pi));
  if (!(hold_progress > 0.0) || !std::isfinite(hold_progress))
    return fail("closed_loop.hold_progress_m: must be finite and > 0, got " + format_number(hold_progress));
  std::string region_error;
  if (regions.source == RegionSource::kCorridor && !regions.corridor.IsValid(&region_error))
    return fail("regions.corridor." + region_error);
  if (regions.source == RegionSource::kSensed && !regions.sensed.IsValid(&region_error))
    return fail("regions." + region_error);
  if (!(berth_pull_time_constant >= 0.0) || !std::isfinite(berth_pull_time_constant))
    return fail("closed_loop.berth_pull_time_constant_s: must be finite and >= 0, got " +
                format_number(berth_pull_time_constant));
  if (!(replan_slack >= 0.0) || !std::isfinite(replan_slack))
    return fail("closed_loop.replan_slack_m: must be finite and >= 0, got " + format_number(replan_slack));
  if (!(max_plan_slack >= 0.0) || !std::isfinite(max_plan_slack))
    return fail("closed_loop.max_plan_slack_m: must be finite and >= 0, got " + format_number(max_plan_slack));
  if (!(replan_wait >= 0.0) || !std::isfinite(replan_wait))
    return fail("closed_loop.replan_wait_s: must be finite and >= 0, got " + format_number(replan_wait));
  if (!stall.IsValid(&region_error)) return fail("closed_loop.stall." + region_error);
  if (!regions.route.IsValid(&region_error)) return fail("regions.route." + region_error);
  return estimator.IsValid(error);
}

const char* to_string(RegionSource source) {
  switch (source) {
    case RegionSource::kGiven: return "given";
    case RegionSource::kCorridor: return "corridor";
    case RegionSource::kSensed: return "sensed";
  }
  return "given";
}

bool StallOptions::IsValid(std::string* error) const {
  auto check = [&](const char* name, double value) {
    if (value > 0.0 && std::isfinite(value)) return true;
    if (error) *error = std::string(name) + ": must be finite and > 0, got " + format_number(value);
    return false;
  };
  return check("time_s", time) && check("distance_m", distance) && check("progress_m", progress) &&
         check("plan_reach_m", plan_reach) && check("berth_position_m", berth_position) &&
         check("berth_heading_deg", berth_heading * 180.0 / std::numbers::pi);
}

CostWeights with_berth_pull(CostWeights weights, const ControllerOptions& options) {
  if (weights.berth_weight > 0.0 || options.berth_pull_time_constant <= 0.0) return weights;
  const double tau = options.berth_pull_time_constant;
  weights.berth_weight = 2.0 * std::max(weights.velocity(0), weights.velocity(1)) / (tau * tau);
  weights.berth_radius = 1.0;
  return weights;
}

namespace {

// The corridor's last region holds the berth with the plans' back-off to spare.
RegionOptions with_berth_margin(RegionOptions options, double backoff) {
  options.corridor.berth_margin = std::max(options.corridor.berth_margin, backoff);
  return options;
}

DockingProblem with_soft_constraints(DockingProblem problem, const ControllerOptions& options) {
  problem.transcription.spatial_slack_penalty = options.spatial_slack_penalty;
  problem.transcription.speed_slack_penalty = options.speed_slack_penalty;
  problem.transcription.spatial_backoff = options.spatial_backoff;
  problem.weights = with_berth_pull(problem.weights, options);
  problem.region_faces = internal::RegionPlanner::faces_needed(problem, options.regions);
  problem.region = internal::RegionPlanner::placeholder_region(problem);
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

// The command of `plan` `elapsed` seconds into it (the control of the interval holding that
// time), optionally corrected by `gain` for the deviation of `measured` from the plan's state
// then, and clipped to the thruster limits.
class CommandLaw {
 public:
  // `status`: the thrusters as last reported, applied to every command (internal::applied_force).
  CommandLaw(const VesselModel& model, const std::vector<ThrusterStatus>& status)
      : model_(model), status_(status), reference_(Eigen::VectorXd::Zero(model.state_size())),
        control_(model.control_size()) {}

  bool apply(const DockingSolver& solver, const SolveResult& plan, double elapsed, const Eigen::MatrixXd* gain,
             const Eigen::VectorXd* measured, Command& command) {
    const Trajectory& t = plan.trajectory;
    int row = 0;
    while (row + 1 < t.time.size() && t.time(row + 1) <= elapsed + 1e-9) ++row;
    control_ = t.controls.row(row).transpose();
    const bool correct = gain != nullptr && measured != nullptr;
    if (correct) {
      solver.state_at(plan, elapsed, reference_);
      StateVector<double> deviation = *measured - reference_;
      deviation(kHeading) = wrap_heading(deviation(kHeading));
      // Into a vector of fixed capacity: `control_ += *gain * deviation` evaluates the product
      // into a temporary of the gain's dynamic size, which allocates where the compiler does not
      // elide it (with -mavx2 -mfma); summed in the same order as that temporary.
      ControlVector<double> correction(control_.size());
      correction.noalias() = *gain * deviation;
      control_ += correction;
    }
    command.forces.resize(model_.thruster_count());
    command.azimuth_rates.resize(model_.azimuth_count());
    for (int i = 0; i < model_.thruster_count(); ++i)
      command.forces(i) = internal::applied_force(model_, i, control_(model_.force_control(i)), status_[i]);
    for (int a = 0; a < model_.azimuth_count(); ++a)
      command.azimuth_rates(a) =
          internal::applied_rate(model_, a, control_(model_.rate_control(a)), status_[model_.azimuth_thruster(a)]);
    return correct;
  }

 private:
  const VesselModel& model_;
  const std::vector<ThrusterStatus>& status_;
  Eigen::VectorXd reference_;
  ControlVector<double> control_;
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

struct Controller::Implementation {
  Implementation(const DockingProblem& problem, const SolverOptions& solver_options, const ControllerOptions& o)
      : options(checked(o)),
        model(problem.vessel),
        solver(with_soft_constraints(problem, o), with_budget(solver_options, o)),
        estimator(problem.vessel, o.estimator),
        thruster_status(model.thruster_count(), ThrusterStatus::kWorking),
        law(model, thruster_status),
        problem_dock_pose(problem.dock_pose),
        horizon(problem.transcription.horizon),
        regions(problem, with_berth_margin(o.regions, o.spatial_backoff), model.safety_boundary()),
        given_region(ConvexRegion::from_vertices(internal::RegionPlanner::placeholder_region(problem), "region")) {
    zero_command.forces = Eigen::VectorXd::Zero(model.thruster_count());
    zero_command.azimuth_rates = Eigen::VectorXd::Zero(model.azimuth_count());
    last_measurement = Eigen::VectorXd::Zero(model.state_size());
    sent_command = zero_command;
  }

  // The state to plan from: the estimator's after it takes in the measurement (and the command
  // held since the last one), with its disturbance handed to the solver; else the measurement.
  const Eigen::VectorXd& estimate(double time, const Eigen::VectorXd& measured) {
    if (!options.estimator.enabled || !estimator.update(time, measured, sent_command)) return measured;
    solver.set_disturbance(estimator.disturbance());
    return estimator.state();
  }

  bool uses_sensitivity() const {
    return options.sensitivity_fallback || options.feedback == FeedbackScheme::kAdvancedStep;
  }

  // The budget of a warm or a cold solve, and where its start lies (a warm start's barrier; the
  // backend translates it, DockingSolver::solve). Returns whether the solve is real-time
  // iterations' (capped at real_time_iterations, its iterate flown).
  bool configure(bool warm, InitialGuess& guess, bool converge = false) {
    const bool real_time = warm && options.real_time_iterations > 0 && !thrusters_changed && !converge;
    const int warm_iterations = real_time ? options.real_time_iterations : options.max_iterations;
    const int iterations = iteration_limit_override ? iteration_limit : (warm ? warm_iterations : options.cold_iterations);
    solver.set_limits(iterations, warm ? options.max_solve_time : options.cold_solve_time);
    guess.barrier = warm ? options.warm_start_barrier : 0.0;
    // Real-time iterations are one Newton iteration spread over the samples: each continues the
    // last one's regularisation (Trondheim in current run 48: started afresh every sample, the
    // ladder 1e-4, 1e-2, 1 overshot what the Hessian needed and the plan crept the last 15 m for 250 s).
    guess.hessian_perturbation = real_time ? hessian_perturbation : 0.0;
    return real_time && !iteration_limit_override;
  }

  // Solves from `state` at `time`, warm-started from the current plan as the options say.
  SolveResult solve_from(double time, const Eigen::VectorXd& state) {
    const bool warm = has_plan() && options.warm_start != WarmStart::kCold;
    const bool with_duals = warm && (options.warm_start == WarmStart::kShiftedPrimalDual ||
                                     options.warm_start == WarmStart::kFixedGrid ||
                                     options.warm_start == WarmStart::kPreviousPrimalDual);
    const double shift = options.warm_start == WarmStart::kPreviousPrimalDual ? 0.0 : time - plan_time;
    InitialGuess guess;
    if (warm) {
      guess = solver.shifted_guess(plan, shift, state, with_duals, options.warm_start == WarmStart::kFixedGrid);
    } else {
      guess.primal = solver.trivial_guess(state);
    }
    const bool real_time = configure(warm, guess);
    // Stuck (no progress for stall.time), nodes are pushed into the next overlap at the pace (HandOver).
    const bool stuck = options.stall.enabled && has_stall_reference && time - progress_since >= options.stall.time;
    corridor_replanned = false;
    if (corridor_outstayed(time) || corridor_replan_requested) {
      regions.reset();
      corridor_replanned = true;
      corridor_replan_after = time + options.regions.corridor.replan_interval;
    }
    corridor_replan_requested = false;
    regions.assign(state, guess.first_interval_s, !holding, solver, {has_plan() ? &plan : nullptr, time - plan_time, stuck});
    stall_recovery = false;
    left_region_recovery = false;
    plan_rejected = false;
    failure_recovery = false;
    iterate_corrected = false;
    own_solve_iterations = 0;
    if (injected_failure) {
      SolveResult failed;
      failed.detail = "Injected_Failure";
      failed.status = SolveStatus::kFailed;
      return failed;
    }
    SolveResult result = solver.solve(state, guess);
    if (real_time && off_the_dynamics(result)) result = corrected(state, warm, guess, std::move(result));
    else if (real_time && cut_short(result)) result = lengthened(state, warm, std::move(result));
    own_solve_iterations = result.iterations;
    // Holding, the plan is flown as solved: no recovery from other guesses.
    if (!holding && usable(result)) {
      if (options.stall.enabled && stalled(time, state, result)) {
        stall_recovery = true;
        result = plan_from_other_guesses(state, std::move(result));
      } else if (leaves_region(time, result)) {
        left_region_recovery = true;
        result = plan_from_other_guesses(state, std::move(result));
        // Nothing better: the slack is the vessel's (pushed out, or its momentum); not again soon.
        if (result.spatial_slack_m > options.replan_slack) replan_after = time + options.replan_wait;
      }
      reject_if_far_out(state, result);
    }
    // This failure would give up (the safe stop): the other guesses first, at most once per
    // replan_wait (channel water run 113: every warm solve hit the iteration limit from 60 s to
    // 355 s, and the thrusters idled for 289 steps).
    if (!holding && !usable(result) && (!has_plan() || consecutive_failures >= options.max_consecutive_failures) &&
        time >= failure_retry_after) {
      failure_recovery = true;
      failure_retry_after = time + options.replan_wait;
      result = plan_from_other_guesses(state, std::move(result));
      reject_if_far_out(state, result);
    }
    if (result.succeeded()) thrusters_changed = false;
    hessian_perturbation = result.hessian_perturbation;
    return result;
  }

  // A real-time iterate further from the dynamics than real_time_max_violation, and how many
  // rounds of real_time_iterations Newton steps may bring it within before the step converges
  // instead. Measured (Trondheim in current run 68, one step a sample): the corrections that
  // came within took 2-11 rounds (a violation of 2-4 falling slowly at first, then at once);
  // the one that did not crawled from 1.45 to 1.37 in 200.
  static constexpr int kCorrectionRounds = 20;
  bool off_the_dynamics(const SolveResult& result) const {
    return result.status == SolveStatus::kMaximumIterations && !(result.constraint_violation <= options.real_time_max_violation);
  }

  // A real-time step whose last Newton step was cut short (real_time_short_step, off by default)
  // takes real_time_iterations more from its iterate, once, and flies it if it is usable.
  // Measured (one step a sample): Trondheim in current's first 100 dock at a median of 207.3 s
  // against 215.4 s; the reference with faults' first 200 let S_b out in 4 runs against 2
  // (docs/benchmarks.md, session 27).
  bool cut_short(const SolveResult& result) const {
    return result.status == SolveStatus::kMaximumIterations && result.step_size < options.real_time_short_step;
  }
  SolveResult lengthened(const Eigen::VectorXd& state, bool warm, SolveResult result) {
    InitialGuess more = continuation(warm, result);
    SolveResult next = solver.solve(state, more);
    if (!usable(next)) {
      result.solve_time_s += next.solve_time_s;
      result.iterations += next.iterations;
      return result;
    }
    next.solve_time_s += result.solve_time_s;
    next.iterations += result.iterations;
    return next;
  }

  // The start of more Newton steps from a real-time iterate: its primal and dual values, its
  // grid and its regularisation.
  InitialGuess continuation(bool warm, const SolveResult& result) {
    InitialGuess more;
    more.primal = result.primal;
    more.constraint_multipliers = result.constraint_multipliers;
    more.lower_bound_multipliers = result.lower_bound_multipliers;
    more.upper_bound_multipliers = result.upper_bound_multipliers;
    more.first_interval_s = result.first_interval_s;
    configure(warm, more);
    more.hessian_perturbation = result.hessian_perturbation;
    return more;
  }

  // An iterate off the dynamics is not a plan to fly: more Newton steps from it (its primal and
  // dual values), real_time_iterations at a time, until it is within the bound (at most
  // kCorrectionRounds rounds and max_iterations in all); failing that, the step converges from
  // its start `guess`. The result's iterations and solve time are the step's in all.
  SolveResult corrected(const Eigen::VectorXd& state, bool warm, InitialGuess& guess, SolveResult result) {
    iterate_corrected = true;
    double spent = result.solve_time_s;
    int iterations = result.iterations;
    auto solve_again = [&](const InitialGuess& start) {
      result = solver.solve(state, start);
      spent += result.solve_time_s;
      iterations += result.iterations;
    };
    for (int round = 0; round < kCorrectionRounds && off_the_dynamics(result) && iterations < options.max_iterations;
         ++round) {
      solve_again(continuation(warm, result));
    }
    if (off_the_dynamics(result) || !usable(result)) {
      configure(warm, guess, true);
      solve_again(guess);
    }
    result.solve_time_s = spent;
    result.iterations = iterations;
    return result;
  }

  // A solved plan more than max_plan_slack out of its regions beyond what the vessel's own S_b
  // needs is a failed solve (ControllerOptions::max_plan_slack), unless the land is charted and
  // the plan keeps S_b spatial_backoff from it at every node while the vessel's own S_b is clear
  // of it (clear_of_land): the regions are
  // convex pieces of the water, not its edge (marina water run 18 turned 10 m out of its region
  // with S_b 3 m clear of the land and docked; refused, it stopped 116 m off).
  void reject_if_far_out(const Eigen::VectorXd& state, SolveResult& result) {
    if (!usable(result) || options.max_plan_slack <= 0.0) return;
    if (result.spatial_slack_m <= own_slack(state) + options.max_plan_slack) return;
    if (const std::vector<LandPolygon>* land = regions.charted_land(); land && clear_of_land(*land, state, result)) return;
    plan_rejected = true;
    result.status = SolveStatus::kFailed;
    result.detail = "Plan_Leaves_Region";
  }

  // Whether S_b is off the land now, and at every node of the plan keeps the spatial back-off
  // from it as the plan's rows keep it inside a region (marina water run 165 flew plans 0.22 m
  // from the land at their nodes, and S_b went 0.25 m onto it between them).
  bool clear_of_land(const std::vector<LandPolygon>& land, const Eigen::VectorXd& state, const SolveResult& result) const {
    const std::vector<Eigen::Vector2d>& boundary = model.safety_boundary();
    if (touches_land(land, placed(boundary, state.head<3>()))) return false;
    const Eigen::MatrixXd& states = result.trajectory.states;
    for (Eigen::Index row = 0; row < states.rows(); ++row) {
      const std::vector<Eigen::Vector2d> node = placed(boundary, states.row(row).head<3>().transpose());
      if (touches_land(land, node) || land_distance(land, node) < options.spatial_backoff) return false;
    }
    return true;
  }

  // The slack the vessel's own S_b needs now [m]: how far it lies beyond the region it is in,
  // less the spatial back-off (0 inside). A plan cannot need less.
  double own_slack(const Eigen::VectorXd& state) const {
    const ConvexRegion* region = options.regions.source == RegionSource::kGiven ? &given_region : regions.current();
    if (!region) return 0.0;
    return std::max(0.0, options.spatial_backoff -
                             internal::boundary_distance(*region, model.safety_boundary(), state.head<3>()));
  }

  // The vessel has been held in the safe stop for more than replan_after_safe_stops steps with a
  // corridor planned before: its regions, not the pose, may be what keeps every solve from
  // converging (channel run 906 of the fault-tolerant configuration), so a new corridor from here.
  bool corridor_outstayed(double time) const {
    const CorridorOptions& corridor = options.regions.corridor;
    return corridor_may_replan(time) && corridor.replan_after_safe_stops > 0 &&
           consecutive_failures > options.max_consecutive_failures + corridor.replan_after_safe_stops;
  }
  // A corridor planned before, and none planned anew within replan_interval.
  bool corridor_may_replan(double time) const {
    return options.regions.source == RegionSource::kCorridor && regions.corridor() != nullptr &&
           time >= corridor_replan_after;
  }

  // A plan that lets S_b out of its regions where it need not: the soft constraints' local
  // minimum of a turn swept through a face (breakwater run 125).
  bool leaves_region(double time, const SolveResult& result) const {
    return options.replan_slack > 0.0 && result.spatial_slack_m > options.replan_slack && time >= replan_after;
  }

  // Progress is the route's (or the fall of the distance to the berth); a stall is no progress
  // for stall.time, far from the berth, with a plan that stays (or, without a route, waits);
  // near the berth, a rest off it (rests_off_the_berth).
  bool stalled(double time, const Eigen::VectorXd& state, const SolveResult& result) {
    const Eigen::Vector2d position = state.head<2>();
    const Eigen::Vector2d berth = problem_dock_pose.head<2>();
    const double distance = (position - berth).norm();
    const double advance = regions.route() ? regions.route_progress() : -distance;
    const Trajectory& plan_path = result.trajectory;
    const bool near = distance <= options.stall.distance;
    if (!has_stall_reference || !near) off_berth_since = time;
    else if (rests_off_the_berth(time, state, plan_path)) return true;
    if (!has_stall_reference || advance > stall_advance + options.stall.progress || (near && regions.route())) {
      has_stall_reference = true;
      stall_advance = advance;
      stall_since = progress_since = time;
      remember_promise(time, distance, plan_path);
      return false;
    }
    // Near the berth is no stall; without a route it does not restart the search either: a
    // vessel that swings through the berth and out again every minute is stalled (reference calm
    // run 231 swung 2-17 m about it for 230 s, its azimuths idle at zero thrust). With a route
    // the search restarts there (the route's progress, not the distance, is its measure).
    if (near) {
      progress_since = time;
      return false;
    }
    if (time - stall_since < options.stall.time) return false;
    const bool promise_due = std::abs(time - promised_time) <= options.sample_period;
    const bool promise_broken =
        promise_due && distance > promised_distance + std::max(options.stall.progress, 0.5 * (promised_from - promised_distance));
    stall_since = time;  // found: the next one is looked for after another stall.time
    remember_promise(time, distance, plan_path);
    // A plan that ends where it starts stays; without a route, so does one that comes no nearer
    // the berth in its next stall.time (it ends at the berth, but later every step: the
    // reference with the path margin, run 14, waited 200 s 100 m off), and so do the plans of a
    // vessel that made less than half the progress its plan of stall.time ago promised (and
    // not within stall.progress of it).
    const double reach = std::min(options.stall.plan_reach, 0.5 * distance);
    const Eigen::Vector2d end = plan_path.states.bottomRows<1>().leftCols<2>().transpose();
    if ((end - position).norm() <= reach) return true;
    if (regions.route()) return false;
    if (promised_distance >= distance - reach) return true;  // this plan's own word, just remembered
    return promise_broken;
  }

  // Near the berth but off it, a plan that means to close less than half the way for
  // stall.time is a rest, not an approach: the reference with faults and the fault envelope,
  // run 104, came to rest 0.32 m and 6.1 deg off with every thrust at zero, each plan "solved"
  // (an idle azimuth's saddle: at zero thrust its angle is free). A vessel swinging through the
  // berth (reference calm run 231) plans to it, so it is not one.
  bool rests_off_the_berth(double time, const Eigen::VectorXd& state, const Trajectory& plan) {
    const double error = berth_error(state.head<3>());
    const double planned = berth_error(plan.states.bottomRows<1>().leftCols<3>().transpose());
    if (error <= 1.0 || planned < 0.5 * error) off_berth_since = time;
    if (time - off_berth_since < options.stall.time) return false;
    off_berth_since = time;  // the next one after another stall.time
    return true;
  }

  // `pose`'s distance [m] and heading error [rad, >= 0] from the berth.
  struct BerthOffset {
    double distance, heading;
  };

  // How far `pose` is from the berth in units of the stall rule's berth tolerances (1: at them).
  double berth_error(const Eigen::Vector3d& pose) const {
    const BerthOffset offset = berth_offset(pose);
    return std::max(offset.distance / options.stall.berth_position, offset.heading / options.stall.berth_heading);
  }

  BerthOffset berth_offset(const Eigen::Vector3d& pose) const {
    const Eigen::Vector3d& dock = problem_dock_pose;
    return {std::hypot(pose(kNorth) - dock(0), pose(kEast) - dock(1)), std::abs(wrap_heading(pose(kHeading) - dock(2)))};
  }

  // Where `plan` puts the vessel `after` seconds from its start (its first node at or beyond).
  static Eigen::Vector2d planned_position(const Trajectory& plan, double after) {
    Eigen::Index node = 0;
    while (node + 1 < plan.time.size() && plan.time(node) < after) ++node;
    return plan.states.row(node).head<2>().transpose();
  }

  // The plan's word at `time`: how far from the berth it puts the vessel stall.time later.
  void remember_promise(double time, double distance, const Trajectory& plan) {
    promised_time = time + options.stall.time;
    promised_from = distance;
    promised_distance = (planned_position(plan, options.stall.time) - problem_dock_pose.head<2>()).norm();
  }

  // Cold solves from four other guesses; the lowest cost of those and `best` wins (any solved one
  // when `best` failed).
  SolveResult plan_from_other_guesses(const Eigen::VectorXd& state, SolveResult best) {
    const Eigen::Vector3d start = state.head<3>();
    const Eigen::Vector2d berth = problem_dock_pose.head<2>();
    const double speed = regions.pace();
    // The way in: the route's reference, or straight at the berth, at the nominal pace.
    const double branch = regions.route() ? regions.route_branch(start(2)) : 0.0;
    const Eigen::Vector2d towards = berth - start.head<2>();
    const double length = towards.norm();
    const double heading = start(2) + wrap_heading(problem_dock_pose(2) - start(2));
    auto way_in = [&](double t) -> Eigen::Vector3d {
      if (regions.route()) return regions.route_pose(branch, std::max(t, 0.0));
      const double w = length > 0.0 ? std::clamp(speed * t, 0.0, length) / length : 1.0;
      const Eigen::Vector2d p = start.head<2>() + w * towards;
      return {p.x(), p.y(), start(2) + w * (heading - start(2))};
    };
    // Astern first: 30 m astern at 0.5 m/s along the heading, then at rest.
    auto astern = [&](double t) -> Eigen::Vector3d {
      const double back = std::clamp(0.5 * t, 0.0, 30.0);
      return {start(0) - back * std::cos(start(2)), start(1) - back * std::sin(start(2)), start(2)};
    };
    // A turn on the spot towards the way in 60 s ahead, at 1 deg/s, the short way (at most half a
    // turn) or the long way round (where the short way sweeps the bow through a face).
    const Eigen::Vector3d ahead = way_in(60.0);
    const double bearing = std::atan2(ahead(1) - start(1), ahead(0) - start(0));
    const double short_turn = wrap_heading(bearing - start(2));
    const double long_turn = short_turn - std::copysign(2.0 * std::numbers::pi, short_turn);
    auto on_the_spot = [&](double turn) {
      return [turn, &start](double t) -> Eigen::Vector3d {
        const double turned = std::copysign(std::min(std::abs(turn), std::clamp(t, 0.0, 1e9) * std::numbers::pi / 180.0), turn);
        return {start(0), start(1), start(2) + turned};
      };
    };
    for (const auto& path : {std::function<Eigen::Vector3d(double)>(way_in), std::function<Eigen::Vector3d(double)>(astern),
                             std::function<Eigen::Vector3d(double)>(on_the_spot(short_turn)),
                             std::function<Eigen::Vector3d(double)>(on_the_spot(long_turn))}) {
      InitialGuess guess;
      guess.primal = solver.path_guess(state, path);
      configure(false, guess);
      // A cold start's iterations, a warm step's time: a recovery step takes at most five solve
      // budgets (the first solve and four others), once per stall.time or replan_wait.
      solver.set_limits(iteration_limit_override ? iteration_limit : options.cold_iterations, options.max_solve_time);
      SolveResult candidate = solver.solve(state, guess);
      if (candidate.succeeded() && (!best.succeeded() || candidate.objective < best.objective)) {
        candidate.solve_time_s += best.solve_time_s;
        best = std::move(candidate);
      } else {
        best.solve_time_s += candidate.solve_time_s;
      }
    }
    return best;
  }

  void record(const SolveResult& result, ControllerOutput& output) const {
    output.solver_status = result.detail;
    output.own_solve_iterations = own_solve_iterations;
    output.iterations = result.iterations;
    output.solve_time_s = result.solve_time_s;
  }
  static ControllerStatus solved_status(const SolveResult& result) {
    if (result.status == SolveStatus::kMaximumIterations) return ControllerStatus::kRealTimeIterate;
    return result.status == SolveStatus::kSolved ? ControllerStatus::kSolved : ControllerStatus::kSolvedAcceptably;
  }

  // A plan to fly: a solved one, or with real-time iterations a warm solve's iterate that ran
  // out of its steps (finite: the solver's last accepted point).
  bool usable(const SolveResult& result) const {
    if (result.succeeded()) return true;
    return options.real_time_iterations > 0 && result.status == SolveStatus::kMaximumIterations &&
           result.primal.size() > 0 && result.primal.allFinite();
  }

  // After a failure: whether the plan still reaches the berth by the end of its horizon; after
  // hold_after_plans plans in a row that do not, hold where the vessel is (from the next solve).
  void check_reach(double time, const Eigen::VectorXd& state) {
    const bool failure = std::any_of(thruster_status.begin(), thruster_status.end(),
                                     [](ThrusterStatus t) { return t != ThrusterStatus::kWorking; });
    if (!failure || holding) return;
    unreachable_plans = reaches_or_makes_way(state, plan) ? 0 : unreachable_plans + 1;
    if (unreachable_plans < options.hold_after_plans) return;
    // Before holding, the berth is tried from the other guesses (at most once per replan_wait):
    // a plan stuck in a local minimum, not the thrust that is left, may be what does not reach
    // (reference fault run 16 with the fault envelope: a plan at rest in a corner since t = 0).
    if (time >= reach_retry_after) {
      reach_retry_after = time + options.replan_wait;
      SolveResult best = plan_from_other_guesses(state, plan);
      reach_recovery = true;
      if (reaches_or_makes_way(state, best)) {
        plan = std::move(best);
        unreachable_plans = 0;
        return;
      }
    }
    // The corridor planned before the fault may be what the plans cannot follow with the thrust
    // left: first a new one from here (CorridorOptions::replan_before_holding).
    if (corridor_may_replan(time) && options.regions.corridor.replan_before_holding) {
      corridor_replan_requested = true;
      unreachable_plans = 0;
      return;
    }
    holding = true;
    solver.set_dock_pose(state.head<3>());
  }

  // Whether the plan ends at the berth, or hold_progress nearer to it than the vessel is now.
  bool reaches_or_makes_way(const Eigen::VectorXd& state, const SolveResult& result) const {
    if (reaches_berth(result)) return true;
    const Eigen::Vector2d end = result.trajectory.states.bottomRows<1>().leftCols<2>().transpose();
    return distance_to_go(end) <= distance_to_go(state.head<2>()) - options.hold_progress;
  }

  // [m] from `point` to the berth: along the route ahead of the vessel's progress, or straight.
  double distance_to_go(const Eigen::Vector2d& point) const {
    if (const Route* route = regions.route()) return route->length() - route->arc_of(point, regions.route_progress());
    return (point - problem_dock_pose.head<2>()).norm();
  }

  bool reaches_berth(const SolveResult& result) const {
    const BerthOffset end = berth_offset(result.trajectory.states.bottomRows<1>().leftCols<3>().transpose());
    return end.distance <= options.hold_distance && end.heading <= options.hold_heading;
  }

  // The sensitivity of a fresh solution (when the options use it); its time goes to `output`.
  bool compute_gain(const SolveResult& result, Sensitivity& gain, ControllerOutput& output) {
    if (!uses_sensitivity()) return false;
    const auto start = std::chrono::steady_clock::now();
    const bool ok = solver.sensitivity(result, gain);
    output.sensitivity_time_s += seconds_since(start);
    return ok;
  }

  // The fallback: the previous plan's command at `time`, corrected for `measured` when allowed
  // with the plan's first-control gain K; the safe stop when there is no plan or too many
  // failures in a row. (Not the plan's gain at that time, dU(t)/dx0 (dX(t)/dx0)^-1: where a
  // state bound holds the plan, dX(t)/dx0 is near-singular and that gain explodes; measured,
  // it drove the Trondheim approach past its speed limit into a run of failed solves.)
  void fail(ControllerStatus status, double time, ControllerOutput& output, const Eigen::VectorXd* measured = nullptr) {
    ++consecutive_failures;
    const bool give_up = !has_plan() || consecutive_failures > options.max_consecutive_failures;
    output.status = give_up && status == ControllerStatus::kFallback ? ControllerStatus::kSafeStop : status;
    if (give_up) {
      output.command = options.safe_stop == SafeStop::kBrake && measured != nullptr
                           ? internal::braking_command(model, thruster_status, *measured)
                           : zero_command;
    } else {
      const bool correct = uses_sensitivity() && plan_gain_valid && measured != nullptr;
      output.sensitivity_corrected =
          law.apply(solver, plan, time - plan_time, correct ? &plan_gain.gain : nullptr, measured, output.command);
    }
    output.plan_start_time = plan_time;
  }

  void solve_at_measurement(double time, const Eigen::VectorXd& measured, std::chrono::steady_clock::time_point start,
                            ControllerOutput& output) {
    SolveResult result = solve_from(time, measured);
    record(result, output);
    output.stall_recovery = stall_recovery;
    output.left_region_recovery = left_region_recovery;
    output.plan_rejected = plan_rejected;
    output.failure_recovery = failure_recovery;
    output.iterate_corrected = iterate_corrected;
    output.corridor_replanned = corridor_replanned;
    reach_recovery = false;
    if (!usable(result)) {
      fail(ControllerStatus::kFallback, time, output, &measured);
      output.feedback_latency_s = seconds_since(start);
      return;
    }
    output.status = solved_status(result);
    plan = std::move(result);
    phase = PlanPhase::kFlying;
    plan_time = time;
    consecutive_failures = 0;
    check_reach(time, measured);
    output.reach_recovery = reach_recovery;
    law.apply(solver, plan, 0.0, nullptr, nullptr, output.command);
    output.plan_start_time = time;
    output.feedback_latency_s = seconds_since(start);
    // After the command: the gain is needed only if a later solve fails.
    plan_gain_valid = compute_gain(plan, plan_gain, output);
  }

  ControllerOptions options;
  VesselModel model;
  DockingSolver solver;
  DisturbanceEstimator estimator;
  std::vector<ThrusterStatus> thruster_status;  // as last reported
  CommandLaw law;
  Eigen::Vector3d problem_dock_pose;
  double horizon;  // [s] of every plan
  internal::RegionPlanner regions;
  ConvexRegion given_region;  // the problem's (for current_region with RegionSource::kGiven)
  int unreachable_plans = 0;  // in a row, since the last failure
  // Stall detection: the progress measured at progress_since, the last time it grew by
  // stall.progress; stall_since is that time or the last stall found since; off_berth_since the
  // last time the vessel was not near the berth, within its tolerances or planned to close half
  // its error (or the last rest off the berth found).
  bool has_stall_reference = false, stall_recovery = false;
  double stall_advance = 0.0, stall_since = 0.0, progress_since = 0.0, off_berth_since = 0.0;
  // The plan's word at stall_since: at promised_time, promised_distance from the berth (the
  // vessel was promised_from it then).
  double promised_time = 0.0, promised_distance = 0.0, promised_from = 0.0;
  // This step's plan let S_b out and was planned again; replan_after: no new try before then.
  bool left_region_recovery = false, plan_rejected = false;
  // This step's real-time iterate was too far from the dynamics and took more Newton steps.
  bool iterate_corrected = false;
  // The Hessian regularisation the last solve ended with, where the next real-time iterate's
  // inertia correction starts (InitialGuess::hessian_perturbation).
  double hessian_perturbation = 0.0;
  double replan_after = -1e300;
  int own_solve_iterations = 0;  // of the last solve_from's own solve (ControllerOutput::own_solve_iterations)
  // This step's solve failed where the controller would give up, and the other guesses were
  // tried; failure_retry_after: no new try before then.
  bool failure_recovery = false;
  double failure_retry_after = -1e300;
  // Before a hold: this step tried the other guesses for a plan to the berth; no new try before
  // reach_retry_after.
  bool reach_recovery = false;
  double reach_retry_after = -1e300;
  bool holding = false;
  Command zero_command;
  SolveResult plan;
  Sensitivity plan_gain;
  // The plan's life. kNone: no plan (at the start, or forgotten), the next feedback solves at
  // its measurement. kFlying: `plan` is flown. With the advanced step, kAwaitingPreparation: a
  // feedback flew `plan` and prepare() is to solve for the next sample; kPrepared: `prepared` was
  // solved for prepared_time and waits for that sample's measurement. A feedback that cannot use
  // the prepared plan (it comes early or late) discards it: the next prepare() starts from that
  // newer measurement.
  enum class PlanPhase { kNone, kFlying, kAwaitingPreparation, kPrepared };
  PlanPhase phase = PlanPhase::kNone;
  bool has_plan() const { return phase != PlanPhase::kNone; }
  bool plan_gain_valid = false;
  double plan_time = 0.0;
  // Advanced step: the plan solved for the predicted state at prepared_time, and its gain.
  SolveResult prepared;
  Sensitivity prepared_gain;
  bool prepared_gain_valid = false;
  double prepared_time = 0.0;
  void forget_plan() {
    phase = PlanPhase::kNone;
    plan_gain_valid = false;
  }
  // feedback() without sending: the command for a measurement, written into `output` (its
  // storage kept; Controller::feedback records the command).
  void respond(double time, const Eigen::VectorXd& measurement, ControllerOutput& output) noexcept;

  // What prepare() predicts from: the last (estimated) state, its time, and the command sent.
  Eigen::VectorXd last_measurement;
  Command sent_command;  // the last command returned, held by the plant until the next measurement
  double last_time = 0.0;
  // The latest measurement time used: an older one is stale (out of order) and refused.
  double measurement_time = 0.0;
  bool has_measurement_time = false;
  int consecutive_failures = 0;
  // The safe stop outstayed the corridor (CorridorOptions::replan_after_safe_stops): when the
  // next new corridor may be planned, and whether this step's solve planned one.
  double corridor_replan_after = -1e300;
  bool corridor_replanned = false;
  bool corridor_replan_requested = false;  // check_reach: the next solve plans a new corridor
  // A thruster's status changed and no plan has converged since: a plan prepared before the
  // change (advanced step) is not flown, the next solve is at the measurement, and real-time
  // iterations give way to converged solves until one converges (reference with faults, one
  // real-time iteration per sample: the hull out in 25 of 200 runs, by up to 396 m, flying a
  // plan prepared for a thruster that was gone and then one Newton step a sample from it).
  bool thrusters_changed = false;
  bool iteration_limit_override = false;
  bool injected_failure = false;
  int iteration_limit = 0;
};

Controller::Controller(const DockingProblem& problem, const SolverOptions& solver_options,
                       const ControllerOptions& options)
    : implementation_(std::make_unique<Implementation>(problem, solver_options, options)) {}

Controller::~Controller() = default;

const Trajectory& Controller::plan() const { return implementation_->plan.trajectory; }
void Controller::reset() {
  implementation_->forget_plan();
  implementation_->estimator.reset();
  implementation_->has_measurement_time = false;
  implementation_->consecutive_failures = 0;
  implementation_->has_stall_reference = false;
  implementation_->hessian_perturbation = 0.0;
  implementation_->replan_after = -1e300;
  implementation_->reach_retry_after = -1e300;
  implementation_->corridor_replan_after = -1e300;
  implementation_->corridor_replan_requested = false;
  implementation_->regions.reset();
}

void Controller::set_range_scan(const RangeScan& scan) noexcept {
  try {
    implementation_->regions.set_scan(scan);
  } catch (...) {
    // Out of memory copying the scan: the steps go on with the last one.
  }
}

const Corridor* Controller::corridor() const { return implementation_->regions.corridor(); }
const std::string& Controller::corridor_error() const { return implementation_->regions.corridor_error(); }
const Route* Controller::route() const { return implementation_->regions.route(); }

bool Controller::route_astern() const { return implementation_->regions.route() && implementation_->regions.astern(); }

const ConvexRegion* Controller::current_region() const {
  if (implementation_->options.regions.source == RegionSource::kGiven) return &implementation_->given_region;
  return implementation_->regions.current();
}
void Controller::inject_solver_failure(bool fail) { implementation_->injected_failure = fail; }

bool Controller::set_thruster_status(int thruster, ThrusterStatus status) noexcept {
  Implementation& im = *implementation_;
  if (thruster < 0 || thruster >= im.model.thruster_count()) return false;
  if (!im.solver.set_thruster_status(thruster, status)) return false;
  if (im.thruster_status[thruster] != status) im.thrusters_changed = true;
  im.estimator.set_thruster_status(thruster, status);
  im.thruster_status[thruster] = status;
  im.unreachable_plans = 0;
  return true;
}

void Controller::set_iteration_limit(int iterations) {
  implementation_->iteration_limit_override = iterations > 0;
  implementation_->iteration_limit = iterations;
}

ControllerOutput Controller::step(double time, const Eigen::VectorXd& measured_state) noexcept {
  ControllerOutput output;
  step(time, measured_state, output);
  return output;
}

void Controller::step(double time, const Eigen::VectorXd& measured_state, ControllerOutput& output) noexcept {
  feedback(time, measured_state, output);
  if (implementation_->phase != Implementation::PlanPhase::kAwaitingPreparation) return;
  const ControllerOutput preparation = prepare();
  output.solver_status = preparation.solver_status;
  output.iterations = preparation.iterations;
  output.own_solve_iterations = preparation.own_solve_iterations;
  output.solve_time_s = preparation.solve_time_s;
  output.stall_recovery = preparation.stall_recovery;
  output.left_region_recovery = preparation.left_region_recovery;
  output.plan_rejected = preparation.plan_rejected;
  output.failure_recovery = preparation.failure_recovery;
  output.iterate_corrected = preparation.iterate_corrected;
  output.corridor_replanned = preparation.corridor_replanned;
  output.sensitivity_time_s += preparation.sensitivity_time_s;
}

// Every field of `output` as a fresh ControllerOutput has it, the command's and the status
// name's storage kept (zeros of the right sizes, empty).
void reset_keeping_storage(ControllerOutput& output) {
  Command command = std::move(output.command);
  std::string solver_status = std::move(output.solver_status);
  output = ControllerOutput();
  output.command = std::move(command);
  output.command.forces.setZero();
  output.command.azimuth_rates.setZero();
  output.solver_status = std::move(solver_status);
  output.solver_status.clear();
}

void Controller::Implementation::respond(double time, const Eigen::VectorXd& measurement,
                                         ControllerOutput& output) noexcept {
  Implementation& im = *this;
  const auto start = std::chrono::steady_clock::now();
  reset_keeping_storage(output);
  try {
    if (im.phase == PlanPhase::kAwaitingPreparation) im.phase = PlanPhase::kFlying;  // prepare() was not called
    if (measurement.size() != im.model.state_size() || !measurement.allFinite() || !std::isfinite(time))
      return im.fail(ControllerStatus::kInvalidMeasurement, time, output);
    if (im.has_measurement_time && time < im.measurement_time - 1e-9)  // older than one already used
      return im.fail(ControllerStatus::kInvalidMeasurement, im.measurement_time, output);
    // A plan that ended before now (the loop stalled, or the clock jumped) says nothing about
    // the present: start cold rather than warm from it or fly its last control.
    if (im.has_plan() && time - im.plan_time > im.horizon) im.forget_plan();
    im.measurement_time = time;
    im.has_measurement_time = true;
    const Eigen::VectorXd& measured_state = im.estimate(time, measurement);

    const bool advanced = im.options.feedback == FeedbackScheme::kAdvancedStep;
    if (!advanced || !im.has_plan() || im.thrusters_changed) {
      // Solving at the measurement: always without the advanced step, and to get under way with
      // it or after a thruster's status changed.
      im.solve_at_measurement(time, measured_state, start, output);
    } else if (im.phase == PlanPhase::kPrepared && std::abs(time - im.prepared_time) <= 0.25 * im.options.sample_period) {
      // The prepared plan becomes the plan; the measurement only corrects its first control.
      std::swap(im.plan, im.prepared);
      std::swap(im.plan_gain, im.prepared_gain);
      im.plan_gain_valid = im.prepared_gain_valid;
      im.plan_time = im.prepared_time;
      im.phase = PlanPhase::kFlying;
      im.consecutive_failures = 0;
      output.status = Implementation::solved_status(im.plan);
      output.sensitivity_corrected = im.law.apply(im.solver, im.plan, time - im.plan_time,
                                                  im.plan_gain_valid ? &im.plan_gain.gain : nullptr, &measured_state,
                                                  output.command);
      output.plan_start_time = im.plan_time;
      output.feedback_latency_s = seconds_since(start);
    } else {
      // No plan prepared for this measurement (its preparation failed, or the sample came late).
      im.fail(ControllerStatus::kFallback, time, output, &measured_state);
      output.feedback_latency_s = seconds_since(start);
    }
    if (advanced && im.has_plan()) {
      im.last_measurement = measured_state;
      im.last_time = time;
      im.phase = PlanPhase::kAwaitingPreparation;
    }
    output.disturbance_estimate = im.solver.disturbance();
    output.holding = im.holding;
    if (im.has_plan() && output.status != ControllerStatus::kSafeStop) output.plan_slack_m = im.plan.spatial_slack_m;
    if (im.options.regions.source == RegionSource::kCorridor && im.regions.corridor()) output.region_stage = im.regions.stage();
    if (im.regions.route()) output.route_progress_m = im.regions.route_progress();
  } catch (...) {
    // Nothing escapes into the caller's loop: any failure becomes a fallback.
    try {
      im.fail(ControllerStatus::kFallback, time, output);
    } catch (...) {
      output.status = ControllerStatus::kSafeStop;
    }
  }
}

void Controller::feedback(double time, const Eigen::VectorXd& measurement, ControllerOutput& output) noexcept {
  Implementation& im = *implementation_;
  im.respond(time, measurement, output);
  im.sent_command = output.command;
}

ControllerOutput Controller::feedback(double time, const Eigen::VectorXd& measurement) noexcept {
  ControllerOutput output;
  feedback(time, measurement, output);
  return output;
}

ControllerOutput Controller::prepare() noexcept {
  Implementation& im = *implementation_;
  using PlanPhase = Implementation::PlanPhase;
  ControllerOutput output;
  try {
    if (im.phase != PlanPhase::kAwaitingPreparation) return output;
    im.phase = PlanPhase::kFlying;
    const ControlVector<double> control = internal::control_of(im.model, im.sent_command);
    const double next_time = im.last_time + im.options.sample_period;
    const Eigen::VectorXd predicted =
        internal::predict_state(im.model, im.last_measurement, control, im.options.sample_period,
                                im.solver.disturbance());
    SolveResult result = im.solve_from(next_time, predicted);
    im.record(result, output);
    output.stall_recovery = im.stall_recovery;
    output.left_region_recovery = im.left_region_recovery;
    output.plan_rejected = im.plan_rejected;
    output.failure_recovery = im.failure_recovery;
    output.iterate_corrected = im.iterate_corrected;
    output.corridor_replanned = im.corridor_replanned;
    output.status = im.usable(result) ? Implementation::solved_status(result) : ControllerStatus::kFallback;
    if (!im.usable(result)) return output;
    im.prepared = std::move(result);
    im.prepared_time = next_time;
    im.phase = PlanPhase::kPrepared;
    im.prepared_gain_valid = im.compute_gain(im.prepared, im.prepared_gain, output);
    return output;
  } catch (...) {
    if (im.phase == PlanPhase::kPrepared) im.phase = PlanPhase::kFlying;
    output.status = ControllerStatus::kFallback;
    return output;
  }
}

}  // namespace dockmpc
