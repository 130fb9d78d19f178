// The dockmpc command-line program (usage: cli/command_line.cpp, or `dockmpc --help`).
// Exit codes: 0 success, 1 the solve or docking did not succeed, 2 bad usage or bad input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <numbers>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/campaign.hpp"
#include "cli/command_line.hpp"
#include "cli/output_files.hpp"
#include "cli/plotting.hpp"
#include "cli/report.hpp"
#include "default_scenario.hpp"
#include "dockmpc/closed_loop.hpp"
#include "dockmpc/controller.hpp"
#include "dockmpc/scenario.hpp"
#include "dockmpc/region.hpp"
#include "dockmpc/solver.hpp"
#include "dockmpc/vessel.hpp"
#include "fault_stop_sweep.hpp"
#include "cli/log_files.hpp"
#include "regions/geometry.hpp"
#include "statistics.hpp"

namespace {

using dockmpc::cli::CommandLine;
using dockmpc::cli::UsageError;
using dockmpc::cli::closed_loop_csv;
using dockmpc::cli::trajectory_csv;
using dockmpc::cli::write_atomically;

// The backend's own word for how a solve ended, in brackets, where it says more than the status.
std::string detail_text(const dockmpc::SolveResult& result) {
  return result.detail == dockmpc::to_string(result.status) ? std::string() : " (" + result.detail + ")";
}

// How far the plan keeps S_b inside its scenario's region [m] (negative: outside), at the state
// nodes and on the whole path (the nodes and the collocation polynomials sampled at 50 points per
// interval): the plan judged in continuous time (docs/formulation.md, "Safe between the nodes"). Empty without a given region.
struct PlanClearance {
  bool known = false;
  double nodes = 0.0, dense = 0.0;
};

PlanClearance plan_clearance(const dockmpc::Scenario& scenario, const dockmpc::DockingSolver& solver,
                             const dockmpc::SolveResult& result) {
  PlanClearance c;
  if (scenario.problem.region.size() < 3 || result.trajectory.time.size() == 0) return c;
  const dockmpc::ConvexRegion region = dockmpc::ConvexRegion::from_vertices(scenario.problem.region, "region");
  const std::vector<Eigen::Vector2d> boundary = dockmpc::VesselModel(scenario.problem.vessel).safety_boundary();
  auto inside = [&](const Eigen::VectorXd& x) { return dockmpc::internal::boundary_distance(region, boundary, x.head<3>()); };
  c.known = true;
  c.nodes = std::numeric_limits<double>::infinity();
  for (int n = 0; n < result.trajectory.states.rows(); ++n) c.nodes = std::min(c.nodes, inside(result.trajectory.states.row(n).transpose()));
  c.dense = c.nodes;  // the nodes are points of the path too
  constexpr int kSamplesPerInterval = 50;
  const dockmpc::Transcription& t = scenario.problem.transcription;
  const int samples = kSamplesPerInterval * t.intervals;
  Eigen::VectorXd x(solver.state_size());
  for (int i = 0; i <= samples; ++i) {
    solver.state_at(result, t.horizon * i / samples, x);
    c.dense = std::min(c.dense, inside(x));
  }
  return c;
}

int run_solve(const CommandLine& line) {
  const std::string& trajectory_path = line.trajectory;
  const bool as_json = line.json;
  const dockmpc::Scenario scenario = dockmpc::load_scenario(line.input);
  if (!trajectory_path.empty()) dockmpc::cli::check_output_file(trajectory_path, "--trajectory");
  dockmpc::DockingSolver solver(scenario.problem, scenario.solver);
  const dockmpc::SolveResult result = solver.solve(scenario.initial_state);
  const dockmpc::NlpSize size = solver.size();
  const PlanClearance clearance = plan_clearance(scenario, solver, result);

  if (!trajectory_path.empty() && result.primal.size() > 0) {
    write_atomically(trajectory_path, trajectory_csv(dockmpc::VesselModel(scenario.problem.vessel), result.trajectory));
  }
  if (as_json) {
    nlohmann::json out = {{"scenario", scenario.name},
                          {"status", dockmpc::to_string(result.status)},
                          {"detail", result.detail},
                          {"backend", dockmpc::to_string(result.backend)},
                          {"handed_over", result.handed_over},
                          {"iterations", result.iterations},
                          {"damped_steps", result.damped_steps},
                          {"objective", result.objective},
                          {"solve_time_s", result.solve_time_s},
                          {"callback_time_s", result.callback_time_s},
                          {"variables", size.variables},
                          {"constraints", size.constraints},
                          {"jacobian_nonzeros", size.jacobian_nonzeros},
                          {"hessian_nonzeros", size.hessian_nonzeros}};
    if (clearance.known) {
      out["plan_clearance_nodes_m"] = clearance.nodes;
      out["plan_clearance_dense_m"] = clearance.dense;
    }
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("scenario     %s\n", scenario.name.c_str());
    std::printf("status       %s%s\n", dockmpc::to_string(result.status), detail_text(result).c_str());
    std::printf("backend      %s%s\n", dockmpc::to_string(result.backend),
                result.handed_over ? " (the Riccati backend handed over to Ipopt)" : "");
    std::printf("iterations   %d%s\n", result.iterations,
                result.damped_steps > 0 ? (" (" + std::to_string(result.damped_steps) + " damped)").c_str() : "");
    std::printf("objective    %.9g\n", result.objective);
    std::printf("solve time   %.4f s (%.4f s in dockmpc callbacks, %.4f s in the solver)\n", result.solve_time_s,
                result.callback_time_s, result.solve_time_s - result.callback_time_s);
    std::printf("NLP          %d variables, %d constraints, %d Jacobian and %d Hessian nonzeros\n", size.variables,
                size.constraints, size.jacobian_nonzeros, size.hessian_nonzeros);
    if (result.trajectory.time.size() > 0) {
      const Eigen::RowVectorXd last = result.trajectory.states.bottomRows(1);
      std::printf("final pose   x %.3f m, y %.3f m, heading %.3f deg\n", last(0), last(1), last(2) * 180.0 / 3.14159265358979);
    }
    if (clearance.known)
      std::printf("S_b inside   %.3f m at the nodes, %.3f m on the whole path (50 points per interval)\n", clearance.nodes,
                  clearance.dense);
    if (!trajectory_path.empty()) std::printf("trajectory   %s\n", trajectory_path.c_str());
  }
  return result.succeeded() ? 0 : 1;
}

nlohmann::json points_json(const std::vector<Eigen::Vector2d>& points) {
  nlohmann::json out = nlohmann::json::array();
  for (const Eigen::Vector2d& p : points) out.push_back({p.x(), p.y()});
  return out;
}

// [m] of the route the run followed (0 without one).
double route_length(const dockmpc::ClosedLoopRun& run) {
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < run.route.size(); ++i) length += (run.route[i + 1] - run.route[i]).norm();
  return length;
}

// The regions a docking used, for its figures: the corridor (path, regions, links) and, per
// sample, the region the vessel was in.
std::string regions_json(const dockmpc::ClosedLoopRun& run, dockmpc::RegionSource source) {
  nlohmann::json out;
  out["source"] = dockmpc::to_string(source);
  if (!run.corridor.regions.empty()) {
    nlohmann::json corridor;
    corridor["path"] = points_json(run.corridor.path);
    corridor["regions"] = nlohmann::json::array();
    for (const dockmpc::ConvexRegion& r : run.corridor.regions) corridor["regions"].push_back(points_json(r.vertices()));
    corridor["links"] = nlohmann::json::array();
    for (const Eigen::Vector3d& l : run.corridor.links) corridor["links"].push_back({l(0), l(1), l(2)});
    out["corridor"] = corridor;
  }
  if (!run.route.empty()) {
    // Every fifth metre is enough to draw it.
    std::vector<Eigen::Vector2d> drawn;
    for (std::size_t i = 0; i < run.route.size(); i += 5) drawn.push_back(run.route[i]);
    drawn.push_back(run.route.back());
    out["route"] = points_json(drawn);
    out["route_astern"] = run.summary.route_astern;
  }
  out["samples"] = nlohmann::json::array();
  for (const dockmpc::Sample& sample : run.samples)
    out["samples"].push_back({{"time", sample.time},
                              {"stage", sample.region_stage},
                              {"progress", sample.route_progress_m},
                              {"region", points_json(sample.region)}});
  return out.dump() + "\n";
}

int run_dock(const CommandLine& line) {
  std::string figures_path = line.figures, log_path = line.log;
  std::string scenario_text;
  if (line.input.empty()) {
    scenario_text = dockmpc::cli::kDefaultScenarioJson;
    if (figures_path.empty()) figures_path = std::string("out/") + dockmpc::cli::kDefaultScenarioName;
  } else {
    try {
      scenario_text = dockmpc::cli::read_file(line.input);
    } catch (const std::runtime_error& e) {
      throw dockmpc::ScenarioError(e.what());
    }
  }
  dockmpc::Scenario scenario = dockmpc::parse_scenario(
      scenario_text, line.input.empty() ? std::string("<embedded trondheim scenario>") : line.input);
  if (!line.regions.empty()) {
    const dockmpc::RegionSource source = line.regions == "corridor" ? dockmpc::RegionSource::kCorridor
                                         : line.regions == "sensed" ? dockmpc::RegionSource::kSensed
                                                                    : dockmpc::RegionSource::kGiven;
    try {
      dockmpc::use_regions(scenario, source);
    } catch (const std::invalid_argument& e) {
      throw dockmpc::ScenarioError((line.input.empty() ? std::string("<embedded trondheim scenario>") : line.input) +
                                   ": --regions " + line.regions + ": " + e.what());
    }
  }
  const dockmpc::RegionSource region_source = scenario.controller.regions.source;
  // Every output is checked before the docking is flown, so that the run is not lost at its end.
  if (!figures_path.empty()) {
    dockmpc::cli::prepare_output_folder(figures_path, "--figures");
    if (log_path.empty()) log_path = figures_path + "/" + scenario.name + "_log.csv";
  }
  if (!log_path.empty()) dockmpc::cli::check_output_file(log_path, "--log");
  const dockmpc::VesselModel model(scenario.problem.vessel);
  const Eigen::Vector3d dock = scenario.problem.dock_pose;
  auto progress = [&](const dockmpc::Sample& sample) {
    const int step = static_cast<int>(std::lround(sample.time / scenario.controller.sample_period));
    if (step % 10 != 0) return;
    const double distance = std::hypot(sample.state(0) - dock(0), sample.state(1) - dock(1));
    std::fprintf(stderr, "t %6.1f s  distance %7.2f m  heading %7.2f deg  speed %5.2f m/s  %-17s %3d it  %.3f s\n",
                 sample.time, distance, sample.state(2) * 180.0 / 3.14159265358979323846,
                 std::hypot(sample.state(3), sample.state(4)), dockmpc::to_string(sample.status), sample.iterations,
                 sample.solve_time_s);
  };
  const dockmpc::ClosedLoopRun run = dockmpc::run_closed_loop(scenario.problem, scenario.solver, scenario.controller,
                                                              scenario.simulation, scenario.initial_state, progress);
  if (!log_path.empty()) write_atomically(log_path, closed_loop_csv(model, run));
  std::vector<std::string> figures;
  if (!figures_path.empty()) {
    const std::string scenario_copy = figures_path + "/" + scenario.name + "_scenario.json";
    write_atomically(scenario_copy, scenario_text);
    std::vector<std::string> arguments{scenario_copy, log_path, figures_path};
    if (region_source != dockmpc::RegionSource::kGiven) {
      const std::string regions_path = figures_path + "/" + scenario.name + "_regions.json";
      write_atomically(regions_path, regions_json(run, region_source));
      arguments.insert(arguments.end(), {"--regions", regions_path});
    }
    figures = dockmpc::cli::run_plot_script("plot_docking.py", arguments, figures_path + "/figures.txt");
  }
  const dockmpc::ClosedLoopSummary& s = run.summary;
  if (line.json) {
    nlohmann::json out = {{"scenario", scenario.name},
                          {"success", s.success},
                          {"docked", s.docked},
                          {"settled", s.settled},
                          {"time_to_dock_s", s.docked ? nlohmann::json(s.time_to_dock_s) : nlohmann::json(nullptr)},
                          {"time_last_entered_s",
                           s.time_last_entered_s >= 0.0 ? nlohmann::json(s.time_last_entered_s) : nlohmann::json(nullptr)},
                          {"dwell_s", s.dwell_s},
                          {"time_to_berth_s", s.time_to_berth_s >= 0.0 ? nlohmann::json(s.time_to_berth_s) : nlohmann::json(nullptr)},
                          {"route_length_m", route_length(run)},
                          {"final_position_error_m", s.final_position_error_m},
                          {"final_heading_error_deg", s.final_heading_error_deg},
                          {"final_speed_m_s", s.final_speed_m_s},
                          {"min_boundary_distance_m", s.min_boundary_distance_m},
                          {"min_hull_distance_m", s.min_hull_distance_m},
                          {"closed_loop_cost", s.closed_loop_cost},
                          {"regions", dockmpc::to_string(region_source)},
                          {"corridor_regions", run.corridor.regions.size()},
                          {"corridor_error", run.corridor_error.empty() ? nlohmann::json(nullptr) : nlohmann::json(run.corridor_error)},
                          {"steps_without_corridor", s.steps_without_corridor},
                          {"solve_time_median_s", s.solve_time_median_s},
                          {"solve_time_p95_s", s.solve_time_p95_s},
                          {"solve_time_max_s", s.solve_time_max_s},
                          {"feedback_latency_median_s", s.feedback_latency_median_s},
                          {"feedback_latency_p95_s", s.feedback_latency_p95_s},
                          {"feedback_latency_max_s", s.feedback_latency_max_s},
                          {"iterations_median", s.iterations_median},
                          {"iterations_max", s.iterations_max},
                          {"warm_iterations_max", s.warm_iterations_max},
                          {"own_solve_iterations_max", s.own_solve_iterations_max},
                          {"own_solves_over_100", s.own_solves_over_100},
                          {"warm_solve_time_max_s", s.warm_solve_time_max_s},
                          {"fallbacks", s.fallbacks},
                          {"safe_stops", s.safe_stops},
                          {"budget_misses", s.budget_misses},
                          {"faults", s.faults},
                          {"stalls", s.stalls},
                          {"corridor_replans", s.corridor_replans},
                          {"left_region_recoveries", s.left_region_recoveries},
                          {"rejected_plans", s.rejected_plans},
                          {"failure_recoveries", s.failure_recoveries},
                          {"corrected_iterates", s.corrected_iterates},
                          {"max_plan_slack_m", s.max_plan_slack_m},
                          {"reach_recoveries", s.reach_recoveries},
                          {"disturbance_estimate",
                           run.samples.empty() ? nlohmann::json(nullptr)
                                               : nlohmann::json({run.samples.back().disturbance_estimate(0),
                                                                 run.samples.back().disturbance_estimate(1),
                                                                 run.samples.back().disturbance_estimate(2)})},
                          {"held", s.held},
                          {"route_astern", s.route_astern},
                          {"sensitivity_corrected_steps", s.sensitivity_corrected},
                          {"steps", s.steps}};
    if (!figures.empty()) out["figures"] = figures;
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("scenario            %s\n", scenario.name.c_str());
    std::printf("success             %s\n", s.success ? "yes" : "no");
    if (s.docked) std::printf("time to dock        %.1f s\n", s.time_to_dock_s);
    else std::printf("time to dock        not docked within %.0f s\n", scenario.simulation.time_limit);
    if (s.time_last_entered_s >= 0.0)
      std::printf("settled             %s: held %.1f s of %.0f s from %.1f s on\n", s.settled ? "yes" : "no", s.dwell_s,
                  scenario.simulation.dwell_time, s.time_last_entered_s);
    else
      std::printf("settled             no\n");
    if (s.time_to_berth_s >= 0.0)
      std::printf("on the berth        at %.1f s (within %.1f m and %.1f deg), %.1f s after docking\n", s.time_to_berth_s,
                  scenario.simulation.tolerances.berthed_position,
                  scenario.simulation.tolerances.berthed_heading * 180.0 / 3.14159265358979323846,
                  s.time_to_berth_s - s.time_to_dock_s);
    std::printf("final errors        %.3f m, %.3f deg, speed %.3f m/s\n", s.final_position_error_m,
                s.final_heading_error_deg, s.final_speed_m_s);
    if (region_source == dockmpc::RegionSource::kGiven) {
      std::printf("closest to boundary %.3f m%s\n", s.min_boundary_distance_m,
                  s.min_boundary_distance_m < 0 ? " (VIOLATION)" : "");
    } else {
      std::printf("regions             %s%s\n", dockmpc::to_string(region_source),
                  run.corridor.regions.empty() ? ""
                                               : (" of " + std::to_string(run.corridor.regions.size()) + " regions").c_str());
      if (!run.corridor_error.empty())
        std::printf("without a corridor  %d steps, held in a region around the vessel: %s\n", s.steps_without_corridor,
                    run.corridor_error.c_str());
      if (!run.route.empty())
        std::printf("route               %.0f m, start to berth%s, reached %.0f m along it\n", route_length(run),
                    s.route_astern ? " stern first" : "", run.samples.empty() ? 0.0 : run.samples.back().route_progress_m);
      std::printf("closest to land     S_b %.3f m, hull %.3f m%s\n", s.min_boundary_distance_m, s.min_hull_distance_m,
                  s.min_boundary_distance_m < 0 ? " (VIOLATION)" : "");
    }
    std::printf("closed-loop cost    %.6g (the stage cost along the flown path)\n", s.closed_loop_cost);
    std::printf("solve time          median %.4f s, p95 %.4f s, max %.4f s\n", s.solve_time_median_s,
                s.solve_time_p95_s, s.solve_time_max_s);
    std::printf("feedback latency    median %.6f s, p95 %.6f s, max %.6f s (measurement to command)\n",
                s.feedback_latency_median_s, s.feedback_latency_p95_s, s.feedback_latency_max_s);
    std::printf("iterations          median %.0f, max %d (after the first step: %d; warm solves alone: max %d, %d over 100)\n",
                s.iterations_median, s.iterations_max, s.warm_iterations_max, s.own_solve_iterations_max,
                s.own_solves_over_100);
    std::printf("fallbacks           %d of %d steps (%d commands corrected by the sensitivity)\n", s.fallbacks, s.steps,
                s.sensitivity_corrected);
    if (s.stalls > 0) std::printf("stalls              %d (re-planned from other guesses)\n", s.stalls);
    if (s.corridor_replans > 0)
      std::printf("new corridors       %d (planned from where the vessel was, after a long safe stop or before holding)\n", s.corridor_replans);
    if (s.reach_recoveries > 0)
      std::printf("before holding      %d (plans that did not reach the berth after a fault: re-planned from other guesses)\n",
                  s.reach_recoveries);
    if (s.left_region_recoveries > 0)
      std::printf("plans that left     %d (S_b out of its regions by more than %.2f m: re-planned from other guesses)\n",
                  s.left_region_recoveries, scenario.controller.replan_slack);
    if (s.failure_recoveries > 0)
      std::printf("before a safe stop  %d (failed solves: re-planned from other guesses)\n", s.failure_recoveries);
    if (s.corrected_iterates > 0)
      std::printf("corrected iterates  %d (real-time iterates off the dynamics by more than %g: more Newton steps)\n",
                  s.corrected_iterates, scenario.controller.real_time_max_violation);
    if (s.max_plan_slack_m > scenario.controller.replan_slack || s.rejected_plans > 0)
      std::printf("plan slack          %.2f m at most in a plan flown; %d plans not flown (more than %.2f m beyond the vessel's own)\n",
                  s.max_plan_slack_m, s.rejected_plans, scenario.controller.max_plan_slack);
    if (!run.samples.empty()) {
      const Eigen::Vector3d& b = run.samples.back().disturbance_estimate;
      std::printf("disturbance at end  %.1f kN north, %.1f kN east, %.2f MN m (estimated)\n", b(0) / 1e3, b(1) / 1e3,
                  b(2) / 1e6);
    }
    if (s.faults > 0)
      std::printf("thruster faults     %d%s\n", s.faults,
                  s.held ? ": the berth out of reach with what is left; holding the vessel inside the region" : "");
    if (!log_path.empty()) std::printf("log                 %s\n", log_path.c_str());
    for (const std::string& figure : figures) std::printf("figure              %s\n", figure.c_str());
  }
  return s.success ? 0 : 1;
}

double median(const std::vector<double>& values) { return dockmpc::internal::quantile(values, 0.5); }

// The advanced-step latency, measured: the controller (scenario options, advanced step) flies
// the nominal plant for `samples` samples; each feedback() after the first is timed.
std::vector<double> advanced_step_latencies(const dockmpc::Scenario& scenario, int samples) {
  dockmpc::ControllerOptions options = scenario.controller;
  options.feedback = dockmpc::FeedbackScheme::kAdvancedStep;
  dockmpc::Controller controller(scenario.problem, scenario.solver, options);
  dockmpc::PlantSimulator plant(scenario.problem.vessel, {}, scenario.simulation.max_substep);
  plant.reset(scenario.initial_state);
  std::vector<double> latencies;
  for (int step = 0; step <= samples; ++step) {
    const dockmpc::ControllerOutput output = controller.feedback(plant.time(), plant.state());
    if (step > 0 && output.sensitivity_corrected) latencies.push_back(output.feedback_latency_s);
    controller.prepare();
    plant.advance(output.command, options.sample_period);
  }
  return latencies;
}

int run_sensitivity(const CommandLine& line) {
  const dockmpc::Scenario scenario = dockmpc::load_scenario(line.input);
  dockmpc::DockingSolver solver(scenario.problem, scenario.solver);
  const dockmpc::SolveResult result = solver.solve(scenario.initial_state);
  dockmpc::Sensitivity sensitivity;
  constexpr int kRepetitions = 5;
  std::vector<double> factor_times, solve_times;
  bool ok = result.succeeded();
  double first_factor_time = 0.0;
  for (int i = 0; ok && i < kRepetitions; ++i) {
    ok = solver.sensitivity(result, sensitivity);
    if (i == 0) first_factor_time = sensitivity.factor_time_s;
    factor_times.push_back(sensitivity.factor_time_s);
    solve_times.push_back(sensitivity.solve_time_s);
  }
  const std::vector<double> latencies = ok ? advanced_step_latencies(scenario, 10) : std::vector<double>{};
  const dockmpc::VesselModel model(scenario.problem.vessel);
  std::vector<std::string> controls, states = {"x", "y", "psi", "u", "v", "r"};
  for (int i = 0; i < model.thruster_count(); ++i) controls.push_back("f" + std::to_string(i + 1));
  for (int a = 0; a < model.azimuth_count(); ++a) controls.push_back("omega" + std::to_string(a + 1));
  for (int a = 0; a < model.azimuth_count(); ++a) states.push_back("alpha" + std::to_string(a + 1));

  if (line.json) {
    nlohmann::json gain = nlohmann::json::array();
    for (int row = 0; ok && row < sensitivity.gain.rows(); ++row) {
      nlohmann::json values = nlohmann::json::array();
      for (int col = 0; col < sensitivity.gain.cols(); ++col) values.push_back(sensitivity.gain(row, col));
      gain.push_back(values);
    }
    nlohmann::json out = {{"scenario", scenario.name},
                          {"status", ok ? std::string("ok") : "failed: " + result.detail},
                          {"solver_status", dockmpc::to_string(result.status)},
                          {"solver_detail", result.detail},
                          {"K", ok ? gain : nlohmann::json(nullptr)},
                          {"rows", controls},
                          {"columns", states},
                          {"kkt_dimension", sensitivity.kkt_dimension},
                          {"kkt_nonzeros", sensitivity.kkt_nonzeros},
                          {"kkt_factor_time_s", median(factor_times)},
                          {"kkt_first_factor_time_s", first_factor_time},
                          {"kkt_solve_time_s", median(solve_times)},
                          {"feedback_latency_s", latencies.empty() ? nlohmann::json(nullptr) : nlohmann::json(median(latencies))},
                          {"feedback_latency_max_s", latencies.empty() ? nlohmann::json(nullptr)
                                                                       : nlohmann::json(*std::max_element(latencies.begin(), latencies.end()))},
                          {"feedback_latency_samples", latencies.size()}};
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("scenario            %s\n", scenario.name.c_str());
    std::printf("solve               %s%s, %d iterations\n", dockmpc::to_string(result.status), detail_text(result).c_str(),
                result.iterations);
    if (!ok) {
      std::printf("sensitivity         not available (%s)\n", result.succeeded() ? "KKT factorisation failed" : "no solution");
      return 1;
    }
    std::printf("K = dU(0)/dx0       rows %s..%s, columns %s..%s (SI units)\n", controls.front().c_str(),
                controls.back().c_str(), states.front().c_str(), states.back().c_str());
    for (int row = 0; row < sensitivity.gain.rows(); ++row) {
      std::printf("  %-7s", controls[row].c_str());
      for (int col = 0; col < sensitivity.gain.cols(); ++col) std::printf(" %12.5g", sensitivity.gain(row, col));
      std::printf("\n");
    }
    std::printf("KKT matrix          %d rows, %d nonzeros\n", sensitivity.kkt_dimension, sensitivity.kkt_nonzeros);
    std::printf("KKT factor          median %.6f s (first, with the symbolic analysis, %.6f s)\n", median(factor_times),
                first_factor_time);
    std::printf("KKT solve           median %.6f s (%d right-hand sides: d(primal)/dx0, K included)\n",
                median(solve_times), static_cast<int>(sensitivity.gain.cols()));
    std::printf("feedback latency    median %.9f s over %zu advanced-step samples\n", median(latencies), latencies.size());
  }
  return ok ? 0 : 1;
}


// The program itself, for the campaign's --jobs processes.
std::string own_path(const char* argv0) {
  std::error_code error;
  const std::filesystem::path path = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::string(argv0) : path.string();
}

// The fault stops of the scenario's vessel (src/fault_stop_sweep.hpp) against its speed envelope.
int run_braking(const CommandLine& line) {
  const dockmpc::Scenario scenario = dockmpc::load_scenario(line.input);
  const dockmpc::Transcription& transcription = scenario.problem.transcription;
  const double deceleration = transcription.braking_deceleration, reaction = transcription.braking_reaction_time;
  const dockmpc::internal::FaultStopSweepOptions options;
  const std::vector<dockmpc::internal::FaultStopRow> rows = dockmpc::internal::sweep_fault_stops(scenario.problem.vessel, options);
  auto envelope = [&](double w) { return deceleration > 0.0 ? reaction * w + w * w / (2.0 * deceleration) : 0.0; };
  const std::vector<double> decelerations = {0.05, 0.1, 0.15, 0.2, 0.3};
  constexpr double kDegree = 180.0 / std::numbers::pi;
  if (line.json) {
    nlohmann::json out_rows = nlohmann::json::array();
    for (const auto& row : rows) {
      std::vector<double> angles;
      for (double a : row.worst.angles) angles.push_back(a * kDegree);
      out_rows.push_back({{"failure", row.failure}, {"speed_m_s", row.speed}, {"cases", row.cases},
                          {"not_stopped", row.not_stopped}, {"travel_m", row.worst.travel},
                          {"direction_deg", row.worst.direction * kDegree}, {"azimuth_angles_deg", angles},
                          {"stop_time_s", row.worst.stop_time}, {"turned_deg", row.worst.turned * kDegree},
                          {"envelope_m", deceleration > 0.0 ? nlohmann::json(envelope(row.speed)) : nlohmann::json(nullptr)}});
    }
    nlohmann::json covering = nlohmann::json::array();
    for (double a : decelerations)
      covering.push_back({{"deceleration_m_s2", a}, {"reaction_time_s", dockmpc::internal::covering_reaction_time(rows, a)}});
    nlohmann::json out = {{"scenario", scenario.name}, {"rows", out_rows}, {"covering", covering},
                          {"braking_deceleration", deceleration}, {"braking_reaction_time_s", reaction},
                          {"covering_reaction_time_s", deceleration > 0.0 ? nlohmann::json(dockmpc::internal::covering_reaction_time(rows, deceleration))
                                                                           : nlohmann::json(nullptr)}};
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("scenario   %s (vessel %s)\n", scenario.name.c_str(), scenario.problem.vessel.name.c_str());
  std::printf("grid       directions every %.0f deg, azimuth angles every %.0f deg, commands held %.1f s\n",
              options.direction_step * kDegree, options.angle_step * kDegree, options.sample_period);
  if (deceleration > 0.0)
    std::printf("envelope   B = %.1f s w + w^2 / (2 x %.3f m/s^2)\n", reaction, deceleration);
  else
    std::printf("envelope   none (transcription.braking_deceleration 0)\n");
  std::printf("%-20s %6s %6s %9s %9s  %s\n", "failure", "speed", "cases", "travel", "envelope", "worst case");
  for (const auto& row : rows) {
    std::string angles;
    for (double a : row.worst.angles) {
      if (!angles.empty()) angles += ' ';
      angles += std::to_string(std::lround(a * kDegree));
    }
    char envelope_text[32] = "-";
    if (deceleration > 0.0) std::snprintf(envelope_text, sizeof envelope_text, "%.1f m", envelope(row.speed));
    std::printf("%-20s %4.1f m/s %5d %7.1f m %9s  moving %.0f deg, azimuths at %s deg, stopped at %.1f s, turned %.1f deg",
                row.failure.c_str(), row.speed, row.cases, row.worst.travel, envelope_text, row.worst.direction * kDegree,
                angles.c_str(), row.worst.stop_time, row.worst.turned * kDegree);
    if (row.not_stopped > 0) std::printf(", %d cases not stopped", row.not_stopped);
    std::printf("\n");
  }
  std::printf("reaction times that cover every case:");
  for (double a : decelerations) std::printf(" %.1f s at %.2f m/s^2;", dockmpc::internal::covering_reaction_time(rows, a), a);
  std::printf("\n");
  if (deceleration > 0.0)
    std::printf("the scenario's deceleration %.3f m/s^2 needs %.1f s (it has %.1f s)\n", deceleration,
                dockmpc::internal::covering_reaction_time(rows, deceleration), reaction);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> arguments(argv + 1, argv + argc);
  try {
    const CommandLine line = dockmpc::cli::parse_command_line(arguments);
    if (line.command == "help") {
      std::cout << dockmpc::cli::kUsage;
      return 0;
    }
    if (line.command == "solve") return run_solve(line);
    if (line.command == "dock") return run_dock(line);
    if (line.command == "sensitivity") return run_sensitivity(line);
    if (line.command == "campaign") return dockmpc::cli::run_campaign(line, own_path(argv[0]));
    if (line.command == "braking") return run_braking(line);
    return dockmpc::cli::run_report(line);
  } catch (const UsageError& e) {
    std::cerr << "dockmpc: " << e.what() << "\n";
    if (arguments.empty()) std::cerr << dockmpc::cli::kUsage;
    else std::cerr << "(dockmpc --help gives the usage)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "dockmpc: " << e.what() << "\n";
    return 2;
  }
}
