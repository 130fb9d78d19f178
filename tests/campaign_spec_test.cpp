// Campaign specs and draws (src/cli/campaign.*) and the report's interval: a run is a pure
// function of (spec, index); starts keep the safety boundary inside the region; campaigns that
// differ in one range share the other draws; bad specs name the file and the field.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "cli/campaign.hpp"
#include "dockmpc/region.hpp"
#include "polygon_check.hpp"
#include "statistics.hpp"

namespace dockmpc::cli {
namespace {

const std::string kData = DOCKMPC_SOURCE_DIR "/data";

double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}

CampaignSpec spec_from(const std::string& text) { return parse_campaign_spec(text, "spec.json", kData); }

TEST(Campaign, ARunIsAPureFunctionOfTheSpecAndItsIndex) {
  const CampaignSpec spec = load_campaign_spec(kData + "/campaigns/reference_current.json");
  const DrawnRun a = draw_run(spec, 17), b = draw_run(spec, 17), c = draw_run(spec, 18);
  EXPECT_EQ(a.scenario, b.scenario);
  EXPECT_EQ(a.inputs, b.inputs);
  EXPECT_NE(a.inputs, c.inputs);
  // The drawn scenario is complete: it reads back with what was drawn.
  const Scenario s = parse_scenario(a.scenario.dump(), "run-17.json");
  EXPECT_DOUBLE_EQ(s.initial_state(0), a.inputs["x_m"].get<double>());
  EXPECT_DOUBLE_EQ(s.simulation.disturbances.mass_scale, a.inputs["mass_scale"].get<double>());
  EXPECT_EQ(s.simulation.disturbances.measurement_noise.size(), s.initial_state.size());
  EXPECT_DOUBLE_EQ(s.controller.max_solve_time, spec.max_solve_time_s);
  // A fixed engine and fixed arithmetic: the same numbers on every platform. These are run 17's,
  // recorded when the drawing was written; a change that alters the draws (and so every
  // campaign's runs) shows here.
  EXPECT_NEAR(a.inputs["x_m"].get<double>(), 320.89437216154766, 1e-9);
  EXPECT_NEAR(a.inputs["current_direction_deg"].get<double>(), 283.83271507852146, 1e-9);
  EXPECT_GE(a.inputs["current_speed_m_s"].get<double>(), 0.0);
  EXPECT_LE(a.inputs["current_speed_m_s"].get<double>(), 0.3);
}

// Every scenario and campaign the repository ships is read as a user would run it (a campaign's
// base among the scenarios, its run 0 drawn into a complete scenario that reads again), and
// their names, which the campaign records carry, are distinct.
TEST(Campaign, EveryShippedScenarioAndSpecReadsAndDraws) {
  namespace fs = std::filesystem;
  std::set<std::string> scenario_names, scenario_files, campaign_names;
  for (const fs::directory_entry& entry : fs::directory_iterator(kData)) {
    if (entry.path().extension() != ".json") continue;
    const Scenario scenario = load_scenario(entry.path().string());
    EXPECT_TRUE(scenario_names.insert(scenario.name).second) << entry.path() << ": the name " << scenario.name;
    scenario_files.insert(fs::canonical(entry.path()).string());
  }
  int campaigns = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(kData + "/campaigns")) {
    if (entry.path().extension() != ".json") continue;
    const CampaignSpec spec = load_campaign_spec(entry.path().string());
    EXPECT_TRUE(campaign_names.insert(spec.name).second) << entry.path() << ": the name " << spec.name;
    EXPECT_EQ(scenario_files.count(fs::canonical(spec.base_path).string()), 1u) << entry.path() << ": base " << spec.base_path;
    const DrawnRun run = draw_run(spec, 0);
    EXPECT_NO_THROW(parse_scenario(run.scenario.dump(), entry.path().string() + " run 0")) << entry.path();
    ++campaigns;
  }
  EXPECT_GE(scenario_names.size(), 14u);  // data/*.json: 14 in session 30
  EXPECT_GE(campaigns, 29);               // data/campaigns/*.json: 29 in session 35
}

TEST(Campaign, StartsKeepTheSafetyBoundaryInsideTheRegionAndSpreadOverIt) {
  for (const char* name : {"reference_calm", "trondheim_calm", "lundevagen_calm"}) {
    const CampaignSpec spec = load_campaign_spec(kData + "/campaigns/" + name + ".json");
    const ConvexRegion region = ConvexRegion::from_vertices(spec.base_scenario.problem.region);
    const VesselModel model(spec.base_scenario.problem.vessel);
    double lowest_heading = 1e9, highest_heading = -1e9;
    for (int i = 0; i < 100; ++i) {
      const DrawnRun run = draw_run(spec, i);
      const double x = run.inputs["x_m"], y = run.inputs["y_m"], heading = run.inputs["heading_deg"];
      const double c = std::cos(heading * M_PI / 180), s = std::sin(heading * M_PI / 180);
      // Each vertex also keeps the distance its start velocity carries it towards each face in
      // the stopping time (body velocity nu + r (-l_y, l_x), turned into the world frame).
      const double surge = run.inputs["surge_m_s"], sway = run.inputs["sway_m_s"];
      const double yaw_rate = run.inputs["yaw_rate_deg_s"].get<double>() * M_PI / 180;
      for (const Eigen::Vector2d& v : model.safety_boundary()) {
        const Eigen::Vector2d vertex(x + c * v.x() - s * v.y(), y + s * v.x() + c * v.y());
        EXPECT_LE(region.margin(vertex), -spec.clearance_m) << name << " run " << i;
        const double bu = surge - yaw_rate * v.y(), bv = sway + yaw_rate * v.x();
        const Eigen::Vector2d travel = spec.stopping_time_s * Eigen::Vector2d(c * bu - s * bv, s * bu + c * bv);
        for (int f = 0; f < region.face_count(); ++f) {
          const Eigen::Vector2d normal = region.normals().row(f).transpose();
          EXPECT_LE(normal.dot(vertex) - region.offsets()(f), -spec.clearance_m - std::max(0.0, normal.dot(travel)) + 1e-9)
              << name << " run " << i << " face " << f;
        }
      }
      lowest_heading = std::min(lowest_heading, heading);
      highest_heading = std::max(highest_heading, heading);
      EXPECT_EQ(run.inputs["current_speed_m_s"].get<double>(), 0.0);
    }
    EXPECT_LT(lowest_heading, -150.0) << name;  // any heading
    EXPECT_GT(highest_heading, 150.0) << name;
  }
}

// Starts in the water: never on or near land. Each drawn start's S_b is judged against the land
// by the independent polygon check (no overlap) and by its vertices' and the land's distances
// (at least the spec's clearance, along each vertex's path at the start velocity over the
// stopping time too); the starts spread over the harbour: in the breakwater's
// basin (inside, south of its north arm and east of its west arm) and outside it alike.
TEST(Campaign, WaterStartsNeverOnOrNearLand) {
  for (const char* name : {"breakwater_water", "channel_water", "marina_water", "basin_water"}) {
    const CampaignSpec spec = load_campaign_spec(kData + "/campaigns/" + name + ".json");
    ASSERT_TRUE(spec.start_in_water) << name;
    const Scenario& base = spec.base_scenario;
    const VesselModel model(base.problem.vessel);
    int inside_basin = 0, outside = 0;
    for (int i = 0; i < 60; ++i) {
      const DrawnRun run = draw_run(spec, i);
      const Eigen::Vector3d pose(run.inputs["x_m"], run.inputs["y_m"], run.inputs["heading_deg"].get<double>() * M_PI / 180);
      std::vector<Eigen::Vector2d> boundary, path;
      // And every vertex's straight path at the start velocity over the stopping time, sampled.
      const double yaw_rate = run.inputs["yaw_rate_deg_s"].get<double>() * M_PI / 180;
      for (const Eigen::Vector2d& v : model.safety_boundary()) {
        boundary.push_back(pose.head<2>() + Eigen::Rotation2Dd(pose(2)) * v);
        const Eigen::Vector2d body(run.inputs["surge_m_s"].get<double>() - yaw_rate * v.y(),
                                   run.inputs["sway_m_s"].get<double>() + yaw_rate * v.x());
        for (int k = 1; k <= 10; ++k)
          path.push_back(boundary.back() + 0.1 * k * spec.stopping_time_s * (Eigen::Rotation2Dd(pose(2)) * body));
      }
      const double clearance = spec.clearance_m;
      for (const LandPolygon& land : base.problem.land) {
        for (const Eigen::Vector2d& p : path) {
          const std::vector<Eigen::Vector2d> dot = {p, p + Eigen::Vector2d(1e-3, 0), p + Eigen::Vector2d(0, 1e-3)};
          EXPECT_FALSE(testing::polygons_overlap(land.vertices, dot)) << name << " run " << i;
          for (std::size_t k = 0; k < land.vertices.size(); ++k)
            EXPECT_GE(distance_to_segment(p, land.vertices[k], land.vertices[(k + 1) % land.vertices.size()]),
                      clearance - 1e-9) << name << " run " << i;
        }
        ASSERT_FALSE(testing::polygons_overlap(land.vertices, boundary)) << name << " run " << i << " on " << land.name;
        for (const Eigen::Vector2d& p : boundary)
          for (std::size_t k = 0; k < land.vertices.size(); ++k)
            EXPECT_GE(distance_to_segment(p, land.vertices[k], land.vertices[(k + 1) % land.vertices.size()]),
                      clearance - 1e-9) << name << " run " << i;
        for (const Eigen::Vector2d& q : land.vertices)
          for (std::size_t k = 0; k < boundary.size(); ++k)
            EXPECT_GE(distance_to_segment(q, boundary[k], boundary[(k + 1) % boundary.size()]), clearance - 1e-9)
                << name << " run " << i;
      }
      if (std::string(name) == "breakwater_water") (pose(0) < 305 && pose(1) > 15 && pose(1) < 380 ? inside_basin : outside)++;
    }
    if (std::string(name) == "breakwater_water") {
      EXPECT_GT(inside_basin, 0);
      EXPECT_GT(outside, 0);
    }
  }
}

TEST(Campaign, CampaignsWithOneSeedShareTheirStarts) {
  const CampaignSpec calm = load_campaign_spec(kData + "/campaigns/reference_calm.json");
  const CampaignSpec current = load_campaign_spec(kData + "/campaigns/reference_current.json");
  for (int i = 0; i < 20; ++i) {
    const DrawnRun a = draw_run(calm, i), b = draw_run(current, i);
    for (const char* key : {"x_m", "y_m", "heading_deg", "surge_m_s", "sway_m_s", "yaw_rate_deg_s"})
      EXPECT_EQ(a.inputs[key], b.inputs[key]) << key << " run " << i;
    EXPECT_GT(b.inputs["current_speed_m_s"].get<double>() + (i == 0 ? 1e-9 : 0.0), 0.0);
  }
}

TEST(Campaign, FaultsAreDrawnWithTheirProbabilityAndNameAThruster) {
  const CampaignSpec spec = spec_from(R"({"base": "reference.json", "runs": 400,
      "faults": {"probability": 0.25, "at_s": [10, 60], "modes": ["lost", "stuck"]}})");
  int faults = 0, stuck = 0;
  for (int i = 0; i < 400; ++i) {
    const DrawnRun run = draw_run(spec, i);
    if (run.inputs["fault"].is_null()) continue;
    ++faults;
    const Scenario s = parse_scenario(run.scenario.dump(), "run.json");
    ASSERT_EQ(s.simulation.faults.size(), 1u);
    EXPECT_GE(s.simulation.faults[0].time, 10.0);
    EXPECT_LE(s.simulation.faults[0].time, 60.0);
    if (s.simulation.faults[0].mode == ThrusterStatus::kStuck) {
      ++stuck;
      EXPECT_EQ(s.problem.vessel.thrusters[s.simulation.faults[0].thruster].kind, ThrusterKind::kAzimuth);
    }
  }
  EXPECT_GT(faults, 70);  // 100 expected; 4 standard deviations below
  EXPECT_LT(faults, 130);
  EXPECT_GT(stuck, 0);
}

TEST(Campaign, BadSpecsNameTheFileTheFieldAndTheValue) {
  auto expect_error = [](const std::string& text, const std::string& needle) {
    try {
      spec_from(text);
      ADD_FAILURE() << "accepted " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error(R"({"runs": 3})", "spec.json: base: must name the base scenario file");
  expect_error(R"({"base": "missing.json"})", "spec.json: base: " + kData + "/missing.json: cannot be opened");
  expect_error(R"({"base": "reference.json", "mass_scale": [1.2, 0.8]})", "spec.json: mass_scale: must be [low, high]");
  expect_error(R"({"base": "reference.json", "mass_scale": [0, 1]})", "spec.json: mass_scale: must lie within [0.1, 10]");
  expect_error(R"({"base": "reference.json", "current": {"speed": 1}})", "spec.json: current.speed: is not a known field");
  expect_error(R"({"base": "reference.json", "faults": {"probability": 2}})", "spec.json: faults.probability: must lie within [0, 1], got 2");
  expect_error(R"({"base": "reference.json", "faults": {"modes": ["broken"]}})", "spec.json: faults.modes[0]: must be \"lost\" or \"stuck\", got \"broken\"");
  expect_error(R"({"base": "reference.json", "runs": 0})", "spec.json: runs: must be >= 1, got 0");
  expect_error(R"({"base": "reference.json", "start": {"stopping_time_s": -1}})",
               "spec.json: start.stopping_time_s: must lie within [0, 3600], got -1");
  expect_error(R"({"base": "reference.json", "start": {"x": "near"}})", "spec.json: start.x: must be a number or [low, high], got \"near\"");
  expect_error(R"({"base": "reference.json", "seed": 1e999})", "spec.json: seed: number overflow");
  expect_error(R"({"base": "reference.json", "start": {"position": "water"}})",
               "spec.json: start.position: \"water\" needs a base scenario with land");
  expect_error(R"({"base": "reference.json", "start": {"position": "sea"}})",
               "spec.json: start.position: must be \"region\" or \"water\", got \"sea\"");
  // No start fits: the run says so, naming the spec.
  const CampaignSpec tight = spec_from(R"({"base": "reference.json", "start": {"clearance_m": 500}})");
  try {
    draw_run(tight, 0);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("spec.json: start: no position found for run 0"), std::string::npos) << e.what();
  }
}

// Reference calm run 955 (session 17's thousand) started with S_b's bow 0.25 m from a face,
// heading for it at 0.49 m/s with the azimuths pushing ahead: no plan kept S_b inside (4.3 mm
// out). The stopping time (Northern Clipper's azimuths turn half round in 15 s) moves such a
// start off the face; without it (0) the start is session 17's.
TEST(Campaign, AStartHeadingForAFaceKeepsTheDistanceItsVelocityCarriesItInTheStoppingTime) {
  const CampaignSpec spec = load_campaign_spec(kData + "/campaigns/reference_calm.json");
  EXPECT_NEAR(spec.stopping_time_s, 15.0, 1e-9);
  CampaignSpec position_only = spec;
  position_only.stopping_time_s = 0.0;
  const DrawnRun old_start = draw_run(position_only, 955), new_start = draw_run(spec, 955);
  EXPECT_NEAR(old_start.inputs["x_m"].get<double>(), 26.7844776585423, 1e-9);
  EXPECT_NEAR(old_start.inputs["y_m"].get<double>(), -208.89793272851426, 1e-9);
  EXPECT_EQ(old_start.inputs["heading_deg"], new_start.inputs["heading_deg"]);  // each quantity its own stream
  EXPECT_EQ(old_start.inputs["surge_m_s"], new_start.inputs["surge_m_s"]);
  EXPECT_NE(old_start.inputs["x_m"], new_start.inputs["x_m"]);
  // A start whose velocity is not towards any face within the stopping distance is unchanged.
  const DrawnRun kept = draw_run(spec, 17), kept_before = draw_run(position_only, 17);
  EXPECT_EQ(kept.inputs["x_m"], kept_before.inputs["x_m"]);
}

TEST(Campaign, WilsonIntervalMatchesItsFormula) {
  // Reference values computed by hand from the formula (z = 1.96).
  const internal::Interval none = internal::wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(none.low, 0.0);
  EXPECT_NEAR(none.high, 0.2775, 1e-4);
  const internal::Interval most = internal::wilson_interval(95, 100);
  EXPECT_NEAR(most.low, 0.8883, 1e-4);
  EXPECT_NEAR(most.high, 0.9785, 1e-4);
  const internal::Interval all = internal::wilson_interval(200, 200);
  EXPECT_NEAR(all.low, 0.9812, 1e-4);
  EXPECT_DOUBLE_EQ(all.high, 1.0);
}

}  // namespace
}  // namespace dockmpc::cli
