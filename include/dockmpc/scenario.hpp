// Scenario files (JSON): a docking problem, its start state and solver settings as data.
// Every field, its unit and default are listed in docs/scenarios.md. Angles in files are in
// degrees (keys ending in _deg); everything in code is SI with radians.
//
// load_scenario() either returns a complete, validated scenario or throws ScenarioError whose
// message names the file, the field and the offending value; unknown fields are errors too.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

#include "dockmpc/closed_loop.hpp"
#include "dockmpc/controller.hpp"
#include "dockmpc/land.hpp"
#include "dockmpc/problem.hpp"
#include "dockmpc/solver.hpp"

namespace dockmpc {

class ScenarioError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct Scenario {
  std::string name;
  std::string description;
  DockingProblem problem;
  Eigen::VectorXd initial_state;  // [x, y, psi, u, v, r, alpha...]
  SolverOptions solver;
  ControllerOptions controller;   // "closed_loop"
  SimulationSettings simulation;  // "closed_loop" (time limit, sub-step) and "disturbances"
};

Scenario load_scenario(const std::string& path);
// Switches the scenario to another region source (e.g. a harbour's hand-drawn region to its land
// only); throws std::invalid_argument when it lacks what that source needs (a region, or land).
void use_regions(Scenario& scenario, RegionSource source);
// `source` names the text in error messages (a path, or "<embedded>").
Scenario parse_scenario(const std::string& json_text, const std::string& source);

}  // namespace dockmpc
