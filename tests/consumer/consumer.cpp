// Uses the installed library: the controller and the plant for a few samples of the reference case.
#include <dockmpc/closed_loop.hpp>
#include <dockmpc/controller.hpp>
#include <dockmpc/scenario.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const dockmpc::Scenario scenario = dockmpc::load_scenario(argv[1]);
  dockmpc::Controller controller(scenario.problem, scenario.solver, scenario.controller);
  dockmpc::PlantSimulator plant(scenario.problem.vessel, scenario.simulation.disturbances);
  plant.reset(scenario.initial_state);
  for (int step = 0; step < 3; ++step) {
    const dockmpc::ControllerOutput output = controller.step(plant.time(), plant.measure());
    std::printf("t %.0f s: %s, %d iterations\n", plant.time(), dockmpc::to_string(output.status), output.iterations);
    if (output.status != dockmpc::ControllerStatus::kSolved) return 1;
    plant.advance(output.command, scenario.controller.sample_period);
  }
  std::printf("consumer ok\n");
  return 0;
}
