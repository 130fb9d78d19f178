// The receding-horizon docking controller (PROBLEM.md section 4), for embedding in a control loop.
//
// Built once from a problem (everything is allocated there); then, at every sample, step() takes
// the measured state [x, y, psi, u, v, r, alpha...] and the time [s], updates its state and
// disturbance estimate (DisturbanceEstimator, unless ControllerOptions::estimator turns it off),
// solves the docking NLP from the estimated state under the estimated disturbance, warm-started from the previous plan shifted in time, and returns the command to
// hold until the next sample: one force per thruster [N] and one rate per azimuth [rad/s].
//
// step() never throws. When the solver fails or runs out of its budget the command comes from the
// previous plan at the current time (status kFallback), optionally corrected by the plan's
// sensitivity gain for the deviation of the measured state from the plan's; after more than
// max_consecutive_failures failures in a row, or with no plan at all, it is the safe stop (status kSafeStop): by default
// the working thrusters brake against the measured motion (SafeStop::kBrake), or every force and rate is zero and the
// vessel coasts to rest under its damping (SafeStop::kZeroThrust). A
// measurement of the wrong size, with a non-finite value or a time earlier than one already
// used (out of order) yields kInvalidMeasurement and the same fallback command. A measurement
// later than the end of the plan's horizon (the loop stalled, the clock jumped) starts cold. After a thruster failure (set_thruster_status) it plans with what is
// left, and holds the vessel inside the region when the berth is out of reach. The spatial constraints are soft (ControllerOptions::spatial_slack_penalty),
// so a vessel pushed slightly outside the region still gets a plan back in. The regions can come
// from the problem's land instead of its one region (ControllerOptions::regions): a corridor of
// convex regions handed from one to the next along the horizon, or a region from the latest range
// scan (set_range_scan); when none can be had the step is a fallback like a failed solve.
//
// Two feedback schemes. kSolveAtMeasurement solves from each measured state, so the command
// waits for the solve. kAdvancedStep (advanced-step NMPC) solves, during the sample, the NLP for
// the state the nominal model predicts at the next sample, and factors its KKT matrix; when that
// measurement arrives the command is u = U(0) + K (x_measured - x_predicted), clipped to the
// thruster limits, with K = dU(0)/dx0 from the KKT system: microseconds instead of a solve.
// A real-time loop calls feedback() on each measurement, sends the command, then prepare();
// step() does both in turn.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "dockmpc/corridor.hpp"
#include "dockmpc/estimator.hpp"
#include "dockmpc/problem.hpp"
#include "dockmpc/range_sensor.hpp"
#include "dockmpc/region_options.hpp"
#include "dockmpc/route.hpp"
#include "dockmpc/command.hpp"
#include "dockmpc/solver.hpp"

namespace dockmpc {

// kRealTimeIterate: the plan is a warm solve's iterate after real_time_iterations Newton steps,
// flown unconverged by design (ControllerOptions::real_time_iterations).
enum class ControllerStatus { kSolved, kSolvedAcceptably, kFallback, kSafeStop, kInvalidMeasurement, kRealTimeIterate };
const char* to_string(ControllerStatus status);

enum class WarmStart {
  kFixedGrid,          // the grid stays fixed in time (the first interval shortens): the shifted
                       // primal-dual solution lies on the new grid
  kShiftedPrimalDual,  // previous primal re-sampled at t + dt, duals shifted by whole intervals
  kShiftedPrimal,      // the primal only; the solver initialises the duals
  kPreviousPrimalDual, // the previous primal and duals as they were (no time shift), X(0,0) replaced
  kCold,               // the trivial guess every time
};

// The command when the controller gives up on planning (status kSafeStop).
enum class SafeStop {
  kBrake,       // the working thrusters push against the measured motion (src/braking_stop.hpp)
  kZeroThrust,  // every force and rate zero: the vessel coasts to rest under its damping
};

enum class FeedbackScheme {
  kSolveAtMeasurement,  // solve from each measured state; the command waits for the solve
  kAdvancedStep,        // solve for the predicted state between samples; correct by the sensitivity at once
};

// A stall: the NLP's local minimum is to stay (docs/formulation.md, "Stall recovery"). When the
// vessel has made no progress (along the route, or towards the berth without one) for `time`
// while farther than `distance` from the berth, and a solved plan ends within plan_reach (or half
// the distance to the berth, if less) of where it starts or, without a route, comes no nearer the
// berth than that in its own next `time` (a plan that waits), or the vessel made less than half
// the progress the plan of `time` ago promised for now (a pass within `distance` of the berth is
// no stall but, without a route, does not restart the search), the controller re-plans cold from
// alternative guesses (along the way in, astern first, a turn on the spot) and keeps the plan of
// lowest cost, the stalled one included.
struct StallOptions {
  bool enabled = true;
  double time = 60.0;        // [s]
  double distance = 3.0;     // [m] from the berth
  double progress = 2.0;     // [m] that counts as progress
  double plan_reach = 5.0;   // [m]
  // Nearer the berth than `distance` but off it by more than these (the docking tolerances'
  // defaults), a vessel whose plans mean to close less than half of that for `time` is stalled.
  double berth_position = 1.0;                                  // [m]
  double berth_heading = 2.0 * 3.14159265358979323846 / 180.0;  // [rad]
  bool IsValid(std::string* error) const;
};

struct ControllerOptions {
  double sample_period = 1.0;      // [s], for the first warm start; later ones use the real time step
  double max_solve_time = 1.0;     // [s] time limit of a warm-started step's solve (either backend)
  int max_iterations = 200;        // iteration limit of a warm-started step's solve
  // Real-time iterations (acados' RTI, on the barrier problem): > 0 caps every warm solve at this
  // many Newton steps and flies its iterate, converged or not (the next solve continues from
  // it); with feedback kAdvancedStep the steps are the preparation and the measurement is taken
  // in by the iterate's sensitivity, the feedback half. A cold solve (the first, after a reset,
  // the recoveries' other guesses) still converges. 0 (the default): every solve converges.
  int real_time_iterations = 0;
  // A real-time iterate whose constraint violation (SolveResult::constraint_violation, the scaled
  // NLP's units) is above this is not flown: the step takes more Newton steps from it,
  // real_time_iterations at a time, until it is within (at most 20 rounds and max_iterations in
  // all; failing that, the step's solve converges from its start; ControllerOutput::iterate_corrected). Its plan is
  // that far from the dynamics, and one Newton step a sample from it need not come back
  // (docs/formulation.md, "Real-time iterations").
  double real_time_max_violation = 1.0;
  // A real-time step whose last Newton step was cut below this length (SolveResult::step_size:
  // the fraction to the boundary, or the line search) takes real_time_iterations more from its
  // iterate, once; 1: any step not taken in full, 0 (the default): never. After the estimator's
  // first updates and on the approach, a step cut to a few per cent barely moves the plan; off by
  // default while it lets S_b out in more fault runs (docs/formulation.md, "Real-time iterations").
  double real_time_short_step = 0.0;
  // Budget of a cold solve (the first step, or after reset): planning before getting under way.
  double cold_solve_time = 20.0;   // [s]
  int cold_iterations = 1000;
  int max_consecutive_failures = 10;
  // What the safe stop commands. With kBrake and a measurement that is not usable (not finite,
  // the wrong size) the command is the zero one all the same: nothing to brake against.
  SafeStop safe_stop = SafeStop::kBrake;
  WarmStart warm_start = WarmStart::kFixedGrid;
  // Replaces the problem's transcription.spatial_slack_penalty; 0 makes the constraints hard.
  // 1e7: exact where the hard problem is feasible (measured on the reference calm campaign, with
  // the motion margin: 1e5 let S_b out in 2 of 200 runs, by up to 0.56 m, trading the slack's
  // cost against the objective's 1e5; 1e7 in none, its runs' summed wall time 18 % more).
  double spatial_slack_penalty = 1e7;
  // Replaces the problem's transcription.speed_slack_penalty; 0 (the default) keeps the speed
  // limits hard bounds (widened on the first interval to admit the measured state). > 0 makes
  // them soft, so that a measured speed beyond one never makes the plan infeasible; to be exact
  // where the limits can be kept it must be large (measured on Trondheim: 1e6 let the plan run
  // 0.05 m/s beyond a limit 15 s on; 1e8 none), and so large a penalty beside the spatial one
  // conditions the barrier problem badly (measured: the breakwater's run 57 with 1e8 fell back in
  // 55 of 316 steps, 200 iterations each, against none with hard limits). Not the default until
  // that is solved (docs/benchmarks.md, "Safe at every instant").
  double speed_slack_penalty = 0.0;
  // A solved plan that lets S_b out of its regions by more than replan_slack [m] while the
  // constraints are soft (a local minimum: breakwater run 125 swung its bow 10 m through the
  // breakwater rather than back away first) is planned again from the stall recovery's guesses and
  // the lowest cost kept; 0 turns it off. When no guess does better, the next try waits
  // replan_wait [s].
  double replan_slack = 0.1;
  double replan_wait = 30.0;
  // A solved plan that, after that, still lets S_b out by more than max_plan_slack [m] beyond what
  // the vessel's own S_b is out of its region now is not flown: the step is a fallback (measured:
  // basin water run 190 flew a plan that turned its 84 m S_b in a 70 m channel, slack 71 m, and
  // the hull went 20.7 m onto the bank). With regions from a corridor (the land charted), a plan
  // that keeps S_b spatial_backoff from the land at every node is flown all the same, while the
  // vessel's own S_b is clear of it: its regions are convex pieces of the water, not the water's edge (marina
  // water run 18 turned 10 m out of its region, S_b 3 m clear of land, and docked). 0 turns it off.
  double max_plan_slack = 5.0;
  // Replaces the problem's transcription.spatial_backoff [m]: the plan keeps the hull this far
  // inside the region, since the plant moves between the spatial nodes too.
  double spatial_backoff = 0.25;
  // The starting barrier parameter and bound pushes of warm-started solves, for either backend
  // (InitialGuess::barrier); cold solves start as the solver's options say.
  double warm_start_barrier = 1e-6;
  FeedbackScheme feedback = FeedbackScheme::kSolveAtMeasurement;
  // The fallback command is corrected by the last plan's sensitivity gain (and clipped); false
  // gives the bare previous plan. Always on with kAdvancedStep, which has the gain anyway. Off
  // by default: measured, it did not make the closed loop better on the whole (docs/benchmarks.md).
  bool sensitivity_fallback = false;
  // After a thruster failure: when this many successive plans in a row neither end within
  // hold_distance of the berth (and hold_heading of its heading) nor make way towards it (end at
  // least hold_progress [m] nearer to it than the vessel is now: along the route where there is
  // one, straight otherwise), and a plan from the stall recovery's guesses does neither, the
  // berth is out of reach with the remaining thrust, and the controller holds the vessel where
  // it is. Making way counts because a far berth is beyond any one horizon: measured on
  // data/campaigns/trondheim_faults.json (docs/benchmarks.md, "Session 17").
  int hold_after_plans = 3;
  double hold_distance = 5.0;      // [m]
  double hold_heading = 0.1745;    // [rad] 10 deg
  double hold_progress = 10.0;     // [m]
  // The berth pull (CostWeights::berth_weight) the controller plans with when the problem has
  // none: w_b = 2 max(Q_u, Q_v) / tau^2, radius 1 m, so that within a metre of the berth the
  // pull against the velocity weights closes the gap with a time constant of about tau [s]
  // instead of the creep of the pose term alone (docs/formulation.md, "Berth pull"). 0: none.
  // A problem's own berth_weight is kept.
  double berth_pull_time_constant = 4.0;
  // The state and disturbance estimator (on by default): the controller plans from its estimate
  // of the state, under its estimate of the disturbance b, instead of from the raw measurement.
  EstimatorOptions estimator;
  RegionOptions regions;
  StallOptions stall;

  bool IsValid(std::string* error) const;
};

struct ControllerOutput {
  ControllerStatus status = ControllerStatus::kSafeStop;
  Command command;
  std::string solver_status;  // the status name of this step's solve (SolveResult::status; "" when none ran)
  int iterations = 0;  // the flown plan's solve (after a recovery: the other guess that won)
  // The iterations of this step's own solve, warm from the plan (cold without one), before any
  // recovery's other guesses: what a warm step costs, where `iterations` may be a recovery's.
  int own_solve_iterations = 0;
  double solve_time_s = 0.0;
  // [m] how far the plan commanded from lets S_b out of its regions (SolveResult::spatial_slack_m;
  // the spatial constraints are soft); 0 at the safe stop.
  double plan_slack_m = 0.0;
  double plan_start_time = 0.0;  // [s] time at which the plan's t = 0 lies
  // [s] from the measurement to the command: the solve (kSolveAtMeasurement) or only the
  // sensitivity correction (kAdvancedStep with a prepared plan).
  double feedback_latency_s = 0.0;
  bool sensitivity_corrected = false;  // the command includes K (x_measured - x_plan)
  double sensitivity_time_s = 0.0;     // factoring the KKT matrix and solving for K, after the command
  // The disturbance b = [b_N, b_E, b_M] planned under (zero without the estimator).
  Eigen::Vector3d disturbance_estimate = Eigen::Vector3d::Zero();
  // After a thruster failure the berth proved out of reach: the controller holds the vessel
  // where it was when it gave up (inside the region), instead of docking.
  bool holding = false;
  // With a corridor, the stage the vessel has reached (Corridor::stage); -1 otherwise.
  int region_stage = -1;
  // With a route, the vessel's progress along it [m] (Route::arc_of, never back); -1 otherwise.
  double route_progress_m = -1.0;
  // This step's solve found a stall and re-planned from alternative guesses (StallOptions); its
  // solve time includes theirs.
  bool stall_recovery = false;
  // This step's plan let S_b out of its regions by more than replan_slack and was planned again
  // from the same alternative guesses; its solve time includes theirs.
  bool left_region_recovery = false;
  // This step's solved plan let S_b out by more than max_plan_slack and was not flown (the step
  // is a fallback).
  bool plan_rejected = false;
  // This step's solve failed (or its plan was not flown) where the controller would give up and
  // command the safe stop, and the same alternative guesses were tried first (at most once per
  // replan_wait); a plan found from them is flown.
  bool failure_recovery = false;
  // After a thruster failure, this step's plans did not reach the berth hold_after_plans times in
  // a row, and the other guesses were tried before holding (at most once per replan_wait).
  bool reach_recovery = false;
  // With real-time iterations: this step's iterate was further from the dynamics than
  // real_time_max_violation, and more Newton steps were taken from it until it was within (or
  // the step converged); its iterations and solve time include them all.
  bool iterate_corrected = false;
  // With a corridor: the vessel had been in the safe stop longer than
  // CorridorOptions::replan_after_safe_stops, or after a fault the controller would have held
  // (CorridorOptions::replan_before_holding), and this step's solve planned a new corridor from
  // where it is.
  bool corridor_replanned = false;
};

// The weights a Controller with these options plans with: the problem's, with the default berth
// pull added when they have none (ControllerOptions::berth_pull_time_constant).
CostWeights with_berth_pull(CostWeights weights, const ControllerOptions& options);

class Controller {
 public:
  // Throws std::invalid_argument (naming the field) for a bad problem or bad options.
  Controller(const DockingProblem& problem, const SolverOptions& solver_options, const ControllerOptions& options);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  ControllerOutput step(double time, const Eigen::VectorXd& measured_state) noexcept;
  // The same, written into the caller's `output`: a loop that keeps one ControllerOutput reuses
  // its storage (feedback() then allocates nothing, tests/allocation_test.cpp; a step's solve
  // allocates its SolveResult).
  void step(double time, const Eigen::VectorXd& measured_state, ControllerOutput& output) noexcept;

  // The two halves of step() for the advanced-step scheme (with kSolveAtMeasurement, feedback()
  // solves and prepare() does nothing). feedback() returns the command for a measurement;
  // prepare() solves for the state predicted one sample_period after that measurement under
  // that command and fills the output's solver fields. The prepared plan is used by a
  // measurement within a quarter of sample_period of the predicted time; a measurement further
  // off (or after a failed preparation) gets the fallback, so the loop must run at sample_period;
  // it also discards the prepared plan (a second feedback() before prepare() gets the fallback
  // too), and prepare() then solves from that newer measurement. prepare() without a plan (its
  // feedback's solve failed) or twice after one feedback() does nothing.
  ControllerOutput feedback(double time, const Eigen::VectorXd& measured_state) noexcept;
  void feedback(double time, const Eigen::VectorXd& measured_state, ControllerOutput& output) noexcept;
  ControllerOutput prepare() noexcept;

  // The range scan the next steps build their region from (RegionSource::kSensed); copied.
  void set_range_scan(const RangeScan& scan) noexcept;
  // The corridor in use (RegionSource::kCorridor, after the first step), else null.
  const Corridor* corridor() const;
  // Why the corridor could not be planned when last tried (RegionSource::kCorridor): while that
  // lasts every node keeps S_b in a region grown around the vessel's, the plan drawn to the berth
  // inside it, and the corridor is tried again every 10 steps. Empty once one is in use.
  const std::string& corridor_error() const;
  // The route the plan follows through the corridor (RegionOptions::route), else null.
  const Route* route() const;
  // Whether that route is followed stern first (the vessel starts where it cannot turn, pointing
  // away from the way in; docs/formulation.md, "Route guidance").
  bool route_astern() const;
  // The region the vessel is in: the corridor's stage it reached, or the last sensed region;
  // the problem's with RegionSource::kGiven. Null before the first step with the other sources.
  const ConvexRegion* current_region() const;

  // The plan behind the last successful solve (time relative to plan_start_time).
  const Trajectory& plan() const;
  // Forgets the previous plan: the next step starts cold.
  void reset();
  // Overrides the solver's iteration limit for the following steps (e.g. to force failures in
  // tests); 0 returns to the limits of the options.
  void set_iteration_limit(int iterations);
  // Fault injection for tests: while true, every solve is reported failed without running.
  void inject_solver_failure(bool fail);
  // What a thruster drive's alarm reports (ThrusterStatus): the following plans use only what
  // is left (DockingSolver::set_thruster_status), the estimator too; nothing is allocated. Then
  // the controller docks if it can, and holds (ControllerOutput::holding) if it cannot. A
  // change of status discards a plan prepared before it (the next feedback solves at its
  // measurement) and, with real_time_iterations, has the warm solves run to convergence until
  // one converges. Returns false for a thruster out of range or a fixed thruster reported stuck.
  bool set_thruster_status(int thruster, ThrusterStatus status) noexcept;

 private:
  struct Implementation;
  std::unique_ptr<Implementation> implementation_;
};

}  // namespace dockmpc
