#include "dockmpc/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>

#include "dockmpc/chart.hpp"
#include "dockmpc/region.hpp"
#include "dockmpc/simulator.hpp"
#include "dockmpc/model/field_error.hpp"
#include "io/json_reader.hpp"
#include "ipopt/ipopt_backend.hpp"

namespace dockmpc {
namespace {

using nlohmann::json;
using internal::ObjectReader;

constexpr double kDegree = std::numbers::pi / 180.0;

Thruster read_thruster(const json& value, const std::string& path) {
  ObjectReader r(value, path);
  Thruster t;
  t.name = r.text("name", "");
  const std::string kind = r.text("kind", "azimuth");
  if (kind == "azimuth") t.kind = ThrusterKind::kAzimuth;
  else if (kind == "tunnel") t.kind = ThrusterKind::kTunnel;
  else if (kind == "fixed") t.kind = ThrusterKind::kFixed;
  else throw_field_error(r.field("kind"), "must be \"azimuth\", \"tunnel\" or \"fixed\", got \"" + kind + "\"");
  t.position_x = r.number("x");
  t.position_y = r.number("y");
  t.min_force = r.number("min_force");
  t.max_force = r.number("max_force");
  if (t.kind == ThrusterKind::kAzimuth) {
    t.min_angle = r.number("min_angle_deg") * kDegree;
    t.max_angle = r.number("max_angle_deg") * kDegree;
    t.max_rate = r.number("max_rate_deg_s") * kDegree;
  } else {
    t.fixed_angle = r.number("angle_deg", t.kind == ThrusterKind::kTunnel ? 90.0 : 0.0) * kDegree;
  }
  r.finish();
  return t;
}

VesselParameters read_vessel(const json& value) {
  ObjectReader r(value, "vessel");
  const std::string preset = r.text("preset", "northern_clipper");
  if (preset != "northern_clipper" && preset != "none")
    throw_field_error("vessel.preset", "must be \"northern_clipper\" or \"none\", got \"" + preset + "\"");
  VesselParameters p = preset == "northern_clipper" ? northern_clipper() : VesselParameters{};
  p.name = r.text("name", p.name);
  auto read_matrix = [&](const std::string& key, Eigen::Matrix3d& target) {
    if (!r.has(key)) {
      r.mark_used(key);
      return;
    }
    const Eigen::VectorXd entries = r.vector(key, 9);
    for (int i = 0; i < 9; ++i) target(i / 3, i % 3) = entries(i);
  };
  read_matrix("mass", p.mass);
  read_matrix("damping", p.damping);
  if (r.has("thrusters")) {
    const json& list = r.at("thrusters");
    if (!list.is_array()) throw_field_error("vessel.thrusters", "must be an array, got " + internal::excerpt(list));
    p.thrusters.clear();
    for (std::size_t i = 0; i < list.size(); ++i)
      p.thrusters.push_back(read_thruster(list[i], "vessel.thrusters[" + std::to_string(i) + "]"));
  } else {
    r.mark_used("thrusters");
  }
  if (r.has("hull")) p.hull = r.points("hull");
  else r.mark_used("hull");
  p.safety_scale = r.number("safety_scale", p.safety_scale);
  r.finish();
  return p;
}

Eigen::Vector3d read_pose(ObjectReader& parent, const std::string& key) {
  ObjectReader r(parent.at(key), parent.field(key));
  const Eigen::Vector3d pose(r.number("x"), r.number("y"), r.number("heading_deg") * kDegree);
  r.finish();
  return pose;
}

// Reads the optional object `key` of `parent` with `read` (then rejects any key it did not read),
// or marks it read when absent.
template <class Read>
void optional_object(ObjectReader& parent, const std::string& key, Read&& read) {
  if (!parent.has(key)) {
    parent.mark_used(key);
    return;
  }
  ObjectReader object(parent.at(key), parent.field(key));
  read(object);
  object.finish();
}

// Land from a chart (include/dockmpc/chart.hpp): `path` relative to the scenario's folder.
void read_land_file(ObjectReader& parent, const std::string& folder, std::vector<LandPolygon>& land) {
  ObjectReader f(parent.at("land_file"), "land_file");
  std::filesystem::path path = f.text("path", "");
  if (path.empty()) throw_field_error("land_file.path", "must name a GeoJSON file, got \"\"");
  if (path.is_relative() && !folder.empty()) path = std::filesystem::path(folder) / path;
  ObjectReader o(f.at("origin"), "land_file.origin");
  GeoOrigin origin;
  origin.latitude_deg = o.number("latitude_deg");
  origin.longitude_deg = o.number("longitude_deg");
  o.finish();
  f.finish();
  try {
    const std::vector<LandPolygon> charted = read_geojson_land(path.string(), origin);
    land.insert(land.end(), charted.begin(), charted.end());
  } catch (const ChartError& e) {
    throw_field_error("land_file", e.what());
  }
}

// The land block: named polygons [m] in the north-east frame.
void read_land(const json& list, std::vector<LandPolygon>& land) {
  if (!list.is_array()) throw_field_error("land", "must be an array of {name, polygon}, got " + internal::excerpt(list));
  for (std::size_t i = 0; i < list.size(); ++i) {
    ObjectReader l(list[i], "land[" + std::to_string(i) + "]");
    LandPolygon polygon;
    polygon.name = l.text("name", "land " + std::to_string(i));
    polygon.vertices = l.points("polygon");
    l.finish();
    if (polygon.vertices.size() < 3)
      throw_field_error("land[" + std::to_string(i) + "].polygon",
                        "needs at least 3 vertices, got " + std::to_string(polygon.vertices.size()));
    land.push_back(std::move(polygon));
  }
}

// The start block: the initial state [x, y, psi, u, v, r, alpha...] (degrees in the file).
Eigen::VectorXd read_start(ObjectReader& start, const VesselParameters& vessel, const VesselModel& model) {
  const Eigen::Vector3d pose = read_pose(start, "pose");
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  start.optional_vector("velocity", 3, velocity);
  Eigen::VectorXd angles = Eigen::VectorXd::Zero(model.azimuth_count());
  if (start.has("azimuth_angles_deg")) angles = start.vector("azimuth_angles_deg", model.azimuth_count()) * kDegree;
  else start.mark_used("azimuth_angles_deg");
  for (int a = 0; a < model.azimuth_count(); ++a) {
    const Thruster& t = vessel.thrusters[model.azimuth_thruster(a)];
    if (angles(a) < t.min_angle - 1e-12 || angles(a) > t.max_angle + 1e-12)
      throw_field_error("start.azimuth_angles_deg[" + std::to_string(a) + "]",
                        "must lie within the thruster's angle limits, got " + format_number(angles(a) / kDegree));
  }
  Eigen::VectorXd state(model.state_size());
  state << pose, velocity, angles;
  return state;
}

// The faults block: which thruster fails when, and how.
void read_faults(const json& list, const std::vector<Thruster>& thrusters, std::vector<ThrusterFault>& faults) {
  if (!list.is_array()) throw_field_error("faults", "must be an array of {thruster, at_s, mode}, got " + internal::excerpt(list));
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = "faults[" + std::to_string(i) + "]";
    ObjectReader f(list[i], path);
    ThrusterFault fault;
    const std::string name = f.text("thruster", "");
    const auto found = std::find_if(thrusters.begin(), thrusters.end(), [&](const Thruster& t) { return t.name == name; });
    if (found == thrusters.end()) {
      std::string names;
      for (const Thruster& t : thrusters) names += (names.empty() ? "\"" : ", \"") + t.name + "\"";
      throw_field_error(path + ".thruster", "must name a thruster (" + names + "), got \"" + name + "\"");
    }
    fault.thruster = static_cast<int>(found - thrusters.begin());
    fault.time = f.number("at_s");
    if (!(fault.time >= 0.0))
      throw_field_error(path + ".at_s", "must be >= 0, got " + format_number(fault.time));
    fault.mode = f.choice<ThrusterStatus>("mode", "lost", {{"lost", ThrusterStatus::kLost}, {"stuck", ThrusterStatus::kStuck}});
    if (fault.mode == ThrusterStatus::kStuck && found->kind != ThrusterKind::kAzimuth)
      throw_field_error(path + ".mode", "\"stuck\" needs an azimuth thruster, got \"" + name + "\"");
    f.finish();
    faults.push_back(fault);
  }
}

// The regions block: where the controller's regions come from and their shape; the source.
RegionSource read_regions(ObjectReader& g, Scenario& s) {
  const RegionSource source = g.choice<RegionSource>("source", "given", {{"given", RegionSource::kGiven},
                                                      {"corridor", RegionSource::kCorridor},
                                                      {"sensed", RegionSource::kSensed}});
  RegionOptions& o = s.controller.regions;
  SafeRegionOptions& shape = o.corridor.region;
  shape.max_faces = g.integer("max_faces", shape.max_faces);
  shape.clearance = g.number("clearance_m", shape.clearance);
  shape.reach = g.number("reach_m", shape.reach);
  shape.growth_passes = g.integer("growth_passes", shape.growth_passes);
  std::string error;
  if (!shape.IsValid(&error)) throw std::invalid_argument("regions." + error);
  o.sensed = shape;
  if (g.has("sensed_clearance_m")) o.sensed.clearance = g.number("sensed_clearance_m");
  else g.mark_used("sensed_clearance_m");
  if (!o.sensed.IsValid(&error)) throw std::invalid_argument("regions.sensed_" + error);
  if (g.has("corridor")) {
    ObjectReader c(g.at("corridor"), "regions.corridor");
    o.corridor.grid_cell = c.number("grid_cell_m", o.corridor.grid_cell);
    o.corridor.path_clearance = c.number("path_clearance_m", o.corridor.path_clearance);
    o.corridor.margin = c.number("margin_m", o.corridor.margin);
    o.corridor.max_regions = c.integer("max_regions", o.corridor.max_regions);
    o.corridor.nominal_speed = c.number("nominal_speed_m_s", o.corridor.nominal_speed);
    o.corridor.final_leg = c.number("final_leg_m", o.corridor.final_leg);
    o.corridor.hand_over_at_pace = c.boolean("hand_over_at_pace", o.corridor.hand_over_at_pace);
    o.corridor.replan_after_safe_stops = c.integer("replan_after_safe_stops", o.corridor.replan_after_safe_stops);
    o.corridor.replan_interval = c.number("replan_interval_s", o.corridor.replan_interval);
    o.corridor.replan_before_holding = c.boolean("replan_before_holding", o.corridor.replan_before_holding);
    c.finish();
    if (!o.corridor.IsValid(&error)) throw std::invalid_argument("regions.corridor." + error);
  } else {
    g.mark_used("corridor");
  }
  optional_object(g, "route", [&](ObjectReader& c) {
    o.route.enabled = c.boolean("enabled", o.route.enabled);
    o.route.corner_radius = c.number("corner_radius_m", o.route.corner_radius);
    o.route.approach = c.number("approach_m", o.route.approach);
    o.route.spacing = c.number("spacing_m", o.route.spacing);
    o.route.astern = c.boolean("astern", o.route.astern);
  });
  if (!o.route.IsValid(&error)) throw std::invalid_argument("regions.route." + error);
  if (g.has("sensor")) {
    ObjectReader c(g.at("sensor"), "regions.sensor");
    RangeSensorOptions& sensor = s.simulation.sensor;
    sensor.max_range = c.number("max_range_m", sensor.max_range);
    sensor.beams = c.integer("beams", sensor.beams);
    c.finish();
    if (!sensor.IsValid(&error)) throw std::invalid_argument("regions.sensor." + error);
  } else {
    g.mark_used("sensor");
  }
  return source;
}

// The speed limits [m/s, deg/s in the file].
void read_velocity_limit(ObjectReader& v, DockingProblem& problem) {
  Eigen::Vector3d& limit = problem.velocity_limit;
  limit(0) = v.number("surge_m_s", limit(0));
  limit(1) = v.number("sway_m_s", limit(1));
  limit(2) = v.number("yaw_rate_deg_s", limit(2) / kDegree) * kDegree;
  problem.astern_limit = v.number("astern_m_s", problem.astern_limit);
  if (!(problem.astern_limit >= 0.0))
    throw_field_error("velocity_limit.astern_m_s", "must be >= 0, got " + format_number(problem.astern_limit));
  for (int i = 0; i < 3; ++i)
    if (!(limit(i) > 0.0))
      throw_field_error("velocity_limit", "every limit must be > 0, got " + format_number(limit(i)));
}

// The cost weights, one per thruster where they are per thruster.
void read_weights(ObjectReader& w, const VesselModel& model, CostWeights& weights) {
  w.optional_vector("pose", 3, weights.pose);
  w.optional_vector("velocity", 3, weights.velocity);
  w.optional_vector("force", model.thruster_count(), weights.force);
  w.optional_vector("thruster_weights", model.thruster_count(), weights.thruster_weights);
  weights.singularity_weight = w.number("singularity_weight", weights.singularity_weight);
  weights.singularity_epsilon = w.number("singularity_epsilon", weights.singularity_epsilon);
  weights.berth_weight = w.number("berth_weight", weights.berth_weight);
  weights.berth_radius = w.number("berth_radius_m", weights.berth_radius);
}

// The transcription: horizon, grid, degree, the spatial rows and their penalties.
void read_transcription(ObjectReader& t, Transcription& tr) {
  tr.horizon = t.number("horizon_s", tr.horizon);
  tr.intervals = t.integer("intervals", tr.intervals);
  tr.degree = t.integer("degree", tr.degree);
  tr.spatial_slack_penalty = t.number("spatial_slack_penalty", tr.spatial_slack_penalty);
  tr.speed_slack_penalty = t.number("speed_slack_penalty", tr.speed_slack_penalty);
  tr.spatial_backoff = t.number("spatial_backoff_m", tr.spatial_backoff);
  tr.motion_margin = t.boolean("motion_margin", tr.motion_margin);
  tr.path_margin = t.boolean("path_margin", tr.path_margin);
  tr.braking_deceleration = t.number("braking_deceleration", tr.braking_deceleration);
  tr.braking_reaction_time = t.number("braking_reaction_time_s", tr.braking_reaction_time);
  tr.spatial = t.choice<SpatialPlacement>("spatial", "collocation_points_and_interval_ends",
                        {{"collocation_points_and_interval_ends", SpatialPlacement::kCollocationPointsAndIntervalEnds},
                         {"interval_ends", SpatialPlacement::kIntervalEnds}});
}

// The solver: backend, tolerance, limits, scaling, the Riccati backend's options, Ipopt's by name.
void read_solver(ObjectReader& o, SolverOptions& so) {
  so.backend = o.choice<SolverBackend>("backend", "riccati",
                                       {{"riccati", SolverBackend::kRiccati}, {"ipopt", SolverBackend::kIpopt}});
  so.tolerance = o.number("tolerance", so.tolerance);
  so.max_iterations = o.integer("max_iterations", so.max_iterations);
  so.max_cpu_time = o.number("max_cpu_time_s", so.max_cpu_time);
  so.print_level = o.integer("print_level", so.print_level);
  if (o.has("scaling")) {
    ObjectReader sc(o.at("scaling"), "solver.scaling");
    so.scaling.position = sc.number("position_m", so.scaling.position);
    so.scaling.heading = sc.number("heading_rad", so.scaling.heading);
    so.scaling.speed = sc.number("speed_m_s", so.scaling.speed);
    so.scaling.yaw_rate = sc.number("yaw_rate_rad_s", so.scaling.yaw_rate);
    so.scaling.angle = sc.number("angle_rad", so.scaling.angle);
    so.scaling.objective = sc.number("objective", so.scaling.objective);
    sc.finish();
  } else {
    o.mark_used("scaling");
  }
  if (o.has("riccati")) {
    ObjectReader ri(o.at("riccati"), "solver.riccati");
    so.riccati.barrier_init = ri.number("barrier_init", so.riccati.barrier_init);
    so.riccati.adaptive_barrier = ri.boolean("adaptive_barrier", so.riccati.adaptive_barrier);
    so.riccati.probing_oracle = ri.choice<bool>("barrier_oracle", "quality_function",
                                                {{"quality_function", false}, {"probing", true}});
    so.riccati.hand_over_to_ipopt = ri.boolean("hand_over_to_ipopt", so.riccati.hand_over_to_ipopt);
    ri.finish();
  } else {
    o.mark_used("riccati");
  }
  if (o.has("ipopt")) {
    ObjectReader io(o.at("ipopt"), "solver.ipopt");  // any Ipopt option, by its type
    for (const auto& [name, value] : o.at("ipopt").items()) {
      if (value.is_string()) so.ipopt_string_options[name] = io.text(name, "");
      else if (value.is_number_integer()) so.ipopt_integer_options[name] = io.integer(name, 0);
      else if (value.is_number()) so.ipopt_numeric_options[name] = io.number(name);
      else throw_field_error("solver.ipopt." + name, "must be a string or a number, got " + internal::excerpt(value));
    }
    io.finish();
  } else {
    o.mark_used("ipopt");
  }
  std::string error;
  if (!so.IsValid(&error)) throw std::invalid_argument(error);
  internal::check_ipopt_options(so);
}

// The closed loop: the controller's budget, warm start, feedback, holds and stalls; the run's length.
void read_closed_loop(ObjectReader& c, ControllerOptions& co, SimulationSettings& simulation) {
  co.sample_period = c.number("sample_period_s", co.sample_period);
  co.max_solve_time = c.number("max_solve_time_s", co.max_solve_time);
  co.max_iterations = c.integer("max_iterations", co.max_iterations);
  co.real_time_iterations = c.integer("real_time_iterations", co.real_time_iterations);
  co.real_time_max_violation = c.number("real_time_max_violation", co.real_time_max_violation);
  co.real_time_short_step = c.number("real_time_short_step", co.real_time_short_step);
  co.cold_solve_time = c.number("cold_solve_time_s", co.cold_solve_time);
  co.cold_iterations = c.integer("cold_iterations", co.cold_iterations);
  co.max_consecutive_failures = c.integer("max_consecutive_failures", co.max_consecutive_failures);
  co.safe_stop = c.choice<SafeStop>("safe_stop", "brake", {{"brake", SafeStop::kBrake}, {"zero_thrust", SafeStop::kZeroThrust}});
  co.spatial_slack_penalty = c.number("spatial_slack_penalty", co.spatial_slack_penalty);
  co.speed_slack_penalty = c.number("speed_slack_penalty", co.speed_slack_penalty);
  co.replan_slack = c.number("replan_slack_m", co.replan_slack);
  co.max_plan_slack = c.number("max_plan_slack_m", co.max_plan_slack);
  co.replan_wait = c.number("replan_wait_s", co.replan_wait);
  co.spatial_backoff = c.number("spatial_backoff_m", co.spatial_backoff);
  co.warm_start_barrier = c.number("warm_start_barrier", co.warm_start_barrier);
  co.warm_start = c.choice<WarmStart>("warm_start", "fixed_grid",
                           {{"primal_dual", WarmStart::kShiftedPrimalDual},
                            {"fixed_grid", WarmStart::kFixedGrid},
                            {"primal", WarmStart::kShiftedPrimal},
                            {"previous_primal_dual", WarmStart::kPreviousPrimalDual},
                            {"cold", WarmStart::kCold}});
  co.feedback = c.choice<FeedbackScheme>("feedback", "solve_at_measurement",
                         {{"solve_at_measurement", FeedbackScheme::kSolveAtMeasurement},
                          {"advanced_step", FeedbackScheme::kAdvancedStep}});
  co.sensitivity_fallback = c.boolean("sensitivity_fallback", co.sensitivity_fallback);
  co.hold_after_plans = c.integer("hold_after_plans", co.hold_after_plans);
  co.hold_distance = c.number("hold_distance_m", co.hold_distance);
  co.hold_heading = c.number("hold_heading_deg", co.hold_heading / kDegree) * kDegree;
  co.hold_progress = c.number("hold_progress_m", co.hold_progress);
  co.berth_pull_time_constant = c.number("berth_pull_time_constant_s", co.berth_pull_time_constant);
  optional_object(c, "stall", [&](ObjectReader& st) {
    co.stall.enabled = st.boolean("enabled", co.stall.enabled);
    co.stall.time = st.number("time_s", co.stall.time);
    co.stall.distance = st.number("distance_m", co.stall.distance);
    co.stall.progress = st.number("progress_m", co.stall.progress);
    co.stall.plan_reach = st.number("plan_reach_m", co.stall.plan_reach);
    co.stall.berth_position = st.number("berth_position_m", co.stall.berth_position);
    co.stall.berth_heading = st.number("berth_heading_deg", co.stall.berth_heading / kDegree) * kDegree;
  });
  simulation.time_limit = c.number("time_limit_s", simulation.time_limit);
  simulation.max_substep = c.number("max_substep_s", simulation.max_substep);
  simulation.dwell_time = c.number("dwell_s", simulation.dwell_time);
  if (!(simulation.dwell_time >= 0.0) || !std::isfinite(simulation.dwell_time))
    throw_field_error("closed_loop.dwell_s", "must be finite and >= 0, got " + format_number(simulation.dwell_time));
  if (!(simulation.time_limit > 0.0))
    throw_field_error("closed_loop.time_limit_s", "must be > 0, got " + format_number(simulation.time_limit));
  if (!(simulation.max_substep > 0.0) || simulation.max_substep > 0.1)
    throw_field_error("closed_loop.max_substep_s", "must be in (0, 0.1], got " + format_number(simulation.max_substep));
  std::string error;
  if (!co.IsValid(&error)) throw std::invalid_argument(error);
}

// The plant's disturbances: current, wind, model errors, thrust lag, measurement noise.
void read_disturbances(ObjectReader& d, const VesselParameters& vessel, const VesselModel& model, double max_substep,
                       Disturbances& di) {
  d.optional_vector("current_m_s", 2, di.current);
  di.current_turn_rate = d.number("current_turn_rate_deg_s", 0.0) * kDegree;
  d.optional_vector("wind_force_n", 2, di.wind_force);
  di.mass_scale = d.number("mass_scale", di.mass_scale);
  di.damping_scale = d.number("damping_scale", di.damping_scale);
  di.thrust_time_constant = d.number("thrust_time_constant_s", di.thrust_time_constant);
  d.optional_vector("measurement_noise", model.state_size(), di.measurement_noise);
  const int seed = d.integer("seed", 1);
  if (seed < 0) throw_field_error("disturbances.seed", "must be >= 0, got " + std::to_string(seed));
  di.seed = static_cast<unsigned>(seed);
  PlantSimulator check(vessel, di, max_substep);  // validates the disturbances
}

// The state and disturbance estimator.
void read_estimator(ObjectReader& e, EstimatorOptions& eo) {
  eo.enabled = e.boolean("enabled", eo.enabled);
  eo.position_std = e.number("position_std_m", eo.position_std);
  eo.heading_std = e.number("heading_std_deg", eo.heading_std / kDegree) * kDegree;
  eo.speed_std = e.number("speed_std_m_s", eo.speed_std);
  eo.yaw_rate_std = e.number("yaw_rate_std_deg_s", eo.yaw_rate_std / kDegree) * kDegree;
  eo.angle_std = e.number("angle_std_deg", eo.angle_std / kDegree) * kDegree;
  eo.acceleration_std = e.number("acceleration_std", eo.acceleration_std);
  eo.yaw_acceleration_std = e.number("yaw_acceleration_std", eo.yaw_acceleration_std);
  eo.angle_rate_std = e.number("angle_rate_std", eo.angle_rate_std);
  eo.bias_force_std = e.number("bias_force_std_n", eo.bias_force_std);
  eo.bias_moment_std = e.number("bias_moment_std_nm", eo.bias_moment_std);
  eo.initial_bias_force_std = e.number("initial_bias_force_std_n", eo.initial_bias_force_std);
  eo.initial_bias_moment_std = e.number("initial_bias_moment_std_nm", eo.initial_bias_moment_std);
  eo.max_gap_s = e.number("max_gap_s", eo.max_gap_s);
  eo.model_uncertainty = e.number("model_uncertainty", eo.model_uncertainty);
  std::string error;
  if (!eo.IsValid(&error)) throw std::invalid_argument(error);
}

Scenario read_scenario(const json& document, const std::string& folder) {
  ObjectReader r(document, "");
  Scenario s;
  s.name = r.text("name", "scenario");
  s.description = r.text("description", "");
  r.mark_used("notes");
  if (r.has("vessel")) s.problem.vessel = read_vessel(r.at("vessel"));
  else r.mark_used("vessel");
  const VesselModel model(s.problem.vessel);  // validates the vessel before anything uses it

  if (r.has("land")) read_land(r.at("land"), s.problem.land);
  else r.mark_used("land");
  if (r.has("land_file")) read_land_file(r, folder, s.problem.land);
  else r.mark_used("land_file");
  r.mark_used("origin");
  RegionSource source = RegionSource::kGiven;
  optional_object(r, "regions", [&](ObjectReader& g) { source = read_regions(g, s); });
  if (r.has("region") || source == RegionSource::kGiven) {
    s.problem.region = r.points("region");
    ConvexRegion::from_vertices(s.problem.region, "region");
  } else {
    r.mark_used("region");
  }
  use_regions(s, source);

  {
    ObjectReader start(r.at("start"), "start");
    s.initial_state = read_start(start, s.problem.vessel, model);
    start.finish();
  }
  {
    ObjectReader dock(r.at("dock"), "dock");
    s.problem.dock_pose = read_pose(dock, "pose");
    dock.finish();
  }
  optional_object(r, "velocity_limit", [&](ObjectReader& v) { read_velocity_limit(v, s.problem); });
  optional_object(r, "weights", [&](ObjectReader& w) { read_weights(w, model, s.problem.weights); });
  resolved_weights(s.problem.weights, s.problem.vessel);

  optional_object(r, "transcription", [&](ObjectReader& t) { read_transcription(t, s.problem.transcription); });
  validate(s.problem.transcription);

  optional_object(r, "solver", [&](ObjectReader& o) { read_solver(o, s.solver); });

  optional_object(r, "closed_loop", [&](ObjectReader& c) { read_closed_loop(c, s.controller, s.simulation); });
  optional_object(r, "disturbances", [&](ObjectReader& d) {
    read_disturbances(d, s.problem.vessel, model, s.simulation.max_substep, s.simulation.disturbances);
  });
  if (r.has("faults")) read_faults(r.at("faults"), s.problem.vessel.thrusters, s.simulation.faults);
  else r.mark_used("faults");
  optional_object(r, "estimator", [&](ObjectReader& e) { read_estimator(e, s.controller.estimator); });
  r.finish();
  return s;
}

}  // namespace

Scenario parse_scenario(const std::string& json_text, const std::string& source) {
  json document;
  try {
    document = internal::parse_json(json_text, source);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(e.what());
  }
  try {
    const std::filesystem::path folder = std::filesystem::path(source).parent_path();
    return read_scenario(document, folder.string());
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(source + ": " + e.what());
  }
}

void use_regions(Scenario& scenario, RegionSource source) {
  if (source == RegionSource::kGiven && scenario.problem.region.empty())
    throw_field_error("region", "is needed with regions.source \"given\" (or give land and another source)");
  if (source != RegionSource::kGiven && scenario.problem.land.empty())
    throw_field_error("land", std::string("is needed with regions.source \"") +
                                  (source == RegionSource::kCorridor ? "corridor" : "sensed") + "\", got none");
  scenario.controller.regions.source = source;
}

Scenario load_scenario(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw ScenarioError(path + ": cannot be opened");
  std::stringstream text;
  text << file.rdbuf();
  return parse_scenario(text.str(), path);
}

}  // namespace dockmpc
