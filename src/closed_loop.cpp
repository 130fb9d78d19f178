#include "dockmpc/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dockmpc/geometry.hpp"
#include "dockmpc/region.hpp"
#include "nlp/stage_cost.hpp"
#include "prediction.hpp"
#include "regions/geometry.hpp"
#include "regions/region_planner.hpp"
#include "statistics.hpp"

namespace dockmpc {
namespace {

double heading_error(double heading, double target) {
  return wrap_heading(heading - target);
}

// The polygon's distance to the land; when it touches land, minus the depth of its deepest vertex
// (at least a micrometre, so that touching counts as a violation).
double signed_land_distance(const std::vector<LandPolygon>& land, const std::vector<Eigen::Vector2d>& polygon) {
  if (!touches_land(land, polygon)) return land_distance(land, polygon);
  double deepest = 1e-6;
  for (const Eigen::Vector2d& v : polygon)
    for (const LandPolygon& piece : land)
      if (internal::contains(piece.vertices, v)) {
        double depth = 1e300;  // to the nearest edge
        for (const internal::Segment& edge : internal::edges({piece.vertices}))
          depth = std::min(depth, internal::closest_points(edge, {v, v}).distance);
        deepest = std::max(deepest, depth);
      }
  return -deepest;
}

}  // namespace

ClosedLoopRun run_closed_loop(const DockingProblem& problem, const SolverOptions& solver_options,
                              const ControllerOptions& controller_options, const SimulationSettings& settings,
                              const Eigen::VectorXd& initial_state, const std::function<void(const Sample&)>& progress) {
  Controller controller(problem, solver_options, controller_options);
  PlantSimulator plant(problem.vessel, settings.disturbances, settings.max_substep);
  plant.reset(initial_state);
  const bool from_land = controller_options.regions.source != RegionSource::kGiven;
  const ConvexRegion region = ConvexRegion::from_vertices(
      from_land ? internal::RegionPlanner::placeholder_region(problem) : problem.region, "region");
  const std::vector<Eigen::Vector2d> boundary = plant.model().safety_boundary();
  const std::vector<Eigen::Vector2d>& hull = problem.vessel.hull;
  const DockingTolerances& tol = settings.tolerances;

  ClosedLoopRun run;
  ClosedLoopSummary& summary = run.summary;
  // Distances of S_b and S_v from the region's boundary, or from the land.
  auto clearance_of = [&](const std::vector<Eigen::Vector2d>& polygon, const Eigen::VectorXd& x) {
    if (!from_land) return internal::boundary_distance(region, polygon, x.head<3>());
    return signed_land_distance(problem.land, placed(polygon, x.head<3>()));
  };
  summary.min_boundary_distance_m = clearance_of(boundary, initial_state);
  summary.min_hull_distance_m = clearance_of(hull, initial_state);
  RangeScan scan;
  internal::StageCost stage_cost(plant.model(), resolved_weights(problem.weights, problem.vessel));
  stage_cost.set_berth(problem.dock_pose.head<2>());
  auto docked = [&](const Eigen::VectorXd& x) {
    return std::hypot(x(kNorth) - problem.dock_pose(0), x(kEast) - problem.dock_pose(1)) < tol.position &&
           std::abs(heading_error(x(kHeading), problem.dock_pose(2))) < tol.heading && std::abs(x(kSurge)) < tol.speed &&
           std::abs(x(kSway)) < tol.speed && std::abs(x(kYawRate)) < tol.yaw_rate;
  };
  // The criterion is watched at every plant sub-step: `inside_since` is when it last became true
  // (negative while it does not hold).
  double inside_since = -1.0;
  auto watch = [&](double time, const Eigen::VectorXd& x) {
    const bool inside = docked(x);
    if (inside && inside_since < 0.0) {
      inside_since = time;
      if (!summary.docked && time <= settings.time_limit + 1e-9) {
        summary.docked = true;
        summary.time_to_dock_s = time;
      }
    } else if (!inside) {
      inside_since = -1.0;
    }
    if (summary.docked && summary.time_to_berth_s < 0.0 &&
        std::hypot(x(kNorth) - problem.dock_pose(0), x(kEast) - problem.dock_pose(1)) < tol.berthed_position &&
        std::abs(heading_error(x(kHeading), problem.dock_pose(2))) < tol.berthed_heading)
      summary.time_to_berth_s = time;
  };
  watch(0.0, initial_state);
  std::vector<ThrusterFault> faults = settings.faults;
  std::stable_sort(faults.begin(), faults.end(), [](const ThrusterFault& a, const ThrusterFault& b) { return a.time < b.time; });
  std::size_t applied = 0, reported = 0;  // faults applied to the plant, and reported to the controller
  std::vector<double> solve_times, iterations, latencies;
  for (int step = 0;; ++step) {
    const double time = plant.time();
    const bool forced = std::find(settings.forced_failure_steps.begin(), settings.forced_failure_steps.end(), step) !=
                        settings.forced_failure_steps.end();
    controller.inject_solver_failure(forced);
    Sample sample;
    sample.time = time;
    sample.state = plant.state();
    // The drives' alarms arrive with the measurement.
    for (; reported < faults.size() && faults[reported].time <= time + 1e-9; ++reported) {
      controller.set_thruster_status(faults[reported].thruster, faults[reported].mode);
      if (faults[reported].mode == ThrusterStatus::kLost) stage_cost.set_thruster_lost(faults[reported].thruster, true);
    }
    if (controller_options.regions.source == RegionSource::kSensed) {
      plant.scan(problem.land, settings.sensor, scan);
      controller.set_range_scan(scan);
    }
    const ControllerOutput output = controller.step(time, plant.measure());
    sample.region_stage = output.region_stage;
    sample.route_progress_m = output.route_progress_m;
    if (const ConvexRegion* in_use = controller.current_region()) sample.region = in_use->vertices();
    sample.command = output.command;
    sample.status = output.status;
    sample.iterations = output.iterations;
    sample.own_solve_iterations = output.own_solve_iterations;
    sample.solve_time_s = output.solve_time_s;
    sample.feedback_latency_s = output.feedback_latency_s;
    sample.plan_slack_m = output.plan_slack_m;
    sample.sensitivity_corrected = output.sensitivity_corrected;
    sample.holding = output.holding;
    sample.stall_recovery = output.stall_recovery;
    if (output.stall_recovery) ++summary.stalls;
    sample.corridor_replanned = output.corridor_replanned;
    if (output.corridor_replanned) ++summary.corridor_replans;
    sample.left_region_recovery = output.left_region_recovery;
    if (output.left_region_recovery) ++summary.left_region_recoveries;
    sample.plan_rejected = output.plan_rejected;
    if (output.plan_rejected) ++summary.rejected_plans;
    sample.failure_recovery = output.failure_recovery;
    if (output.failure_recovery) ++summary.failure_recoveries;
    summary.max_plan_slack_m = std::max(summary.max_plan_slack_m, output.plan_slack_m);
    sample.reach_recovery = output.reach_recovery;
    if (output.reach_recovery) ++summary.reach_recoveries;
    sample.iterate_corrected = output.iterate_corrected;
    if (output.iterate_corrected) ++summary.corrected_iterates;
    sample.disturbance_estimate = output.disturbance_estimate;
    sample.disturbance_true = plant.disturbance_force();
    if (output.sensitivity_corrected) ++summary.sensitivity_corrected;
    solve_times.push_back(output.solve_time_s);
    latencies.push_back(output.feedback_latency_s);
    iterations.push_back(output.iterations);
    if (!run.samples.empty()) {  // after the first step (this one is pushed below)
      summary.own_solve_iterations_max = std::max(summary.own_solve_iterations_max, output.own_solve_iterations);
      if (output.own_solve_iterations > ClosedLoopSummary::kLongWarmSolveIterations) ++summary.own_solves_over_100;
    }
    if (output.status != ControllerStatus::kSolved && output.status != ControllerStatus::kSolvedAcceptably &&
        output.status != ControllerStatus::kRealTimeIterate)
      ++summary.fallbacks;
    if (output.status == ControllerStatus::kSafeStop) ++summary.safe_stops;
    if (output.solve_time_s > controller_options.sample_period) ++summary.budget_misses;
    run.samples.push_back(sample);
    if (!controller.corridor_error().empty()) {
      if (run.corridor_error.empty()) run.corridor_error = controller.corridor_error();
      ++summary.steps_without_corridor;
    }
    if (progress) progress(run.samples.back());
    // Stop once settled, at the time limit if the criterion was never met, or when a dwell begun
    // within the time limit can no longer be completed.
    const bool dwelt = inside_since >= 0.0 && time - inside_since >= settings.dwell_time - 1e-9;
    const double deadline = settings.time_limit + (summary.docked ? settings.dwell_time : 0.0);
    if (dwelt || time >= deadline - 1e-9) {
      summary.settled = dwelt;
      break;
    }
    const auto observe = [&](double t, const Eigen::VectorXd& x) {
      summary.min_boundary_distance_m = std::min(summary.min_boundary_distance_m, clearance_of(boundary, x));
      summary.min_hull_distance_m = std::min(summary.min_hull_distance_m, clearance_of(hull, x));
      watch(t, x);
    };
    // Up to the next sample, stopping at each fault on the way to apply it to the plant.
    const double next = time + std::min(controller_options.sample_period, deadline - time);
    for (; applied < faults.size() && faults[applied].time < next - 1e-9; ++applied) {
      if (faults[applied].time > plant.time() + 1e-9) plant.advance(output.command, faults[applied].time - plant.time(), observe);
      plant.set_thruster_status(faults[applied].thruster, faults[applied].mode);
      ++summary.faults;
    }
    plant.advance(output.command, next - plant.time(), observe);
    const ControlVector<double> control = internal::control_of(plant.model(), output.command);
    const Eigen::Vector3d target(problem.dock_pose(0), problem.dock_pose(1),
                                 sample.state(kHeading) + heading_error(problem.dock_pose(2), sample.state(kHeading)));
    summary.closed_loop_cost += stage_cost.value(sample.state, control, target) * (next - time);
  }
  if (controller.corridor()) run.corridor = *controller.corridor();
  if (controller.route()) run.route = controller.route()->points();
  run.summary.route_astern = controller.route_astern();
  summary.held = !run.samples.empty() && run.samples.back().holding;
  summary.time_last_entered_s = inside_since;
  summary.dwell_s = inside_since >= 0.0 ? plant.time() - inside_since : 0.0;
  const Eigen::VectorXd& x = plant.state();
  summary.steps = static_cast<int>(run.samples.size());
  summary.final_position_error_m = std::hypot(x(kNorth) - problem.dock_pose(0), x(kEast) - problem.dock_pose(1));
  summary.final_heading_error_deg = std::abs(heading_error(x(kHeading), problem.dock_pose(2))) * 180.0 / std::numbers::pi;
  summary.final_speed_m_s = std::hypot(x(kSurge), x(kSway));
  summary.solve_time_median_s = internal::quantile(solve_times, 0.5);
  summary.solve_time_p95_s = internal::quantile(solve_times, 0.95);
  summary.solve_time_max_s = solve_times.empty() ? 0.0 : *std::max_element(solve_times.begin(), solve_times.end());
  summary.feedback_latency_median_s = internal::quantile(latencies, 0.5);
  summary.feedback_latency_p95_s = internal::quantile(latencies, 0.95);
  summary.feedback_latency_max_s = latencies.empty() ? 0.0 : *std::max_element(latencies.begin(), latencies.end());
  summary.iterations_median = internal::quantile(iterations, 0.5);
  summary.iterations_max = iterations.empty() ? 0 : static_cast<int>(*std::max_element(iterations.begin(), iterations.end()));
  if (iterations.size() > 1) {
    summary.warm_iterations_max = static_cast<int>(*std::max_element(iterations.begin() + 1, iterations.end()));
    summary.warm_solve_time_max_s = *std::max_element(solve_times.begin() + 1, solve_times.end());
  }
  summary.success = summary.settled && summary.min_boundary_distance_m >= 0.0;
  return run;
}

}  // namespace dockmpc
