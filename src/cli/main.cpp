// The dockmpc command-line program.
//   dockmpc solve SCENARIO.json [--json] [--trajectory FILE.csv]
// Exit codes: 0 success, 1 the solve did not succeed, 2 bad usage or bad input.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dockmpc/scenario.hpp"
#include "dockmpc/solver.hpp"

namespace {

constexpr const char* kUsage =
    "usage: dockmpc solve SCENARIO.json [--json] [--trajectory FILE.csv]\n"
    "  solve   one open-loop optimal docking from the trivial guess\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Writes a file through a temporary sibling and a rename, so that a failure leaves no half file.
void write_atomically(const std::string& path, const std::string& contents) {
  const std::string temporary = path + ".partial";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot be written");
    out << contents;
    out.flush();
    if (!out) {
      std::remove(temporary.c_str());
      throw std::runtime_error(path + ": writing failed");
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::remove(temporary.c_str());
    throw std::runtime_error(path + ": cannot be written (" + error.message() + ")");
  }
}

std::string trajectory_csv(const dockmpc::Trajectory& t) {
  std::string csv = "t,x,y,psi,u,v,r,alpha1,alpha2,f1,f2,f3,omega1,omega2\n";
  char number[40];
  for (int row = 0; row < t.time.size(); ++row) {
    std::snprintf(number, sizeof number, "%.10g", t.time(row));
    csv += number;
    for (int c = 0; c < t.states.cols(); ++c) {
      std::snprintf(number, sizeof number, ",%.12g", t.states(row, c));
      csv += number;
    }
    for (int c = 0; c < t.controls.cols(); ++c) {
      std::snprintf(number, sizeof number, ",%.12g", t.controls(row, c));
      csv += number;
    }
    csv += '\n';
  }
  return csv;
}

// Header names generalise the Northern Clipper's: one alpha per azimuth, one f per thruster.
std::string trajectory_header(const dockmpc::VesselModel& model) {
  std::string header = "t,x,y,psi,u,v,r";
  for (int a = 0; a < model.azimuth_count(); ++a) header += ",alpha" + std::to_string(a + 1);
  for (int i = 0; i < model.thruster_count(); ++i) header += ",f" + std::to_string(i + 1);
  for (int a = 0; a < model.azimuth_count(); ++a) header += ",omega" + std::to_string(a + 1);
  return header + "\n";
}

int run_solve(const std::vector<std::string>& arguments) {
  std::string scenario_path, trajectory_path;
  bool as_json = false;
  for (std::size_t i = 0; i < arguments.size(); ++i) {
    const std::string& a = arguments[i];
    if (a == "--json") {
      as_json = true;
    } else if (a == "--trajectory") {
      if (i + 1 >= arguments.size()) throw UsageError("--trajectory needs a file name");
      trajectory_path = arguments[++i];
    } else if (!a.empty() && a[0] == '-') {
      throw UsageError("unknown option " + a);
    } else if (scenario_path.empty()) {
      scenario_path = a;
    } else {
      throw UsageError("unexpected argument " + a);
    }
  }
  if (scenario_path.empty()) throw UsageError("solve needs a scenario file");

  const dockmpc::Scenario scenario = dockmpc::load_scenario(scenario_path);
  dockmpc::DockingSolver solver(scenario.problem, scenario.solver);
  const dockmpc::SolveResult result = solver.solve(scenario.initial_state);
  const dockmpc::NlpSize size = solver.size();

  if (!trajectory_path.empty() && result.primal.size() > 0) {
    std::string csv = trajectory_csv(result.trajectory);
    const dockmpc::VesselModel model(scenario.problem.vessel);
    csv.replace(0, csv.find('\n') + 1, trajectory_header(model));
    write_atomically(trajectory_path, csv);
  }
  if (as_json) {
    nlohmann::json out = {{"scenario", scenario.name},
                          {"status", result.status},
                          {"iterations", result.iterations},
                          {"objective", result.objective},
                          {"solve_time_s", result.solve_time_s},
                          {"callback_time_s", result.callback_time_s},
                          {"variables", size.variables},
                          {"constraints", size.constraints},
                          {"jacobian_nonzeros", size.jacobian_nonzeros},
                          {"hessian_nonzeros", size.hessian_nonzeros}};
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("scenario     %s\n", scenario.name.c_str());
    std::printf("status       %s\n", result.status.c_str());
    std::printf("iterations   %d\n", result.iterations);
    std::printf("objective    %.9g\n", result.objective);
    std::printf("solve time   %.4f s (%.4f s in dockmpc callbacks, %.4f s in Ipopt)\n", result.solve_time_s,
                result.callback_time_s, result.solve_time_s - result.callback_time_s);
    std::printf("NLP          %d variables, %d constraints, %d Jacobian and %d Hessian nonzeros\n", size.variables,
                size.constraints, size.jacobian_nonzeros, size.hessian_nonzeros);
    if (result.trajectory.time.size() > 0) {
      const Eigen::RowVectorXd last = result.trajectory.states.bottomRows(1);
      std::printf("final pose   x %.3f m, y %.3f m, heading %.3f deg\n", last(0), last(1), last(2) * 180.0 / 3.14159265358979);
    }
    if (!trajectory_path.empty()) std::printf("trajectory   %s\n", trajectory_path.c_str());
  }
  return result.succeeded() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> arguments(argv + 1, argv + argc);
  try {
    if (arguments.empty() || arguments[0] == "--help" || arguments[0] == "-h") {
      std::cout << kUsage;
      return arguments.empty() ? 2 : 0;
    }
    const std::string command = arguments[0];
    arguments.erase(arguments.begin());
    if (command == "solve") return run_solve(arguments);
    throw UsageError("unknown command " + command);
  } catch (const UsageError& e) {
    std::cerr << "dockmpc: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "dockmpc: " << e.what() << "\n";
    return 2;
  }
}
