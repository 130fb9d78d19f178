// The `dockmpc` Python module: the public C++ API in Python's idiom (pybind11). Scenarios from
// files or dicts (the same reader, so the same messages), the solver and its plan as numpy arrays
// that view the result's storage, the controller's step, the plant, and the closed loop's log and
// summary. C++ exceptions arrive as Python's (std::invalid_argument as ValueError, with its
// message); the GIL is released while C++ solves.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli/campaign.hpp"
#include "cli/output_files.hpp"
#include "cli/report.hpp"
#include "dockmpc/closed_loop.hpp"
#include "dockmpc/controller.hpp"
#include "dockmpc/range_sensor.hpp"
#include "dockmpc/scenario.hpp"
#include "dockmpc/simulator.hpp"
#include "dockmpc/solver.hpp"

namespace py = pybind11;
using namespace dockmpc;

namespace {

nlohmann::json to_json(const py::object& value) {
  return nlohmann::json::parse(py::module_::import("json").attr("dumps")(value).cast<std::string>());
}
py::object to_python(const nlohmann::json& value) { return py::module_::import("json").attr("loads")(value.dump()); }

// A dict (or anything json.dumps takes) through the scenario reader: its messages name "<dict>"
// and the field.
Scenario scenario_from_dict(const py::object& document) { return parse_scenario(to_json(document).dump(), "<dict>"); }

// A scenario file with some of its fields replaced (RFC 7386 merge patch: a dict merges into the
// file's object of that name, None deletes, anything else replaces), read as the file: messages
// name the file and the field, relative paths are the file's.
Scenario load_scenario_with(const std::string& path, const py::object& overrides) {
  if (overrides.is_none()) return load_scenario(path);
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(cli::read_file(path));
  } catch (const nlohmann::json::exception& error) {
    throw ScenarioError(path + ": not JSON (" + error.what() + ")");
  } catch (const std::runtime_error& error) {
    throw ScenarioError(error.what());
  }
  document.merge_patch(to_json(overrides));
  return parse_scenario(document.dump(), path);
}

// A campaign spec as read (cli::CampaignSpec), and its runs drawn as scenarios.
struct PyCampaignSpec {
  cli::CampaignSpec spec;
  std::string name() const { return spec.name; }
  int runs() const { return spec.runs; }
  py::object document() const { return to_python(spec.document); }
  // Run `index`: the scenario it flies (as `dockmpc dock` replays it) and what was drawn.
  py::tuple draw(int index) const {
    const cli::DrawnRun run = cli::draw_run(spec, index);
    return py::make_tuple(parse_scenario(run.scenario.dump(), spec.base_path), to_python(run.inputs));
  }
};

// The closed loop's samples as columns: one numpy array per field, one row per sample.
py::dict log_columns(const ClosedLoopRun& run) {
  const auto n = static_cast<Eigen::Index>(run.samples.size());
  const Eigen::Index nx = n ? run.samples.front().state.size() : 0;
  const Eigen::Index nf = n ? run.samples.front().command.forces.size() : 0;
  const Eigen::Index na = n ? run.samples.front().command.azimuth_rates.size() : 0;
  Eigen::VectorXd time(n), solve_time(n), latency(n), slack(n), progress(n);
  Eigen::VectorXi iterations(n), own_iterations(n), status(n), stage(n);
  Eigen::MatrixXd states(n, nx), forces(n, nf), rates(n, na), estimate(n, 3), disturbance(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Sample& s = run.samples[i];
    time(i) = s.time;
    states.row(i) = s.state.transpose();
    forces.row(i) = s.command.forces.transpose();
    rates.row(i) = s.command.azimuth_rates.transpose();
    status(i) = static_cast<int>(s.status);
    iterations(i) = s.iterations;
    own_iterations(i) = s.own_solve_iterations;
    solve_time(i) = s.solve_time_s;
    latency(i) = s.feedback_latency_s;
    slack(i) = s.plan_slack_m;
    stage(i) = s.region_stage;
    progress(i) = s.route_progress_m;
    estimate.row(i) = s.disturbance_estimate.transpose();
    disturbance.row(i) = s.disturbance_true.transpose();
  }
  py::dict log;
  log["time"] = time;
  log["state"] = states;
  log["forces"] = forces;
  log["azimuth_rates"] = rates;
  log["status"] = status;
  log["iterations"] = iterations;
  log["own_solve_iterations"] = own_iterations;
  log["solve_time_s"] = solve_time;
  log["feedback_latency_s"] = latency;
  log["plan_slack_m"] = slack;
  log["region_stage"] = stage;
  log["route_progress_m"] = progress;
  log["disturbance_estimate"] = estimate;
  log["disturbance_true"] = disturbance;
  return log;
}

py::dict summary_dict(const ClosedLoopSummary& s) {
  py::dict d;
  d["success"] = s.success;
  d["docked"] = s.docked;
  d["settled"] = s.settled;
  d["time_to_dock_s"] = s.time_to_dock_s;
  d["time_to_berth_s"] = s.time_to_berth_s;
  d["final_position_error_m"] = s.final_position_error_m;
  d["final_heading_error_deg"] = s.final_heading_error_deg;
  d["final_speed_m_s"] = s.final_speed_m_s;
  d["min_boundary_distance_m"] = s.min_boundary_distance_m;
  d["min_hull_distance_m"] = s.min_hull_distance_m;
  d["closed_loop_cost"] = s.closed_loop_cost;
  d["solve_time_median_s"] = s.solve_time_median_s;
  d["solve_time_p95_s"] = s.solve_time_p95_s;
  d["solve_time_max_s"] = s.solve_time_max_s;
  d["iterations_median"] = s.iterations_median;
  d["iterations_max"] = s.iterations_max;
  d["warm_iterations_max"] = s.warm_iterations_max;
  d["own_solve_iterations_max"] = s.own_solve_iterations_max;
  d["own_solves_over_100"] = s.own_solves_over_100;
  d["warm_solve_time_max_s"] = s.warm_solve_time_max_s;
  d["fallbacks"] = s.fallbacks;
  d["safe_stops"] = s.safe_stops;
  d["budget_misses"] = s.budget_misses;
  d["faults"] = s.faults;
  d["stalls"] = s.stalls;
  d["corridor_replans"] = s.corridor_replans;
  d["failure_recoveries"] = s.failure_recoveries;
  d["corrected_iterates"] = s.corrected_iterates;
  d["rejected_plans"] = s.rejected_plans;
  d["max_plan_slack_m"] = s.max_plan_slack_m;
  d["held"] = s.held;
  d["route_astern"] = s.route_astern;
  d["steps"] = s.steps;
  return d;
}

// The controller with one measurement buffer of its own: a step copies the caller's array into
// it (8 doubles, no allocation) rather than building a vector per step.
class PyController {
 public:
  explicit PyController(const Scenario& scenario)
      : controller_(scenario.problem, scenario.solver, scenario.controller),
        measurement_(scenario.initial_state.size()) {}

  ControllerOutput step(double time, const Eigen::Ref<const Eigen::VectorXd>& measurement) {
    take(measurement);
    py::gil_scoped_release release;
    controller_.step(time, measurement_, output_);
    return output_;
  }
  // The advanced step's halves (closed_loop.feedback "advanced_step"): the command for a
  // measurement from the prepared plan, then the solve for the next sample.
  ControllerOutput feedback(double time, const Eigen::Ref<const Eigen::VectorXd>& measurement) {
    take(measurement);
    py::gil_scoped_release release;
    controller_.feedback(time, measurement_, output_);
    return output_;
  }
  ControllerOutput prepare() {
    py::gil_scoped_release release;
    return controller_.prepare();
  }
  bool set_thruster_status(int thruster, ThrusterStatus status) {
    return controller_.set_thruster_status(thruster, status);
  }
  void set_range_scan(const RangeScan& scan) { controller_.set_range_scan(scan); }

 private:
  void take(const Eigen::Ref<const Eigen::VectorXd>& measurement) {
    if (measurement.size() != measurement_.size())
      throw py::value_error("Controller: a measurement of " + std::to_string(measurement_.size()) + " states, got " +
                            std::to_string(measurement.size()));
    measurement_ = measurement;
  }
  Controller controller_;
  Eigen::VectorXd measurement_;
  ControllerOutput output_;
};

}  // namespace

PYBIND11_MODULE(dockmpc, m) {
  m.doc() = "dockmpc: NMPC docking of a ship in a harbour (direct collocation, Ipopt or a Riccati interior point)";

  py::enum_<SolveStatus>(m, "SolveStatus", "How a solve ended (the names are Ipopt's where they mean the same).")
      .value("NOT_SOLVED", SolveStatus::kNotSolved)
      .value("SOLVED", SolveStatus::kSolved)
      .value("SOLVED_ACCEPTABLY", SolveStatus::kSolvedAcceptably)
      .value("MAXIMUM_ITERATIONS", SolveStatus::kMaximumIterations)
      .value("MAXIMUM_TIME", SolveStatus::kMaximumTime)
      .value("INFEASIBLE", SolveStatus::kInfeasible)
      .value("NO_PROGRESS", SolveStatus::kNoProgress)
      .value("INVALID_INPUT", SolveStatus::kInvalidInput)
      .value("FAILED", SolveStatus::kFailed);
  py::enum_<SolverBackend>(m, "SolverBackend")
      .value("RICCATI", SolverBackend::kRiccati)
      .value("IPOPT", SolverBackend::kIpopt);
  py::enum_<ControllerStatus>(m, "ControllerStatus")
      .value("SOLVED", ControllerStatus::kSolved)
      .value("SOLVED_ACCEPTABLY", ControllerStatus::kSolvedAcceptably)
      .value("REAL_TIME_ITERATE", ControllerStatus::kRealTimeIterate)
      .value("FALLBACK", ControllerStatus::kFallback)
      .value("SAFE_STOP", ControllerStatus::kSafeStop)
      .value("INVALID_MEASUREMENT", ControllerStatus::kInvalidMeasurement);
  py::enum_<ThrusterStatus>(m, "ThrusterStatus")
      .value("WORKING", ThrusterStatus::kWorking)
      .value("LOST", ThrusterStatus::kLost)
      .value("STUCK", ThrusterStatus::kStuck);

  py::class_<Scenario>(m, "Scenario", "A docking scenario (docs/scenarios.md), as read from JSON.")
      .def_readonly("name", &Scenario::name)
      .def_readonly("description", &Scenario::description)
      .def_property_readonly("initial_state", [](const Scenario& s) { return s.initial_state; },
                             "[x, y, psi, u, v, r, alpha...] (SI units, radians)")
      .def_property_readonly("sample_period_s", [](const Scenario& s) { return s.controller.sample_period; },
                             "closed_loop.sample_period_s: the controller's step [s]")
      .def_property_readonly("time_limit_s", [](const Scenario& s) { return s.simulation.time_limit; },
                             "closed_loop.time_limit_s: by when the docking criterion must be met [s]");
  m.def("scenario_from_dict", &scenario_from_dict, py::arg("document"),
        "A scenario from a dict with the file's fields; ValueError names \"<dict>\", the field and the value.");
  m.def("load_scenario", &load_scenario_with, py::arg("path"), py::arg("overrides") = py::none(),
        "Reads a scenario file, with fields replaced by `overrides` (a dict merged into the file, RFC 7386); "
        "ValueError names the file, the field and the value.");

  py::class_<PyCampaignSpec>(m, "CampaignSpec", "A campaign spec (docs/campaigns.md) and its runs.")
      .def_property_readonly("name", &PyCampaignSpec::name)
      .def_property_readonly("runs", &PyCampaignSpec::runs)
      .def_property_readonly("document", &PyCampaignSpec::document, "the spec as written, a dict")
      .def("draw", &PyCampaignSpec::draw, py::arg("index"),
           "Run `index` (a pure function of the spec and the index): (its Scenario, what was drawn as a dict).");
  m.def("load_campaign_spec", [](const std::string& path) { return PyCampaignSpec{cli::load_campaign_spec(path)}; },
        py::arg("path"), "Reads a campaign spec; ValueError names the file, the field and the value.");
  m.def("campaign_report", [](const std::string& folder) {
        return to_python(cli::summarise(cli::read_campaign_results(folder), folder));
      }, py::arg("folder"), "The summary `dockmpc report FOLDER --json` prints, as a dict (no figures drawn).");

  py::class_<SolveResult>(m, "SolveResult", "One solve: status, statistics and the plan (arrays view this result).")
      .def_readonly("status", &SolveResult::status)
      .def_readonly("detail", &SolveResult::detail)
      .def_readonly("backend", &SolveResult::backend)
      .def_readonly("handed_over", &SolveResult::handed_over)
      .def_readonly("iterations", &SolveResult::iterations)
      .def_readonly("objective", &SolveResult::objective)
      .def_readonly("spatial_slack_m", &SolveResult::spatial_slack_m)
      .def_readonly("solve_time_s", &SolveResult::solve_time_s)
      .def_readonly("callback_time_s", &SolveResult::callback_time_s)
      .def_readonly("barrier", &SolveResult::barrier)
      .def("succeeded", &SolveResult::succeeded)
      .def_property_readonly(
          "primal", [](const SolveResult& r) { return Eigen::Ref<const Eigen::VectorXd>(r.primal); },
          py::return_value_policy::reference_internal, "physical units, the NLP's variable order")
      .def_property_readonly(
          "time", [](const SolveResult& r) { return Eigen::Ref<const Eigen::VectorXd>(r.trajectory.time); },
          py::return_value_policy::reference_internal, "[s] of each state node")
      .def_property_readonly(
          "states", [](const SolveResult& r) { return Eigen::Ref<const Eigen::MatrixXd>(r.trajectory.states); },
          py::return_value_policy::reference_internal, "one row per node")
      .def_property_readonly(
          "controls", [](const SolveResult& r) { return Eigen::Ref<const Eigen::MatrixXd>(r.trajectory.controls); },
          py::return_value_policy::reference_internal, "one row per node: its interval's control");

  py::class_<DockingSolver>(m, "DockingSolver", "The docking NLP of a scenario and its solver (the scenario's backend).")
      .def(py::init([](const Scenario& s) { return new DockingSolver(s.problem, s.solver); }), py::arg("scenario"))
      .def(
          "solve",
          [](DockingSolver& solver, const Eigen::VectorXd& initial_state) {
            py::gil_scoped_release release;
            return solver.solve(initial_state);
          },
          py::arg("initial_state"), "From the trivial guess; never raises for a numerical failure (see status).")
      .def(
          "sensitivity",
          [](DockingSolver& solver, const SolveResult& solution) -> py::object {
            Sensitivity sensitivity;
            bool ok = false;
            {
              py::gil_scoped_release release;
              ok = solver.sensitivity(solution, sensitivity);
            }
            if (!ok) return py::none();
            return py::cast(sensitivity.gain);
          },
          py::arg("solution"), "The gain K = dU(0)/dx0 at a solution of this solver, or None.")
      .def_property_readonly("backend", &DockingSolver::backend)
      .def_property_readonly("state_size", &DockingSolver::state_size)
      .def_property_readonly("control_size", &DockingSolver::control_size);

  py::class_<Command>(m, "Command")
      .def(py::init<>())
      .def_readwrite("forces", &Command::forces)
      .def_readwrite("azimuth_rates", &Command::azimuth_rates);
  py::class_<ControllerOutput>(m, "ControllerOutput")
      .def_readonly("command", &ControllerOutput::command)
      .def_readonly("status", &ControllerOutput::status)
      .def_readonly("solver_status", &ControllerOutput::solver_status)
      .def_readonly("iterations", &ControllerOutput::iterations)
      .def_readonly("own_solve_iterations", &ControllerOutput::own_solve_iterations)
      .def_readonly("solve_time_s", &ControllerOutput::solve_time_s)
      .def_readonly("feedback_latency_s", &ControllerOutput::feedback_latency_s)
      .def_readonly("plan_slack_m", &ControllerOutput::plan_slack_m);
  py::class_<PyController>(m, "Controller", "The receding-horizon controller of a scenario; step() never raises for a numerical failure.")
      .def(py::init<const Scenario&>(), py::arg("scenario"))
      .def("step", &PyController::step, py::arg("time"), py::arg("measurement"),
           "The command for a measurement at `time` [s]: solves, and returns status and a safe command.")
      .def("feedback", &PyController::feedback, py::arg("time"), py::arg("measurement"),
           "Advanced step: the command for a measurement from the prepared plan (microseconds).")
      .def("prepare", &PyController::prepare, "Advanced step: solves for the state predicted one sample ahead.")
      .def("set_thruster_status", &PyController::set_thruster_status, py::arg("thruster"), py::arg("status"))
      .def("set_range_scan", &PyController::set_range_scan, py::arg("scan"),
           "The range scan the next step computes its region from (regions.source \"sensed\").");

  py::class_<RangeScan>(m, "RangeScan", "One sweep of the range sensor: origin (NED), bearings [rad], ranges [m].")
      .def(py::init<>())
      .def_readwrite("origin", &RangeScan::origin)
      .def_readwrite("bearings", &RangeScan::bearings)
      .def_readwrite("ranges", &RangeScan::ranges)
      .def_readwrite("max_range", &RangeScan::max_range);

  py::class_<PlantSimulator>(m, "PlantSimulator", "The simulated vessel (RK4 sub-steps) with the scenario's disturbances.")
      .def(py::init([](const Scenario& s) {
             return new PlantSimulator(s.problem.vessel, s.simulation.disturbances, s.simulation.max_substep);
           }),
           py::arg("scenario"))
      .def("reset", &PlantSimulator::reset, py::arg("state"), py::arg("time") = 0.0)
      .def("advance", [](PlantSimulator& plant, const Command& command, double duration) { plant.advance(command, duration); },
           py::arg("command"), py::arg("duration"))
      .def("measure", &PlantSimulator::measure)
      .def(
          "scan",
          [](const PlantSimulator& plant, const Scenario& s) {
            RangeScan scan;
            plant.scan(s.problem.land, s.simulation.sensor, scan);
            return scan;
          },
          py::arg("scenario"), "The range sensor's sweep of the scenario's land from where the plant is.")
      .def("set_thruster_status", &PlantSimulator::set_thruster_status, py::arg("thruster"), py::arg("status"))
      .def_property_readonly("time", &PlantSimulator::time)
      .def_property_readonly("state", [](const PlantSimulator& p) { return p.state(); });

  m.def(
      "run_closed_loop",
      [](const Scenario& s) {
        ClosedLoopRun run;
        {
          py::gil_scoped_release release;
          run = run_closed_loop(s.problem, s.solver, s.controller, s.simulation, s.initial_state);
        }
        return py::make_tuple(log_columns(run), summary_dict(run.summary));
      },
      py::arg("scenario"),
      "The scenario's docking, controller and plant: (log, summary), the log a dict of numpy columns.");
}
