// A closed-loop docking in simulation: the Controller at every sample, the PlantSimulator in
// between, and the verdict of PROBLEM.md section 5.
//
// The docking criterion is |p - p_d| < 1 m, |psi - psi_d| < 2 deg, |u|, |v| < 0.1 m/s and
// |r| < 0.2 deg/s. A docking succeeds (settles) when the criterion, first met within the time
// limit, then holds at every plant sub-step for the dwell time with the controller running, and
// no vertex of the safety boundary S_b left the region S_s at any plant sub-step of the run.
// With regions computed from the land (ControllerOptions::regions), the check is against the land
// itself: S_b (and the hull S_v) must not touch any land polygon, by exact polygon intersection,
// at any plant sub-step; the simulated range sensor scans at every sample for sensed regions.
// The run stops at the sample that completes the dwell (its row in the log is the final state),
// at the time limit when the criterion was never met, or at the time limit plus the dwell.
// Thruster faults (SimulationSettings::faults) hit the plant at their time and reach the
// controller with the next measurement.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "dockmpc/controller.hpp"
#include "dockmpc/simulator.hpp"

namespace dockmpc {

struct DockingTolerances {
  double position = 1.0;                      // [m]
  double heading = 2.0 * 3.14159265358979323846 / 180.0;   // [rad]
  double speed = 0.1;                          // [m/s], each of |u| and |v|
  double yaw_rate = 0.2 * 3.14159265358979323846 / 180.0;  // [rad/s]
  // On the berth: within this much of the dock pose (PROBLEM.md section 5's aim in calm water).
  double berthed_position = 0.2;                                  // [m]
  double berthed_heading = 0.5 * 3.14159265358979323846 / 180.0;  // [rad]
};

// A thruster failure in the plant from `time` on; the controller hears of it (its
// set_thruster_status, what the drive's alarm gives) with the next measurement.
struct ThrusterFault {
  int thruster = 0;
  double time = 0.0;  // [s]
  ThrusterStatus mode = ThrusterStatus::kLost;
};

struct SimulationSettings {
  double time_limit = 600.0;   // [s] by which the criterion must first be met
  double dwell_time = 10.0;    // [s] for which it must then hold
  double max_substep = 0.1;    // [s] RK4 sub-step of the plant
  Disturbances disturbances;
  DockingTolerances tolerances;
  // Steps at which the solve is made to fail (Controller::inject_solver_failure, to test the fallback).
  std::vector<int> forced_failure_steps;
  std::vector<ThrusterFault> faults;
  RangeSensorOptions sensor;   // the range sensor the plant simulates (RegionSource::kSensed)
};

// One row of the log: the plant state at `time` (before noise) and what the controller commanded
// for the time from there to the next sample (the last row: the final state, where the run stopped).
struct Sample {
  double time = 0.0;
  Eigen::VectorXd state;
  Command command;
  ControllerStatus status = ControllerStatus::kSolved;
  int iterations = 0;
  int own_solve_iterations = 0;        // ControllerOutput::own_solve_iterations
  double solve_time_s = 0.0;
  double feedback_latency_s = 0.0;     // measurement to command (ControllerOutput)
  double plan_slack_m = 0.0;           // ControllerOutput::plan_slack_m
  bool sensitivity_corrected = false;
  bool holding = false;  // ControllerOutput::holding
  bool stall_recovery = false;  // ControllerOutput::stall_recovery
  bool corridor_replanned = false;  // ControllerOutput::corridor_replanned
  bool left_region_recovery = false;  // ControllerOutput::left_region_recovery
  bool plan_rejected = false;         // ControllerOutput::plan_rejected
  bool failure_recovery = false;      // ControllerOutput::failure_recovery
  bool reach_recovery = false;        // ControllerOutput::reach_recovery
  bool iterate_corrected = false;     // ControllerOutput::iterate_corrected
  Eigen::Vector3d disturbance_estimate = Eigen::Vector3d::Zero();  // the controller's b
  Eigen::Vector3d disturbance_true = Eigen::Vector3d::Zero();      // PlantSimulator::disturbance_force()
  int region_stage = -1;                     // ControllerOutput::region_stage
  double route_progress_m = -1.0;            // ControllerOutput::route_progress_m
  std::vector<Eigen::Vector2d> region;       // the region the vessel is in (Controller::current_region)
};

struct ClosedLoopSummary {
  bool success = false;                   // settled, and the boundary never left the region
  bool docked = false;                    // the criterion was met within the time limit
  bool settled = false;                   // ... and then held for the dwell time
  double time_to_dock_s = -1.0;           // when the criterion was first met; -1 when it was not
  double time_last_entered_s = -1.0;      // when it was last entered (the start of the final dwell)
  double dwell_s = 0.0;                   // how long it held at the end of the run
  // When the plant first came within berthed_position and berthed_heading of the dock pose
  // after first meeting the criterion; -1 when it did not before the run stopped.
  double time_to_berth_s = -1.0;
  // Errors of the final state: at the end of the dwell when settled.
  double final_position_error_m = 0.0;
  double final_heading_error_deg = 0.0;
  double final_speed_m_s = 0.0;
  // Smallest S_b vertex-to-region-boundary distance; < 0 is a violation. With regions from the
  // land: S_b's distance to the land, < 0 when it touches land (minus the deepest vertex's depth).
  double min_boundary_distance_m = 0.0;
  double min_hull_distance_m = 0.0;       // the same for the hull S_v itself (< 0: the hull left the region / touched land)
  // The plan's stage cost (PROBLEM.md section 2, the berth pull included; towards the dock pose,
  // not a route's targets) along the flown path: at each sample's state and command, times the
  // time to the next sample. For comparing controllers on one scenario.
  double closed_loop_cost = 0.0;
  double solve_time_median_s = 0.0, solve_time_p95_s = 0.0, solve_time_max_s = 0.0;
  double feedback_latency_median_s = 0.0, feedback_latency_p95_s = 0.0, feedback_latency_max_s = 0.0;
  int sensitivity_corrected = 0;          // steps whose command includes the sensitivity correction
  double iterations_median = 0.0;
  int iterations_max = 0;
  // The same over the steps after the first (cold) one: warm steps, recoveries included.
  int warm_iterations_max = 0;
  double warm_solve_time_max_s = 0.0;
  // The steps' own solves after the first step (ControllerOutput::own_solve_iterations: the warm
  // solves, without the recoveries' cold ones): their run max, and how many took over
  // kLongWarmSolveIterations (the warm-step aim in docs/benchmarks.md is none).
  static constexpr int kLongWarmSolveIterations = 100;
  int own_solve_iterations_max = 0;
  int own_solves_over_100 = 0;
  int fallbacks = 0;                      // steps that were not solved (fallback, safe stop, bad measurement)
  int safe_stops = 0;                     // of those, steps that commanded the safe stop
  int budget_misses = 0;                  // steps whose solve took longer than the sample period
  int faults = 0;                         // thruster failures that happened during the run
  int stalls = 0;                         // steps that found a stall and re-planned (ControllerOutput::stall_recovery)
  int corridor_replans = 0;               // new corridors after a long safe stop or before holding (ControllerOutput::corridor_replanned)
  int left_region_recoveries = 0;         // steps whose plan let S_b out and were re-planned (ControllerOutput::left_region_recovery)
  int failure_recoveries = 0;             // steps that tried other guesses before the safe stop (ControllerOutput::failure_recovery)
  int rejected_plans = 0;                 // steps whose solved plan was not flown (ControllerOutput::plan_rejected)
  // The largest spatial slack of a plan flown [m] (ControllerOutput::plan_slack_m; the back-off
  // included, so up to spatial_backoff S_b is still inside).
  double max_plan_slack_m = 0.0;
  int reach_recoveries = 0;               // steps that tried other guesses before holding (ControllerOutput::reach_recovery)
  int corrected_iterates = 0;             // real-time steps whose iterate took more Newton steps to come within real_time_max_violation (ControllerOutput::iterate_corrected)
  int steps_without_corridor = 0;        // steps held in a region around the vessel (Controller::corridor_error)
  bool held = false;                      // the controller ended holding: the berth was out of reach
  bool route_astern = false;              // the route was followed stern first (Controller::route_astern)
  int steps = 0;
};

struct ClosedLoopRun {
  std::vector<Sample> samples;
  ClosedLoopSummary summary;
  Corridor corridor;  // the controller's (RegionSource::kCorridor); empty otherwise
  // Controller::corridor_error at the first step it was set (empty if a corridor was had at once).
  std::string corridor_error;
  std::vector<Eigen::Vector2d> route;  // the route's points (Controller::route), start to berth; empty without one
};

// Runs the loop from `initial_state`; `progress` (if set) is called after every sample.
ClosedLoopRun run_closed_loop(const DockingProblem& problem, const SolverOptions& solver_options,
                              const ControllerOptions& controller_options, const SimulationSettings& settings,
                              const Eigen::VectorXd& initial_state,
                              const std::function<void(const Sample&)>& progress = {});

}  // namespace dockmpc
