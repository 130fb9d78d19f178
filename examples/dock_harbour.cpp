// Docks the Northern Clipper at a harbour with dockmpc's public API: load a scenario, run the
// receding-horizon controller on the simulated plant, and write the log.
//
//   build/examples/dock_harbour data/trondheim.json trondheim_log.csv
//   build/examples/dock_harbour data/lundevagen.json lundevagen_log.csv
//
// In your own controller, replace PlantSimulator by your vessel: call controller.step() with
// the measured state at every sample and send the returned command to the thrusters.
#include <dockmpc/controller.hpp>
#include <dockmpc/scenario.hpp>
#include <dockmpc/simulator.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SCENARIO.json LOG.csv\n", argv[0]);
    return 2;
  }
  try {
    const dockmpc::Scenario scenario = dockmpc::load_scenario(argv[1]);
    dockmpc::Controller controller(scenario.problem, scenario.solver, scenario.controller);
    dockmpc::PlantSimulator plant(scenario.problem.vessel, scenario.simulation.disturbances);
    plant.reset(scenario.initial_state);

    std::ofstream log(argv[2]);
    log << "t,x,y,psi,u,v,r,alpha1,alpha2,f1,f2,f3,omega1,omega2,status,iterations,solve_time_s\n";
    const Eigen::Vector3d dock = scenario.problem.dock_pose;
    while (plant.time() < scenario.simulation.time_limit) {
      const Eigen::VectorXd state = plant.state();
      const dockmpc::ControllerOutput out = controller.step(plant.time(), plant.measure());
      log << plant.time();
      for (double value : state) log << ',' << value;
      for (double value : out.command.forces) log << ',' << value;
      for (double value : out.command.azimuth_rates) log << ',' << value;
      log << ',' << dockmpc::to_string(out.status) << ',' << out.iterations << ',' << out.solve_time_s << '\n';
      plant.advance(out.command, scenario.controller.sample_period);

      const double distance = std::hypot(state(0) - dock(0), state(1) - dock(1));
      if (distance < 1.0 && std::hypot(state(3), state(4)) < 0.1) {
        std::printf("%s: alongside after %.0f s\n", scenario.name.c_str(), plant.time());
        return 0;
      }
    }
    std::printf("%s: not docked within %.0f s\n", scenario.name.c_str(), scenario.simulation.time_limit);
    return 1;
  } catch (const std::exception& e) {  // bad scenario file: the message names file, field and value
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
