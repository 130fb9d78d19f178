#include "cli/campaign.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <set>
#include <thread>

#include "cli/output_files.hpp"
#include "dockmpc/geometry.hpp"
#include "dockmpc/land.hpp"
#include "dockmpc/region.hpp"
#include "dockmpc/vessel.hpp"
#include "io/json_reader.hpp"
#include "regions/geometry.hpp"
#include "regions/region_planner.hpp"

extern char** environ;

namespace dockmpc::cli {
namespace {

using nlohmann::json;
using internal::ObjectReader;
namespace fs = std::filesystem;

constexpr double kDegree = std::numbers::pi / 180.0;

// A number, or [low, high] with low <= high, within [lowest, highest].
Range read_range(ObjectReader& reader, const std::string& key, Range fallback, double lowest, double highest) {
  reader.mark_used(key);
  if (!reader.has(key)) return fallback;
  const json& value = reader.at(key);
  Range range;
  if (value.is_number()) {
    range.low = range.high = reader.number(key);
  } else if (value.is_array() && value.size() == 2) {
    const Eigen::VectorXd bounds = reader.vector(key, 2);
    range = {bounds(0), bounds(1)};
    if (range.low > range.high)
      throw_field_error(reader.field(key), "must be [low, high] with low <= high, got " + internal::excerpt(value));
  } else {
    throw_field_error(reader.field(key), "must be a number or [low, high], got " + internal::excerpt(value));
  }
  if (range.low < lowest || range.high > highest)
    throw_field_error(reader.field(key), "must lie within [" + format_number(lowest) + ", " + format_number(highest) +
                                             "], got " + internal::excerpt(value));
  return range;
}

// One random stream per (seed, run, quantity): the same numbers whatever else is drawn.
enum class Quantity { kStartPosition = 1, kHeading, kVelocity, kCurrent, kWind, kMass, kDamping, kThrustLag, kNoise, kFault };

class Stream {
 public:
  Stream(unsigned long long seed, int run, Quantity quantity) {
    std::seed_seq sequence{static_cast<unsigned>(seed & 0xffffffffu), static_cast<unsigned>(seed >> 32),
                           static_cast<unsigned>(run), static_cast<unsigned>(quantity)};
    engine_.seed(sequence);
  }
  // The 53 high bits of the engine's output as a number in [0, 1): the same on every platform,
  // unlike std::uniform_real_distribution, whose algorithm the standard leaves open.
  double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(const Range& range) { return range.low + (range.high - range.low) * unit(); }
  std::uint64_t bits() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

const char* mode_name(ThrusterStatus mode) { return mode == ThrusterStatus::kStuck ? "stuck" : "lost"; }

std::string run_file_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "run-%06d.json", index);
  return name;
}

}  // namespace

CampaignSpec parse_campaign_spec(const std::string& text, const std::string& source, const std::string& folder) {
  CampaignSpec spec;
  spec.source = source;
  spec.document = internal::parse_json(text, source);
  try {
    ObjectReader r(spec.document, "");
    spec.name = r.text("name", fs::path(source).stem().string());
    r.mark_used("description");
    const std::string base = r.text("base", "");
    if (base.empty()) throw_field_error("base", "must name the base scenario file");
    spec.base_path = fs::path(base).is_absolute() ? base : (fs::path(folder) / base).lexically_normal().string();
    const int seed = r.integer("seed", 1);
    if (seed < 0) throw_field_error("seed", "must be >= 0, got " + std::to_string(seed));
    spec.seed = static_cast<unsigned long long>(seed);
    spec.runs = r.integer("runs", spec.runs);
    if (spec.runs < 1) throw_field_error("runs", "must be >= 1, got " + std::to_string(spec.runs));
    spec.max_solve_time_s = r.number("max_solve_time_s", spec.max_solve_time_s);
    if (!(spec.max_solve_time_s > 0.0))
      throw_field_error("max_solve_time_s", "must be > 0, got " + format_number(spec.max_solve_time_s));

    // The base scenario first: its region and vessel check the rest.
    try {
      spec.base = internal::parse_json(read_file(spec.base_path), spec.base_path);
    } catch (const std::runtime_error& e) {
      throw_field_error("base", e.what());
    }
    spec.base_scenario = parse_scenario(spec.base.dump(), spec.base_path);
    spec.clearance_m = spec.base_scenario.controller.spatial_backoff;
    for (const Thruster& t : spec.base_scenario.problem.vessel.thrusters)
      if (t.kind == ThrusterKind::kAzimuth && t.max_rate > 0.0)
        spec.stopping_time_s = std::max(spec.stopping_time_s, std::numbers::pi / t.max_rate);

    constexpr double kAny = 1e12;
    Range empty{1.0, 0.0};
    spec.start_x = spec.start_y = empty;
    if (r.has("start")) {
      ObjectReader s(r.at("start"), "start");
      const std::string position = s.text("position", "region");
      if (position != "region" && position != "water")
        throw_field_error("start.position", "must be \"region\" or \"water\", got \"" + position + "\"");
      spec.start_in_water = position == "water";
      if (spec.start_in_water && spec.base_scenario.problem.land.empty())
        throw_field_error("start.position", "\"water\" needs a base scenario with land, " + spec.base_path + " has none");
      // In the water the first region must hold S_b with the controller's back-off inside its clearance.
      if (spec.start_in_water) spec.clearance_m += spec.base_scenario.controller.regions.corridor.region.clearance;
      spec.start_x = read_range(s, "x", empty, -kAny, kAny);
      spec.start_y = read_range(s, "y", empty, -kAny, kAny);
      spec.heading_deg = read_range(s, "heading_deg", spec.heading_deg, -kAny, kAny);
      spec.surge_m_s = read_range(s, "surge_m_s", spec.surge_m_s, -10.0, 10.0);
      spec.sway_m_s = read_range(s, "sway_m_s", spec.sway_m_s, -10.0, 10.0);
      spec.yaw_rate_deg_s = read_range(s, "yaw_rate_deg_s", spec.yaw_rate_deg_s, -10.0, 10.0);
      spec.clearance_m = s.number("clearance_m", spec.clearance_m);
      if (!(spec.clearance_m >= 0.0)) throw_field_error("start.clearance_m", "must be >= 0, got " + format_number(spec.clearance_m));
      spec.stopping_time_s = s.number("stopping_time_s", spec.stopping_time_s);
      if (!(spec.stopping_time_s >= 0.0 && spec.stopping_time_s <= 3600.0))
        throw_field_error("start.stopping_time_s", "must lie within [0, 3600], got " + format_number(spec.stopping_time_s));
      s.finish();
    } else {
      r.mark_used("start");
    }
    if (r.has("current")) {
      ObjectReader c(r.at("current"), "current");
      spec.current_speed_m_s = read_range(c, "speed_m_s", spec.current_speed_m_s, 0.0, 5.0);
      spec.current_direction_deg = read_range(c, "direction_deg", spec.current_direction_deg, -kAny, kAny);
      c.finish();
    } else {
      r.mark_used("current");
    }
    if (r.has("wind")) {
      ObjectReader w(r.at("wind"), "wind");
      spec.wind_force_n = read_range(w, "force_n", spec.wind_force_n, 0.0, 1e7);
      spec.wind_direction_deg = read_range(w, "direction_deg", spec.wind_direction_deg, -kAny, kAny);
      w.finish();
    } else {
      r.mark_used("wind");
    }
    spec.mass_scale = read_range(r, "mass_scale", spec.mass_scale, 0.1, 10.0);
    spec.damping_scale = read_range(r, "damping_scale", spec.damping_scale, 0.1, 10.0);
    spec.thrust_time_constant_s = read_range(r, "thrust_time_constant_s", spec.thrust_time_constant_s, 0.0, 100.0);
    spec.measurement_noise = r.boolean("measurement_noise", spec.measurement_noise);
    if (r.has("faults")) {
      ObjectReader f(r.at("faults"), "faults");
      spec.fault_probability = f.number("probability", spec.fault_probability);
      if (!(spec.fault_probability >= 0.0 && spec.fault_probability <= 1.0))
        throw_field_error("faults.probability", "must lie within [0, 1], got " + format_number(spec.fault_probability));
      spec.fault_time_s = read_range(f, "at_s", spec.fault_time_s, 0.0, 1e6);
      if (f.has("modes")) {
        const json& modes = f.at("modes");
        if (!modes.is_array() || modes.empty())
          throw_field_error("faults.modes", "must be a non-empty array of \"lost\" and \"stuck\", got " + internal::excerpt(modes));
        spec.fault_modes.clear();
        for (std::size_t i = 0; i < modes.size(); ++i) {
          if (modes[i] == "lost") spec.fault_modes.push_back(ThrusterStatus::kLost);
          else if (modes[i] == "stuck") spec.fault_modes.push_back(ThrusterStatus::kStuck);
          else throw_field_error("faults.modes[" + std::to_string(i) + "]", "must be \"lost\" or \"stuck\", got " + internal::excerpt(modes[i]));
        }
      } else {
        f.mark_used("modes");
      }
      f.finish();
    } else {
      r.mark_used("faults");
    }
    r.finish();
  } catch (const ScenarioError&) {
    throw;  // names the base file already
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  return spec;
}

CampaignSpec load_campaign_spec(const std::string& path) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  return parse_campaign_spec(text, path, fs::path(path).parent_path().string());
}

DrawnRun draw_run(const CampaignSpec& spec, int index) {
  const Scenario& base = spec.base_scenario;
  const VesselModel model(base.problem.vessel);
  const std::vector<Eigen::Vector2d> drawn_in =
      spec.start_in_water ? internal::RegionPlanner::placeholder_region(base.problem) : base.problem.region;
  const ConvexRegion region = ConvexRegion::from_vertices(drawn_in, "region");

  Stream heading_stream(spec.seed, index, Quantity::kHeading);
  const double heading_deg = heading_stream.uniform(spec.heading_deg);
  const double heading = heading_deg * kDegree;
  Range x_range = spec.start_x, y_range = spec.start_y;
  if (x_range.low > x_range.high || y_range.low > y_range.high) {
    std::vector<Eigen::Vector2d> extent = region.vertices();
    if (spec.start_in_water) {
      extent.clear();
      for (const LandPolygon& piece : base.problem.land) extent.insert(extent.end(), piece.vertices.begin(), piece.vertices.end());
    }
    Eigen::Vector2d low = extent.front(), high = low;
    for (const Eigen::Vector2d& v : extent) {
      low = low.cwiseMin(v);
      high = high.cwiseMax(v);
    }
    if (x_range.low > x_range.high) x_range = {low.x(), high.x()};
    if (y_range.low > y_range.high) y_range = {low.y(), high.y()};
  }
  // Each stream is its own, so drawing the velocity first changes no value.
  Stream velocity_stream(spec.seed, index, Quantity::kVelocity);
  const double surge = velocity_stream.uniform(spec.surge_m_s), sway = velocity_stream.uniform(spec.sway_m_s);
  const double yaw_rate_deg = velocity_stream.uniform(spec.yaw_rate_deg_s);
  // How far each S_b vertex moves in the stopping time at the start velocity, in the world frame
  // (translation and the turn: a vertex at l moves at nu + r (-l_y, l_x) in the body frame).
  const double c = std::cos(heading), s = std::sin(heading), yaw_rate = yaw_rate_deg * kDegree;
  std::vector<Eigen::Vector2d> travel;
  for (const Eigen::Vector2d& l : model.safety_boundary()) {
    const Eigen::Vector2d body(surge - yaw_rate * l.y(), sway + yaw_rate * l.x());
    travel.push_back(spec.stopping_time_s * Eigen::Vector2d(c * body.x() - s * body.y(), s * body.x() + c * body.y()));
  }
  // Rejection: uniform over where the whole safety boundary fits with the clearance, and with
  // the distance the start velocity carries each vertex towards a face (any land, in the water).
  Stream position_stream(spec.seed, index, Quantity::kStartPosition);
  Eigen::Vector2d start;
  bool found = false;
  constexpr int kAttempts = 100000;
  for (int attempt = 0; attempt < kAttempts && !found; ++attempt) {
    start = {position_stream.uniform(x_range), position_stream.uniform(y_range)};
    if (spec.start_in_water) {
      // S_b swept along each vertex's travel: the hull of where the vertices start and end.
      std::vector<Eigen::Vector2d> swept = placed(model.safety_boundary(), {start.x(), start.y(), heading});
      for (std::size_t v = 0; v < travel.size(); ++v) swept.push_back(swept[v] + travel[v]);
      swept = internal::convex_hull(std::move(swept));
      found = !touches_land(base.problem.land, swept) && land_distance(base.problem.land, swept) >= spec.clearance_m;
      continue;
    }
    found = true;
    for (std::size_t v = 0; v < travel.size() && found; ++v) {
      const Eigen::Vector2d vertex = placed(model.safety_boundary()[v], {start.x(), start.y(), heading});
      for (int f = 0; f < region.face_count() && found; ++f) {
        const Eigen::Vector2d normal = region.normals().row(f).transpose();
        found = normal.dot(vertex) - region.offsets()(f) <= -spec.clearance_m - std::max(0.0, normal.dot(travel[v]));
      }
    }
  }
  if (!found)
    throw std::invalid_argument(spec.source + ": start: no position found for run " + std::to_string(index) +
                                " (heading " + format_number(heading_deg) + " deg) where the safety boundary fits in the " +
                                (spec.start_in_water ? "water" : "region") + " with " +
                                format_number(spec.clearance_m) + " m clearance and the start velocity's " +
                                format_number(spec.stopping_time_s) + " s travel to spare");

  Stream current_stream(spec.seed, index, Quantity::kCurrent);
  const double current_speed = current_stream.uniform(spec.current_speed_m_s);
  const double current_direction = current_stream.uniform(spec.current_direction_deg);
  Stream wind_stream(spec.seed, index, Quantity::kWind);
  const double wind_force = wind_stream.uniform(spec.wind_force_n), wind_direction = wind_stream.uniform(spec.wind_direction_deg);
  const double mass_scale = Stream(spec.seed, index, Quantity::kMass).uniform(spec.mass_scale);
  const double damping_scale = Stream(spec.seed, index, Quantity::kDamping).uniform(spec.damping_scale);
  const double thrust_lag = Stream(spec.seed, index, Quantity::kThrustLag).uniform(spec.thrust_time_constant_s);
  const int noise_seed = static_cast<int>(Stream(spec.seed, index, Quantity::kNoise).bits() >> 33);

  DrawnRun run;
  run.index = index;
  json& doc = run.scenario = spec.base;
  doc["name"] = base.name + "-run-" + std::to_string(index);
  // A drawn run lives in the campaign's folder: a chart named relative to the base scenario's
  // folder is named absolutely, so that the run replays from anywhere.
  if (doc.contains("land_file") && doc["land_file"].is_object() && doc["land_file"].contains("path") &&
      doc["land_file"]["path"].is_string()) {
    const std::filesystem::path chart = doc["land_file"]["path"].get<std::string>();
    if (chart.is_relative())
      doc["land_file"]["path"] =
          std::filesystem::absolute(std::filesystem::path(spec.base_path).parent_path() / chart).lexically_normal().string();
  }
  doc["start"]["pose"] = {{"x", start.x()}, {"y", start.y()}, {"heading_deg", heading_deg}};
  doc["start"]["velocity"] = {surge, sway, yaw_rate_deg * kDegree};
  if (!doc["disturbances"].is_object()) doc["disturbances"] = json::object();
  json& d = doc["disturbances"];
  d["current_m_s"] = {current_speed * std::cos(current_direction * kDegree), current_speed * std::sin(current_direction * kDegree)};
  d["wind_force_n"] = {wind_force * std::cos(wind_direction * kDegree), wind_force * std::sin(wind_direction * kDegree)};
  d["mass_scale"] = mass_scale;
  d["damping_scale"] = damping_scale;
  d["thrust_time_constant_s"] = thrust_lag;
  d["seed"] = noise_seed;
  if (spec.measurement_noise) {
    const EstimatorOptions& e = base.controller.estimator;
    json noise = {e.position_std, e.position_std, e.heading_std, e.speed_std, e.speed_std, e.yaw_rate_std};
    for (int a = 0; a < model.azimuth_count(); ++a) noise.push_back(e.angle_std);
    d["measurement_noise"] = noise;
  }
  json fault = nullptr;
  if (spec.fault_probability > 0.0) {
    Stream fault_stream(spec.seed, index, Quantity::kFault);
    const bool happens = fault_stream.unit() < spec.fault_probability;
    const int thruster = std::min(model.thruster_count() - 1, static_cast<int>(fault_stream.unit() * model.thruster_count()));
    const double time = fault_stream.uniform(spec.fault_time_s);
    ThrusterStatus mode = spec.fault_modes[std::min(spec.fault_modes.size() - 1,
                                                    static_cast<std::size_t>(fault_stream.unit() * spec.fault_modes.size()))];
    if (base.problem.vessel.thrusters[thruster].kind != ThrusterKind::kAzimuth) mode = ThrusterStatus::kLost;
    doc["faults"] = json::array();
    if (happens) {
      fault = {{"thruster", base.problem.vessel.thrusters[thruster].name}, {"at_s", time}, {"mode", mode_name(mode)}};
      doc["faults"].push_back(fault);
    }
  }
  json& loop = doc["closed_loop"];
  if (!loop.is_object()) loop = json::object();
  loop["max_solve_time_s"] = spec.max_solve_time_s;
  loop["cold_solve_time_s"] = std::max(spec.max_solve_time_s, base.controller.cold_solve_time);

  run.inputs = {{"x_m", start.x()},
                {"y_m", start.y()},
                {"heading_deg", heading_deg},
                {"surge_m_s", surge},
                {"sway_m_s", sway},
                {"yaw_rate_deg_s", yaw_rate_deg},
                {"current_speed_m_s", current_speed},
                {"current_direction_deg", current_direction},
                {"wind_force_n", wind_force},
                {"wind_direction_deg", wind_direction},
                {"mass_scale", mass_scale},
                {"damping_scale", damping_scale},
                {"thrust_time_constant_s", thrust_lag},
                {"measurement_noise", spec.measurement_noise},
                {"noise_seed", noise_seed},
                {"fault", fault}};
  return run;
}

json result_line(const DrawnRun& run, const std::string& scenario_file, const ClosedLoopSummary& s, double wall_time_s) {
  return {{"run", run.index},
          {"scenario", scenario_file},
          {"inputs", run.inputs},
          {"success", s.success},
          {"docked", s.docked},
          {"settled", s.settled},
          {"time_to_dock_s", s.docked ? json(s.time_to_dock_s) : json(nullptr)},
          {"final_position_error_m", s.final_position_error_m},
          {"final_heading_error_deg", s.final_heading_error_deg},
          {"final_speed_m_s", s.final_speed_m_s},
          {"boundary_clearance_m", s.min_boundary_distance_m},
          {"hull_clearance_m", s.min_hull_distance_m},
          {"closed_loop_cost", s.closed_loop_cost},
          {"solve_time_median_s", s.solve_time_median_s},
          {"solve_time_p95_s", s.solve_time_p95_s},
          {"solve_time_max_s", s.solve_time_max_s},
          {"budget_misses", s.budget_misses},
          {"iterations_max", s.iterations_max},
          {"warm_iterations_max", s.warm_iterations_max},
          {"own_solve_iterations_max", s.own_solve_iterations_max},
          {"own_solves_over_100", s.own_solves_over_100},
          {"warm_solve_time_max_s", s.warm_solve_time_max_s},
          {"fallbacks", s.fallbacks},
          {"safe_stops", s.safe_stops},
          {"held", s.held},
          {"route_astern", s.route_astern},
          {"faults", s.faults},
          {"stalls", s.stalls},
          {"corridor_replans", s.corridor_replans},
          {"left_region_recoveries", s.left_region_recoveries},
          {"rejected_plans", s.rejected_plans},
          {"failure_recoveries", s.failure_recoveries},
          {"corrected_iterates", s.corrected_iterates},
          {"max_plan_slack_m", s.max_plan_slack_m},
          {"reach_recoveries", s.reach_recoveries},
          {"steps_without_corridor", s.steps_without_corridor},
          {"time_to_berth_s", s.time_to_berth_s >= 0.0 ? json(s.time_to_berth_s) : json(nullptr)},
          {"steps", s.steps},
          {"wall_time_s", wall_time_s},
          {"error", nullptr}};
}

namespace {

std::string shard_file(const std::string& out, int index, int count) {
  return out + "/results/shard-" + std::to_string(index) + "-of-" + std::to_string(count) + ".jsonl";
}

// The runs already in a shard's file; a line cut short by an interrupted run is dropped (the
// file is rewritten without it).
std::set<int> completed_runs(const std::string& path) {
  std::set<int> done;
  std::ifstream in(path);
  if (!in) return done;
  std::string kept, line;
  bool dropped = false;
  while (std::getline(in, line)) {
    try {
      const json result = json::parse(line);
      done.insert(result.at("run").get<int>());
      kept += line + "\n";
    } catch (const json::exception&) {
      dropped = true;
    }
  }
  in.close();
  if (dropped) write_atomically(path, kept);
  return done;
}

int count_lines(const std::string& path) {
  std::ifstream in(path);
  int lines = 0;
  for (std::string line; std::getline(in, line);) lines += !line.empty();
  return lines;
}

std::string duration_text(double seconds) {
  char text[32];
  if (seconds < 90) std::snprintf(text, sizeof text, "%.0f s", seconds);
  else if (seconds < 5400) std::snprintf(text, sizeof text, "%.0f min", seconds / 60);
  else std::snprintf(text, sizeof text, "%.1f h", seconds / 3600);
  return text;
}

// The campaign's identity in its folder: shards of one campaign agree on it, and a folder
// holding another campaign is refused instead of mixed.
void record_campaign(const CampaignSpec& spec, const std::string& out, int runs) {
  const json identity = {{"name", spec.name}, {"spec", spec.document}, {"base", spec.base}, {"runs", runs}};
  const std::string path = out + "/campaign.json";
  if (fs::exists(path)) {
    json existing;
    try {
      existing = json::parse(read_file(path));
    } catch (const json::exception&) {
      throw std::runtime_error(path + ": not a campaign record (use a new --out folder)");
    }
    if (existing != identity)
      throw std::runtime_error("--out " + out + ": holds a campaign of another spec, base or run count (" + path +
                               "); use a new folder");
    return;
  }
  write_atomically(path, identity.dump(1) + "\n");
}

int run_children(const CommandLine& line, const std::string& program, int runs) {
  const int count = line.shard_count * line.jobs;
  std::vector<pid_t> children;
  std::vector<std::string> files;
  for (int job = 0; job < line.jobs; ++job) {
    const int shard = line.shard_index + line.shard_count * job;
    files.push_back(shard_file(line.out, shard, count));
    std::vector<std::string> arguments = {program, "campaign", line.input, "--out", line.out, "--runs", std::to_string(runs),
                                          "--shard", std::to_string(shard) + "/" + std::to_string(count), "--quiet"};
    std::vector<char*> argv;
    for (std::string& a : arguments) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawn(&pid, program.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
      throw std::runtime_error("cannot start " + program + " for --jobs");
    children.push_back(pid);
  }
  int expected = 0;
  for (int i = line.shard_index; i < runs; i += line.shard_count) ++expected;
  const auto started = std::chrono::steady_clock::now();
  int at_start = -1, reported = -1, worst = 0;
  std::size_t running = children.size();
  while (running > 0) {
    for (pid_t& pid : children) {
      int status = 0;
      if (pid > 0 && waitpid(pid, &status, WNOHANG) == pid) {
        pid = 0;
        --running;
        worst = std::max(worst, WIFEXITED(status) ? WEXITSTATUS(status) : 2);
      }
    }
    int done = 0;
    for (const std::string& file : files) done += count_lines(file);
    if (at_start < 0) at_start = done;
    if (!line.quiet && done != reported) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      const int fresh = done - at_start;
      std::fprintf(stderr, "campaign %s: %d of %d runs done (%d jobs)", line.input.c_str(), done, expected, line.jobs);
      if (fresh > 0 && done < expected)
        std::fprintf(stderr, ", about %s left", duration_text(elapsed / fresh * (expected - done)).c_str());
      std::fprintf(stderr, "\n");
      reported = done;
    }
    if (running > 0) std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  return worst;
}

}  // namespace

int run_campaign(const CommandLine& line, const std::string& program) {
  const CampaignSpec spec = load_campaign_spec(line.input);
  const int runs = line.runs > 0 ? line.runs : spec.runs;
  prepare_output_folder(line.out, "--out");
  prepare_output_folder(line.out + "/runs", "--out");
  prepare_output_folder(line.out + "/results", "--out");
  record_campaign(spec, line.out, runs);
  if (line.jobs > 1) return run_children(line, program, runs);

  const std::string results_path = shard_file(line.out, line.shard_index, line.shard_count);
  const std::set<int> done = completed_runs(results_path);
  std::vector<int> pending;
  for (int i = line.shard_index; i < runs; i += line.shard_count)
    if (!done.count(i)) pending.push_back(i);
  std::FILE* results = std::fopen(results_path.c_str(), "a");
  if (!results) throw std::runtime_error(results_path + ": cannot be written");
  const auto started = std::chrono::steady_clock::now();
  int finished = 0;
  for (int index : pending) {
    const auto run_started = std::chrono::steady_clock::now();
    const std::string scenario_file = "runs/" + run_file_name(index);
    json result;
    DrawnRun drawn;
    drawn.index = index;
    try {
      drawn = draw_run(spec, index);
      const std::string text = drawn.scenario.dump(1) + "\n";
      write_atomically(line.out + "/" + scenario_file, text);
      const Scenario scenario = parse_scenario(text, line.out + "/" + scenario_file);
      const ClosedLoopRun run = run_closed_loop(scenario.problem, scenario.solver, scenario.controller,
                                                scenario.simulation, scenario.initial_state);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_started).count();
      result = result_line(drawn, scenario_file, run.summary, wall);
    } catch (const std::exception& e) {
      result = {{"run", index}, {"scenario", scenario_file}, {"inputs", drawn.inputs}, {"success", false}, {"error", e.what()}};
    }
    const std::string text = result.dump() + "\n";
    if (std::fputs(text.c_str(), results) < 0 || std::fflush(results) != 0) {
      std::fclose(results);
      throw std::runtime_error(results_path + ": writing failed");
    }
    ++finished;
    if (!line.quiet) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      const int left = static_cast<int>(pending.size()) - finished;
      std::fprintf(stderr, "campaign %s: run %d %s (%zu of %zu of this shard done%s%s)\n", spec.name.c_str(), index,
                   !result["error"].is_null() ? "failed to run"
                   : result["success"].get<bool>() ? "docked"
                                                   : "did not dock",
                   done.size() + finished, done.size() + pending.size(), left > 0 ? ", about " : "",
                   left > 0 ? (duration_text(elapsed / finished * left) + " left").c_str() : "");
    }
  }
  std::fclose(results);
  return 0;
}

}  // namespace dockmpc::cli
