// Benchmarks of the real-time feedback: the KKT sensitivity (assembly, UMFPACK factorisation,
// the solves for the gain) at a reference solution mid-manoeuvre, and the advanced-step
// feedback latency (measurement to command) on the nominal plant.
// Run with the other benchmarks (docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include <chrono>

#include "dockmpc/controller.hpp"
#include "dockmpc/scenario.hpp"
#include "dockmpc/simulator.hpp"
#include "dockmpc/solver.hpp"

namespace {

dockmpc::Scenario reference() { return dockmpc::load_scenario(DOCKMPC_SOURCE_DIR "/data/reference.json"); }

// The reference docking's state after 60 s, where the first control is partly saturated; the
// same KKT matrix factored by each backend's path (range(0): 0 the Riccati recursion, 1 UMFPACK).
void BM_SensitivityReferenceAt60s(benchmark::State& state) {
  dockmpc::Scenario scenario = reference();
  scenario.solver.backend = state.range(0) == 0 ? dockmpc::SolverBackend::kRiccati : dockmpc::SolverBackend::kIpopt;
  dockmpc::DockingSolver solver(scenario.problem, scenario.solver);
  const dockmpc::SolveResult run = solver.solve(scenario.initial_state);
  const dockmpc::SolveResult result = solver.solve(run.trajectory.states.row(24).transpose());
  if (!result.succeeded()) state.SkipWithError(result.detail.c_str());
  dockmpc::Sensitivity sensitivity;
  solver.sensitivity(result, sensitivity);  // the symbolic analysis happens once, here
  double factor = 0.0, solve = 0.0;
  for (auto _ : state) {
    if (!solver.sensitivity(result, sensitivity)) state.SkipWithError("KKT factorisation failed");
    factor += sensitivity.factor_time_s;
    solve += sensitivity.solve_time_s;
    benchmark::DoNotOptimize(sensitivity.gain.data());
  }
  state.counters["factor_ms"] = 1e3 * factor / state.iterations();
  state.counters["solve_ms"] = 1e3 * solve / state.iterations();
  state.counters["kkt_rows"] = sensitivity.kkt_dimension;
  state.counters["kkt_nonzeros"] = sensitivity.kkt_nonzeros;
  state.SetLabel(dockmpc::to_string(scenario.solver.backend));
}
BENCHMARK(BM_SensitivityReferenceAt60s)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// One timed feedback() per iteration; the preparation (a warm solve) between them is not timed.
void BM_AdvancedStepFeedbackReference(benchmark::State& state) {
  const dockmpc::Scenario scenario = reference();
  dockmpc::ControllerOptions options = scenario.controller;
  options.feedback = dockmpc::FeedbackScheme::kAdvancedStep;
  dockmpc::Controller controller(scenario.problem, scenario.solver, options);
  dockmpc::PlantSimulator plant(scenario.problem.vessel, {});
  plant.reset(scenario.initial_state);
  dockmpc::ControllerOutput output = controller.feedback(0.0, plant.state());  // the cold solve
  int corrected = 0;
  for (auto _ : state) {
    controller.prepare();
    plant.advance(output.command, options.sample_period);
    const Eigen::VectorXd measured = plant.state();
    const auto start = std::chrono::steady_clock::now();
    output = controller.feedback(plant.time(), measured);
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    corrected += output.sensitivity_corrected;
  }
  state.counters["corrected_share"] = static_cast<double>(corrected) / state.iterations();
}
BENCHMARK(BM_AdvancedStepFeedbackReference)->UseManualTime()->Unit(benchmark::kMicrosecond)->Iterations(30);

}  // namespace
