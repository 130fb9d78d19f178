// Benchmarks of the reference case (PROBLEM.md section 7): the cold solve from the trivial guess
// and one evaluation each of the NLP's callbacks as Ipopt calls them (scaled).
// Run: build/tests/benchmarks/dockmpc_benchmarks --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <utility>

#include "dockmpc/scenario.hpp"
#include "dockmpc/solver.hpp"
#include "nlp/scaled_nlp.hpp"

namespace {

dockmpc::Scenario reference() { return dockmpc::load_scenario(DOCKMPC_SOURCE_DIR "/data/reference.json"); }
// The reference case with the path margin and the fault envelope (the configuration Trondheim
// flies by default): its spatial rows touch every pose of their interval.
dockmpc::Scenario reference_path_envelope() {
  return dockmpc::load_scenario(DOCKMPC_SOURCE_DIR "/data/reference_path_envelope.json");
}

// A cold solve of `scenario` from the trivial guess, timed by the benchmark: time, iterations,
// time per iteration, the callbacks' share, whether it was handed over to Ipopt.
void cold_solve(benchmark::State& state, dockmpc::Scenario scenario) {
  scenario.solver.max_iterations = 3000;
  dockmpc::DockingSolver solver(scenario.problem, scenario.solver);
  int iterations = 0;
  bool handed_over = false;
  double callbacks = 0.0, total = 0.0;
  for (auto _ : state) {
    const dockmpc::SolveResult result = solver.solve(scenario.initial_state);
    if (!result.succeeded()) state.SkipWithError(result.detail.c_str());
    iterations = result.iterations;
    handed_over = result.handed_over;
    callbacks += result.callback_time_s;
    total += result.solve_time_s;
    benchmark::DoNotOptimize(result.objective);
  }
  state.SetLabel(dockmpc::to_string(scenario.solver.backend));
  state.counters["iterations"] = iterations;
  state.counters["ms_per_iteration"] = 1e3 * total / state.iterations() / std::max(1, iterations);
  state.counters["callback_share"] = callbacks / total;
  state.counters["handed_over"] = handed_over;
}

// The cold solve of the reference case by each backend (range(0): 0 Riccati, 1 Ipopt), with
// range(1) intervals over its 300 s horizon.
void BM_ColdSolveReference(benchmark::State& state) {
  dockmpc::Scenario scenario = reference();
  scenario.solver.backend = state.range(0) == 0 ? dockmpc::SolverBackend::kRiccati : dockmpc::SolverBackend::kIpopt;
  scenario.problem.transcription.intervals = static_cast<int>(state.range(1));
  cold_solve(state, std::move(scenario));
}
BENCHMARK(BM_ColdSolveReference)
    ->ArgsProduct({{0, 1}, {30}})
    ->Args({0, 15})
    ->Args({0, 60})
    ->Args({0, 120})
    ->Args({1, 15})
    ->Args({1, 60})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// One warm step of the receding horizon by each backend (range(0): 0 Riccati, 1 Ipopt): the
// reference plan shifted one second on its fixed grid, from the plan's own state at 1 s, warm
// barrier 1e-6 (the controller's defaults for either backend).
void BM_WarmStepReference(benchmark::State& state) {
  dockmpc::Scenario scenario = reference();
  scenario.solver.backend = state.range(0) == 0 ? dockmpc::SolverBackend::kRiccati : dockmpc::SolverBackend::kIpopt;
  dockmpc::DockingSolver solver(scenario.problem, scenario.solver);
  const dockmpc::SolveResult plan = solver.solve(scenario.initial_state);
  if (!plan.succeeded()) state.SkipWithError(plan.detail.c_str());
  Eigen::VectorXd next(solver.state_size());
  solver.state_at(plan, 1.0, next);
  dockmpc::InitialGuess guess = solver.shifted_guess(plan, 1.0, next, true, true);
  guess.barrier = 1e-6;
  if (scenario.solver.backend == dockmpc::SolverBackend::kIpopt) {
    for (const char* name : {"mu_init", "warm_start_bound_push", "warm_start_slack_bound_push", "warm_start_mult_bound_push"})
      solver.set_ipopt_option(name, 1e-6);
  }
  int iterations = 0;
  for (auto _ : state) {
    const dockmpc::SolveResult step = solver.solve(next, guess);
    if (!step.succeeded()) state.SkipWithError(step.detail.c_str());
    iterations = step.iterations;
    benchmark::DoNotOptimize(step.objective);
  }
  state.SetLabel(dockmpc::to_string(scenario.solver.backend));
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_WarmStepReference)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The cold solve of the reference case with the path margin and the fault envelope (Riccati):
// against BM_ColdSolveReference/0/30, what those rows cost per iteration.
void BM_ColdSolveReferencePathEnvelope(benchmark::State& state) { cold_solve(state, reference_path_envelope()); }
BENCHMARK(BM_ColdSolveReferencePathEnvelope)->Unit(benchmark::kMillisecond)->Iterations(1);

// A point near a solution: the trivial guess with motion and thrust everywhere; range(0) 1: the
// reference case with the path margin and the fault envelope.
struct Evaluation {
  explicit Evaluation(const benchmark::State& state)
      : scenario(state.range(0) == 0 ? reference() : reference_path_envelope()), nlp(scenario.problem, dockmpc::Scaling{}) {
    nlp.nlp().set_initial_state(scenario.initial_state);
    std::mt19937 random(5);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    z.resize(nlp.variable_count());
    for (double& v : z) v = uniform(random);
    lambda.resize(nlp.constraint_count());
    for (double& v : lambda) v = uniform(random);
    out.resize(std::max({nlp.variable_count(), nlp.constraint_count(), nlp.jacobian_pattern().size()}));
  }
  dockmpc::Scenario scenario;
  dockmpc::internal::ScaledNlp nlp;
  std::vector<double> z, lambda, out;
};

void BM_Objective(benchmark::State& state) {
  Evaluation e(state);
  for (auto _ : state) {
    e.nlp.set_point(e.z.data());
    benchmark::DoNotOptimize(e.nlp.objective());
  }
}
void BM_Gradient(benchmark::State& state) {
  Evaluation e(state);
  for (auto _ : state) {
    e.nlp.set_point(e.z.data());
    e.nlp.gradient(e.out.data());
    benchmark::ClobberMemory();
  }
}
void BM_Constraints(benchmark::State& state) {
  Evaluation e(state);
  for (auto _ : state) {
    e.nlp.set_point(e.z.data());
    e.nlp.constraints(e.out.data());
    benchmark::ClobberMemory();
  }
}
void BM_Jacobian(benchmark::State& state) {
  Evaluation e(state);
  for (auto _ : state) {
    e.nlp.set_point(e.z.data());
    benchmark::DoNotOptimize(e.nlp.jacobian_values(e.out.data()));
  }
}
void BM_Hessian(benchmark::State& state) {
  Evaluation e(state);
  for (auto _ : state) {
    e.nlp.set_point(e.z.data());
    benchmark::DoNotOptimize(e.nlp.hessian_values(1.0, e.lambda.data(), e.out.data()));
  }
}
BENCHMARK(BM_Objective)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Gradient)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Constraints)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Jacobian)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Hessian)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
