// Monte-Carlo docking campaigns (`dockmpc campaign`, docs/scenarios.md "Campaign specs").
//
// A spec names a base scenario and the ranges to draw from: the start pose (uniform over where
// the safety boundary fits in the region), start velocity, current, wind, model mismatch, thrust
// lag, measurement noise and a thruster fault. Run i is a pure function of (spec, i): every
// quantity has its own random stream seeded by (seed, i, quantity), so a run is the same in any
// shard, on any machine, and campaigns that differ in one range share the others' draws (calm
// and current campaigns with one seed start from the same poses). Each drawn run is a complete
// scenario file that `dockmpc dock` replays.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/command_line.hpp"
#include "dockmpc/closed_loop.hpp"
#include "dockmpc/scenario.hpp"

namespace dockmpc::cli {

struct Range {  // uniform over [low, high]; low == high is a fixed value
  double low = 0.0, high = 0.0;
};

struct CampaignSpec {
  std::string name;
  std::string source;          // the spec's path, for messages
  std::string base_path;       // the base scenario's path, resolved against the spec's folder
  nlohmann::json document;     // the spec as written
  nlohmann::json base;         // the base scenario as written
  Scenario base_scenario;      // ... and as read
  unsigned long long seed = 1;
  int runs = 100;
  // Start: position uniform over the region's bounding box (or x, y) where the safety boundary
  // fits with `clearance` to spare, heading and body velocities uniform. In the water
  // (start.position "water", for land-only harbours): uniform over the land's bounding box (or
  // x, y) where the safety boundary keeps `clearance` from all land.
  bool start_in_water = false;
  Range start_x, start_y;      // empty (low > high) means the region's (the land's) extent
  Range heading_deg{-180.0, 180.0};
  Range surge_m_s, sway_m_s, yaw_rate_deg_s;
  double clearance_m = 0.0;
  // A start must be one the vessel can keep S_b inside from: each S_b vertex starts farther from
  // each face (from the land, in the water) than `clearance` plus its speed towards it times
  // this, the time the start velocity is assumed to last (default: the slowest azimuth's half
  // turn, pi / max_rate, as its thrust may point the wrong way). 0: position alone.
  double stopping_time_s = 0.0;
  Range current_speed_m_s, current_direction_deg{0.0, 360.0};  // direction the water flows towards
  Range wind_force_n, wind_direction_deg{0.0, 360.0};
  Range mass_scale{1.0, 1.0}, damping_scale{1.0, 1.0};
  Range thrust_time_constant_s;
  bool measurement_noise = false;  // the estimator's sensor figures as the plant's noise
  double fault_probability = 0.0;  // one thruster fault per run with this probability
  Range fault_time_s{0.0, 100.0};
  std::vector<ThrusterStatus> fault_modes{ThrusterStatus::kLost};
  // The solve-time budget of every step in the drawn scenarios: generous, so that a result never
  // depends on the machine's load (the iteration limits bound each solve); steps slower than
  // the sample period are counted as budget misses instead.
  double max_solve_time_s = 30.0;
};

// Throws std::invalid_argument naming the file, the field and the value.
CampaignSpec load_campaign_spec(const std::string& path);
CampaignSpec parse_campaign_spec(const std::string& text, const std::string& source, const std::string& folder);

struct DrawnRun {
  int index = 0;
  nlohmann::json scenario;  // a complete scenario document
  nlohmann::json inputs;    // what was drawn, for the result line
};

// Run `index` of the campaign; throws std::invalid_argument when no start position fits.
DrawnRun draw_run(const CampaignSpec& spec, int index);

// The result line of one run.
nlohmann::json result_line(const DrawnRun& run, const std::string& scenario_file, const ClosedLoopSummary& summary,
                           double wall_time_s);

// `dockmpc campaign`: returns the exit code (0 when every run of this shard has a result).
int run_campaign(const CommandLine& line, const std::string& program);

}  // namespace dockmpc::cli
