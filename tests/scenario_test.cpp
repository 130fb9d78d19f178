#include "dockmpc/scenario.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "dockmpc/controller.hpp"
#include <numbers>
#include <sstream>

namespace dockmpc {
namespace {

std::string reference_text() {
  std::ifstream file(DOCKMPC_SOURCE_DIR "/data/reference.json");
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

TEST(Scenario, ReferenceFileHoldsTheNumbersOfProblemSection7) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/data/reference.json");
  EXPECT_EQ(s.name, "reference");
  ASSERT_EQ(s.initial_state.size(), 8);
  EXPECT_EQ(s.initial_state(0), 350.0);
  EXPECT_EQ(s.initial_state(1), -150.0);
  EXPECT_EQ(s.initial_state.tail(6).norm(), 0.0);
  EXPECT_NEAR(s.problem.dock_pose(2), std::numbers::pi / 2, 1e-15);
  EXPECT_EQ(s.problem.transcription.horizon, 300.0);
  EXPECT_EQ(s.problem.transcription.intervals, 30);
  EXPECT_EQ(s.problem.transcription.degree, 3);
  EXPECT_EQ(s.problem.weights.pose, Eigen::Vector3d(1, 1, 1000));
  EXPECT_EQ(s.problem.weights.velocity, Eigen::Vector3d(100, 100, 1e5));
  EXPECT_EQ(s.problem.weights.singularity_weight, 100.0);
  EXPECT_EQ(s.problem.weights.singularity_epsilon, 1.0);
  const CostWeights w = resolved_weights(s.problem.weights, s.problem.vessel);
  const double f1 = 6000e3 * 9.8 / 30.0, f3 = 6000e3 * 9.8 / 60.0;
  EXPECT_NEAR(w.force(0), 10.0 / (f1 * f1), 1e-25);
  EXPECT_NEAR(w.force(2), 10.0 / (f3 * f3), 1e-25);
  ASSERT_EQ(s.problem.vessel.hull.size(), 5u);
  EXPECT_EQ(s.problem.vessel.hull[3], Eigen::Vector2d(38.1, 0.0));
  EXPECT_EQ(s.problem.vessel.safety_scale, 1.1);
  ASSERT_EQ(s.problem.region.size(), 5u);
  EXPECT_EQ(s.problem.region[2], Eigen::Vector2d(450, 50));
}

// Changes one field of the reference file and expects an error naming file, field and value.
void expect_error(const std::function<void(nlohmann::json&)>& change, const std::string& field,
                  const std::string& value) {
  nlohmann::json document = nlohmann::json::parse(reference_text());
  change(document);
  try {
    parse_scenario(document.dump(), "bad.json");
    ADD_FAILURE() << "accepted a bad file (" << field << ")";
  } catch (const ScenarioError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("bad.json: ", 0), 0u) << message;
    EXPECT_NE(message.find(field), std::string::npos) << message;
    EXPECT_NE(message.find(value), std::string::npos) << message;
  }
}

// The solver backend and its options, and the warm start, as a scenario selects them; the
// defaults are the Riccati backend and the fixed-grid warm start.
TEST(Scenario, SelectsTheBackendAndItsOptions) {
  const Scenario defaults = parse_scenario(reference_text(), "reference.json");
  EXPECT_EQ(defaults.solver.backend, SolverBackend::kRiccati);
  EXPECT_EQ(defaults.controller.warm_start, WarmStart::kFixedGrid);
  nlohmann::json document = nlohmann::json::parse(reference_text());
  document["solver"] = {{"backend", "ipopt"},
                        {"riccati",
                         {{"barrier_init", 1e-3}, {"adaptive_barrier", false}, {"barrier_oracle", "probing"},
                          {"hand_over_to_ipopt", false}}}};
  document["closed_loop"] = {{"warm_start", "primal_dual"}};
  const Scenario s = parse_scenario(document.dump(), "chosen.json");
  EXPECT_EQ(s.solver.backend, SolverBackend::kIpopt);
  EXPECT_DOUBLE_EQ(s.solver.riccati.barrier_init, 1e-3);
  EXPECT_FALSE(s.solver.riccati.adaptive_barrier);
  EXPECT_FALSE(s.solver.riccati.hand_over_to_ipopt);
  EXPECT_TRUE(s.solver.riccati.probing_oracle);
  EXPECT_FALSE(defaults.solver.riccati.probing_oracle);
  EXPECT_EQ(s.controller.warm_start, WarmStart::kShiftedPrimalDual);
}

// Issue 9's fields: the dwell, the berth pull, the estimator and thruster faults.
TEST(Scenario, ReadsDwellBerthPullEstimatorAndFaults) {
  const Scenario defaults = parse_scenario(reference_text(), "reference.json");
  EXPECT_DOUBLE_EQ(defaults.simulation.dwell_time, 10.0);
  EXPECT_DOUBLE_EQ(defaults.problem.weights.berth_weight, 0.0);
  EXPECT_TRUE(defaults.controller.estimator.enabled);
  EXPECT_TRUE(defaults.simulation.faults.empty());
  nlohmann::json document = nlohmann::json::parse(reference_text());
  document["closed_loop"] = {{"dwell_s", 30}};
  document["weights"]["berth_weight"] = 400;
  document["weights"]["berth_radius_m"] = 2;
  document["estimator"] = {{"enabled", false}, {"heading_std_deg", 0.5}};
  document["faults"] = {{{"thruster", "tunnel_3"}, {"at_s", 40}, {"mode", "lost"}},
                        {{"thruster", "azimuth_2"}, {"at_s", 12.5}, {"mode", "stuck"}}};
  const Scenario s = parse_scenario(document.dump(), "issue9.json");
  EXPECT_DOUBLE_EQ(s.simulation.dwell_time, 30.0);
  EXPECT_DOUBLE_EQ(s.problem.weights.berth_weight, 400.0);
  EXPECT_DOUBLE_EQ(s.problem.weights.berth_radius, 2.0);
  EXPECT_FALSE(s.controller.estimator.enabled);
  EXPECT_NEAR(s.controller.estimator.heading_std, 0.5 * std::numbers::pi / 180, 1e-15);
  ASSERT_EQ(s.simulation.faults.size(), 2u);
  EXPECT_EQ(s.simulation.faults[0].thruster, 2);
  EXPECT_EQ(s.simulation.faults[0].mode, ThrusterStatus::kLost);
  EXPECT_DOUBLE_EQ(s.simulation.faults[1].time, 12.5);
  EXPECT_EQ(s.simulation.faults[1].thruster, 1);
  EXPECT_EQ(s.simulation.faults[1].mode, ThrusterStatus::kStuck);
}

TEST(Scenario, BadFieldsAreNamedWithTheirValue) {
  expect_error([](auto& d) { d["closed_loop"] = {{"dwell_s", -1}}; }, "closed_loop.dwell_s", "-1");
  expect_error([](auto& d) { d["weights"]["berth_radius_m"] = 0; }, "weights.berth_radius_m", "0");
  expect_error([](auto& d) { d["estimator"] = {{"position_std_m", 0}}; }, "estimator.position_std_m", "0");
  expect_error([](auto& d) { d["faults"] = {{{"thruster", "bow"}, {"at_s", 1}}}; }, "faults[0].thruster", "\"bow\"");
  expect_error([](auto& d) { d["faults"] = {{{"thruster", "tunnel_3"}, {"at_s", 1}, {"mode", "stuck"}}}; },
               "faults[0].mode", "tunnel_3");
  expect_error([](auto& d) { d["faults"] = {{{"thruster", "tunnel_3"}, {"at_s", -5}}}; }, "faults[0].at_s", "-5");
  expect_error([](auto& d) { d["faults"] = {{{"thruster", "tunnel_3"}, {"at_s", 1}, {"mode", "broken"}}}; },
               "faults[0].mode", "broken");
  expect_error([](auto& d) { d["transcription"]["intervals"] = 0; }, "transcription.intervals", "0");
  expect_error([](auto& d) { d["transcription"]["degree"] = 12; }, "transcription.degree", "12");
  expect_error([](auto& d) { d["transcription"]["horizon_s"] = "long"; }, "transcription.horizon_s", "\"long\"");
  expect_error([](auto& d) { d["weights"]["pose"] = {1, 1}; }, "weights.pose", "[1,1]");
  expect_error([](auto& d) { d["weights"]["singularity_epsilon"] = -1; }, "weights.singularity_epsilon", "-1");
  expect_error([](auto& d) { d["start"]["pose"].erase("x"); }, "start.pose.x", "missing");
  expect_error([](auto& d) { d["start"]["azimuth_angles_deg"] = {175, 0}; }, "start.azimuth_angles_deg[0]", "175");
  expect_error([](auto& d) { d["region"] = {{0, 0}, {1, 1}}; }, "region", "got 2");
  expect_error([](auto& d) { d["region"][2] = {200, -100}; }, "region", "not convex");
  expect_error([](auto& d) { d["vessel"]["safety_scale"] = 0.5; }, "vessel.safety_scale", "0.5");
  expect_error([](auto& d) { d["weigths"] = nlohmann::json::object(); }, "weigths", "not a known field");
  expect_error([](auto& d) { d["transcription"]["spatial"] = "everywhere"; }, "transcription.spatial", "everywhere");
  expect_error([](auto& d) { d["solver"] = {{"tolerance", -1.0}}; }, "solver.tolerance", "-1");
  expect_error([](auto& d) { d["solver"] = {{"backend", "fatrop"}}; }, "solver.backend", "fatrop");
  expect_error([](auto& d) { d["solver"] = {{"riccati", {{"barrier_init", -1.0}}}}; }, "solver.riccati.barrier_init", "-1");
  expect_error([](auto& d) { d["closed_loop"] = {{"warm_start", "grid"}}; }, "closed_loop.warm_start", "grid");
  expect_error([](auto& d) { d["regions"] = {{"corridor", {{"replan_after_safe_stops", -3}}}}; },
               "regions.corridor.replan_after_safe_stops", "-3");
  expect_error([](auto& d) { d["regions"] = {{"corridor", {{"replan_interval_s", -1.5}}}}; },
               "regions.corridor.replan_interval_s", "-1.5");
  expect_error([](auto& d) { d["regions"] = {{"corridor", {{"replan_before_holding", "sometimes"}}}}; },
               "regions.corridor.replan_before_holding", "sometimes");
  expect_error([](auto& d) { d["solver"] = {{"riccati", {{"barrier_oracle", "loqo"}}}}; }, "solver.riccati.barrier_oracle",
               "loqo");
}

// Every object of a scenario rejects a field it does not know (each reader checks its own keys,
// so a reader that forgot to would show here). The document carries every optional object.
TEST(Scenario, EveryObjectRejectsAnUnknownField) {
  nlohmann::json full = nlohmann::json::parse(reference_text());
  full["land"] = {{{"name", "pier"}, {"polygon", {{500, 500}, {510, 500}, {510, 510}}}}};
  full["vessel"]["thrusters"] = nlohmann::json::parse(R"([
      {"name": "a", "kind": "azimuth", "x": -30, "y": 0, "min_force": 0, "max_force": 1e5,
       "min_angle_deg": -170, "max_angle_deg": 170, "max_rate_deg_s": 10},
      {"name": "t", "kind": "tunnel", "x": 30, "y": 0, "min_force": -1e5, "max_force": 1e5}])");
  full["vessel"]["preset"] = "northern_clipper";
  full["velocity_limit"] = {{"surge_m_s", 3}};
  full["solver"] = {{"scaling", {{"position_m", 100}}}, {"riccati", {{"barrier_init", 0.1}}}, {"ipopt", {{"tol", 1e-8}}}};
  full["closed_loop"] = {{"dwell_s", 10}};
  full["disturbances"] = {{"mass_scale", 1.1}};
  full["faults"] = {{{"thruster", "a"}, {"at_s", 5}}};
  full["estimator"] = {{"enabled", true}};
  full["start"]["azimuth_angles_deg"] = {0};
  full["weights"]["thruster_weights"] = {1, 1};
  ASSERT_NO_THROW(parse_scenario(full.dump(), "full.json"));
  const std::vector<nlohmann::json::json_pointer> objects = {
      nlohmann::json::json_pointer(""), "/vessel"_json_pointer, "/vessel/thrusters/0"_json_pointer,
      "/vessel/thrusters/1"_json_pointer, "/land/0"_json_pointer, "/start"_json_pointer, "/start/pose"_json_pointer,
      "/dock"_json_pointer, "/dock/pose"_json_pointer, "/velocity_limit"_json_pointer, "/weights"_json_pointer,
      "/transcription"_json_pointer, "/solver"_json_pointer, "/solver/scaling"_json_pointer,
      "/solver/riccati"_json_pointer, "/closed_loop"_json_pointer, "/disturbances"_json_pointer,
      "/faults/0"_json_pointer, "/estimator"_json_pointer};
  for (const auto& pointer : objects) {
    nlohmann::json document = full;
    document[pointer]["no_such_field"] = 1;
    try {
      parse_scenario(document.dump(), "bad.json");
      ADD_FAILURE() << "accepted an unknown field in " << pointer.to_string();
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find("no_such_field: is not a known field"), std::string::npos) << e.what();
    }
  }
}

// Numbers out of range: a JSON overflow and an integer beyond int name the file and the field.
TEST(Scenario, NumbersOutOfRangeNameTheFileAndTheField) {
  std::string text = reference_text();
  const std::string x = "\"x\": 350";
  ASSERT_NE(text.find(x), std::string::npos);
  text.replace(text.find(x), x.size(), "\"x\": 1e999");
  try {
    parse_scenario(text, "big.json");
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), "big.json: start.pose.x: number overflow parsing '1e999'");
  }
  expect_error([](auto& d) { d["transcription"]["intervals"] = 4294967326ull; }, "transcription.intervals", "4294967326");
  expect_error([](auto& d) { d["closed_loop"] = {{"max_iterations", -9000000000ll}}; }, "closed_loop.max_iterations",
               "-9000000000");
  expect_error([](auto& d) { d["solver"] = {{"ipopt", {{"max_iter", 3000000000ull}}}}; }, "solver.ipopt.max_iter",
               "3000000000");
  try {
    parse_scenario("{\"name\": \"x\", \"region\": [[0, 0], [1, 0] [0, 1]]}", "syntax.json");
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("syntax.json: not valid JSON (in region[2])"), std::string::npos) << e.what();
  }
}

TEST(Scenario, NotJsonAndMissingFilesAreNamed) {
  EXPECT_THROW(parse_scenario("{ not json", "broken.json"), ScenarioError);
  try {
    load_scenario("/nonexistent/scenario.json");
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scenario.json"), std::string::npos);
  }
}

TEST(Scenario, ThrustersAsData) {
  nlohmann::json document = nlohmann::json::parse(reference_text());
  document["vessel"]["thrusters"] = {
      {{"name", "a"}, {"kind", "azimuth"}, {"x", -30}, {"y", 5}, {"min_force", 0}, {"max_force", 1e6},
       {"min_angle_deg", -160}, {"max_angle_deg", 160}, {"max_rate_deg_s", 10}},
      {{"name", "b"}, {"kind", "azimuth"}, {"x", -30}, {"y", -5}, {"min_force", 0}, {"max_force", 1e6},
       {"min_angle_deg", -160}, {"max_angle_deg", 160}, {"max_rate_deg_s", 10}},
      {{"name", "bow"}, {"kind", "tunnel"}, {"x", 30}, {"y", 0}, {"min_force", -5e5}, {"max_force", 5e5}},
      {{"name", "main"}, {"kind", "fixed"}, {"x", -35}, {"y", 0}, {"min_force", -1e6}, {"max_force", 2e6}}};
  document["weights"].erase("thruster_weights");
  const Scenario s = parse_scenario(document.dump(), "four.json");
  const VesselModel model(s.problem.vessel);
  EXPECT_EQ(model.thruster_count(), 4);
  EXPECT_EQ(model.azimuth_count(), 2);
  EXPECT_EQ(model.control_size(), 6);
  EXPECT_EQ(model.thruster_triples().size(), 4u);
  EXPECT_NEAR(s.problem.vessel.thrusters[2].fixed_angle, std::numbers::pi / 2, 1e-15);
}

}  // namespace
}  // namespace dockmpc
