// The receding-horizon controller on the simulated plant (PROBLEM.md sections 4-5).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "dockmpc/closed_loop.hpp"
#include "dockmpc/controller.hpp"
#include "dockmpc/geometry.hpp"
#include "dockmpc/region.hpp"
#include "dockmpc/vessel.hpp"
#include "nlp/docking_nlp.hpp"
#include "nlp_fixtures.hpp"

namespace dockmpc {
namespace {

constexpr double kPi = std::numbers::pi;

// Every closed-loop test runs with both backends.
class ClosedLoop : public ::testing::TestWithParam<SolverBackend> {
 protected:
  Scenario scenario() const {
    Scenario s = testing::reference_scenario();
    s.solver.backend = GetParam();
    return s;
  }
};

TEST_P(ClosedLoop, ReferenceCaseDocksWithoutBoundaryViolation) {
  const Scenario s = scenario();
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, s.controller, s.simulation, s.initial_state);
  const ClosedLoopSummary& summary = run.summary;
  EXPECT_TRUE(summary.docked);
  EXPECT_TRUE(summary.settled);
  EXPECT_TRUE(summary.success);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
  // At the end of the 10 s dwell. The reference's weights are fixed (PROBLEM.md section 7): its
  // error decays with a time constant of about 10 s, from 1 m at entry to 0.33 m.
  // Measured with the motion margin and the penalty of 1e7: 0.024 m, 0.515 deg (Riccati), 0.550 deg
  // (Ipopt); 0.463 deg without either. The heading's bound is the criterion's order, not 10x.
  EXPECT_LT(summary.final_position_error_m, 0.5);
  EXPECT_LT(summary.final_heading_error_deg, 1.0);
  EXPECT_LT(summary.time_to_dock_s, s.simulation.time_limit);
  RecordProperty("time_to_dock_s", std::to_string(summary.time_to_dock_s));
  RecordProperty("fallbacks", summary.fallbacks);
  std::printf("reference: docked in %.0f s, %d fallbacks in %d steps, solve median %.3f s\n", summary.time_to_dock_s,
              summary.fallbacks, summary.steps, summary.solve_time_median_s);
}

// Failures forced at 16 steps (two in a row at 31-32): each falls back to the previous plan
// corrected by its sensitivity gain, and the hull stays inside the region throughout.
TEST_P(ClosedLoop, ForcedSolverFailuresFallBackWithSensitivityAndStayInside) {
  const Scenario s = scenario();
  SimulationSettings settings = s.simulation;
  settings.time_limit = 80.0;
  for (int step = 5; step < 60; step += 4) settings.forced_failure_steps.push_back(step);
  settings.forced_failure_steps.push_back(31);
  settings.forced_failure_steps.push_back(32);
  ControllerOptions options = s.controller;
  options.sensitivity_fallback = true;
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, options, settings, s.initial_state);
  int fallbacks = 0;
  for (const Sample& sample : run.samples) {
    if (sample.status == ControllerStatus::kFallback) {
      ++fallbacks;
      ASSERT_EQ(sample.command.forces.size(), 3);
      EXPECT_TRUE(sample.command.forces.allFinite());
      // The previous plan corrected by its sensitivity gain.
      EXPECT_TRUE(sample.sensitivity_corrected) << "t = " << sample.time;
    }
  }
  EXPECT_GE(fallbacks, static_cast<int>(settings.forced_failure_steps.size()));
  EXPECT_EQ(run.samples[5].status, ControllerStatus::kFallback);
  EXPECT_GE(run.summary.min_boundary_distance_m, 0.0);
}

// Every command within the thruster limits.
void expect_within_limits(const VesselParameters& vessel, const Sample& sample) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(sample.command.forces(i), vessel.thrusters[i].min_force) << "t = " << sample.time;
    EXPECT_LE(sample.command.forces(i), vessel.thrusters[i].max_force) << "t = " << sample.time;
  }
  for (int a = 0; a < 2; ++a) EXPECT_LE(std::abs(sample.command.azimuth_rates(a)), vessel.thrusters[a].max_rate);
}

// Advanced step: the NLP is solved for the predicted next state during each sample, and the
// measurement only gets the clipped sensitivity correction; with three preparations forced to
// fail in a row the controller falls back (sensitivity-corrected) and still docks.
TEST_P(ClosedLoop, AdvancedStepDocksTheReferenceCase) {
  const Scenario s = scenario();
  ControllerOptions options = s.controller;
  options.feedback = FeedbackScheme::kAdvancedStep;
  SimulationSettings settings = s.simulation;
  settings.forced_failure_steps = {30, 31, 32};
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, options, settings, s.initial_state);
  const ClosedLoopSummary& summary = run.summary;
  EXPECT_TRUE(summary.docked);
  EXPECT_TRUE(summary.success);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
  ASSERT_GT(run.samples.size(), 34u);
  for (int step = 31; step <= 33; ++step) EXPECT_EQ(run.samples[step].status, ControllerStatus::kFallback);
  int corrected = 0;
  for (std::size_t i = 1; i < run.samples.size(); ++i) {
    expect_within_limits(s.problem.vessel, run.samples[i]);
    corrected += run.samples[i].sensitivity_corrected;
  }
  // Every command after the first (solved at the measurement) is a corrected one: from a
  // prepared plan or, when the preparation failed, from the fallback.
  EXPECT_EQ(corrected, summary.steps - 1);
  std::printf("advanced step: docked in %.0f s, %d fallbacks in %d steps, preparation median %.3f s, "
              "feedback latency median %.2e s\n",
              summary.time_to_dock_s, summary.fallbacks, summary.steps, summary.solve_time_median_s,
              summary.feedback_latency_median_s);
}

// Real-time iterations: each warm step is n Newton steps from the shifted plan, its iterate
// flown (status real_time_iterate), at the measurement or, with the advanced step, as the
// preparation whose sensitivity takes in the measurement. Measured on the reference case
// (Riccati, session 27: the rule that corrects an iterate too far from the dynamics and the
// regularisation continued): one step per sample docks at 88.6 s, 0.039 m off at the dwell's end
// (session 26, the regularisation searched afresh every step: 87.6 s, 0.375 m; converged: 88.4
// s, 0.024 m); two steps 88.3 s and 0.016-0.019 m. Ipopt's one-step iterates dock at 97.0 s (its
// two steps and its advanced step are left to the Riccati run: Ipopt's 30 ms per step make this
// the slow half). A second round for a step cut short (real_time_short_step, an option) may
// double a step's iterations.
TEST_P(ClosedLoop, RealTimeIterationsDockTheReferenceCase) {
  const Scenario s = scenario();
  const std::vector<int> step_counts = GetParam() == SolverBackend::kIpopt ? std::vector<int>{1} : std::vector<int>{1, 2};
  const double converged_cost =
      run_closed_loop(s.problem, s.solver, s.controller, s.simulation, s.initial_state).summary.closed_loop_cost;
  const std::vector<FeedbackScheme> feedbacks =
      GetParam() == SolverBackend::kIpopt ? std::vector<FeedbackScheme>{FeedbackScheme::kSolveAtMeasurement}
                                          : std::vector<FeedbackScheme>{FeedbackScheme::kSolveAtMeasurement, FeedbackScheme::kAdvancedStep};
  for (const FeedbackScheme feedback : feedbacks) {
    for (const int steps : step_counts) {
      ControllerOptions options = s.controller;
      options.feedback = feedback;
      options.real_time_iterations = steps;
      const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, options, s.simulation, s.initial_state);
      const ClosedLoopSummary& summary = run.summary;
      const std::string what = std::string(feedback == FeedbackScheme::kAdvancedStep ? "advanced step" : "at the measurement") +
                               ", " + std::to_string(steps) + " step(s)";
      EXPECT_TRUE(summary.docked && summary.settled && summary.success) << what;
      EXPECT_GE(summary.min_boundary_distance_m, 0.0) << what;
      EXPECT_EQ(summary.fallbacks, 0) << what;
      // The dwell's end: the criterion's order (an iterate's offset, 0.38 m measured with one step).
      EXPECT_LT(summary.final_position_error_m, 1.0) << what;
      EXPECT_LT(summary.time_to_dock_s, 120.0) << what;  // measured 88.3-99.1 s; converged 88.4 s
      // The stage cost along the flown path: measured 0.38 % below the converged loop's with one
      // step (it docks later, so it pays its last metres more slowly), 0.02 % with two (Riccati).
      EXPECT_NEAR(summary.closed_loop_cost, converged_cost, 0.04 * converged_cost) << what;
      int iterates = 0, over = 0, second_rounds = 0;
      for (std::size_t i = 1; i < run.samples.size(); ++i) {
        iterates += run.samples[i].status == ControllerStatus::kRealTimeIterate;
        second_rounds += run.samples[i].iterations > steps && !run.samples[i].iterate_corrected;
        over += run.samples[i].iterations > 2 * steps && !run.samples[i].iterate_corrected;
        expect_within_limits(s.problem.vessel, run.samples[i]);
      }
      // No warm step beyond its n and a second round for a step cut short (real_time_short_step;
      // no recovery solve in this run) but the few whose iterate was too far from the dynamics
      // (measured: 1-2 with one or two steps, Riccati; none with Ipopt).
      EXPECT_EQ(over, 0) << what;
      EXPECT_LE(summary.corrected_iterates, 10) << what;
      EXPECT_GT(iterates, summary.steps / 2) << what;
      std::printf("%s: docked in %.1f s, %.3f m off, %d of %d steps real-time iterates, %d corrected their "
                  "iterate, %d a second round, solve median %.4f s, cost %.6g (converged %.6g)\n",
                  what.c_str(), summary.time_to_dock_s, summary.final_position_error_m, iterates, summary.steps,
                  summary.corrected_iterates, second_rounds, summary.solve_time_median_s, summary.closed_loop_cost,
                  converged_cost);
    }
  }
}

// The advanced step's plan in its life (feedback, send, prepare): a prepared plan is used by the
// measurement it was prepared for, with the sensitivity correction; one that comes early gets
// the fallback and discards it, so a second feedback before prepare() gets the fallback too
// rather than a plan from an older prediction, and the next prepare() starts from the newer
// measurement. prepare() twice after one feedback, or after a failed solve with no plan, does
// nothing, and step() then reports the feedback's own solve.
TEST(Controller, AdvancedStepFliesAPreparedPlanOnlyAtItsSample) {
  const Scenario s = testing::reference_scenario();
  ControllerOptions options = s.controller;
  options.feedback = FeedbackScheme::kAdvancedStep;
  const double period = options.sample_period;
  auto solved = [](const ControllerOutput& output) {
    return output.status == ControllerStatus::kSolved || output.status == ControllerStatus::kSolvedAcceptably;
  };
  {
    Controller controller(s.problem, s.solver, options);
    controller.inject_solver_failure(true);
    const ControllerOutput failed = controller.step(0.0, s.initial_state);
    EXPECT_EQ(failed.status, ControllerStatus::kSafeStop);
    EXPECT_EQ(failed.solver_status, "Injected_Failure");
    EXPECT_TRUE(controller.prepare().solver_status.empty());
  }
  Controller controller(s.problem, s.solver, options);
  PlantSimulator plant(s.problem.vessel, {}, s.simulation.max_substep);
  plant.reset(s.initial_state);
  ControllerOutput output = controller.feedback(plant.time(), plant.state());
  ASSERT_TRUE(solved(output)) << to_string(output.status);
  EXPECT_FALSE(output.sensitivity_corrected);  // solved at the measurement
  plant.advance(output.command, period);
  ASSERT_TRUE(solved(controller.prepare()));
  EXPECT_TRUE(controller.prepare().solver_status.empty());  // nothing awaited any more

  output = controller.feedback(plant.time(), plant.state());  // at the prepared time
  EXPECT_TRUE(solved(output)) << to_string(output.status);
  EXPECT_TRUE(output.sensitivity_corrected);
  plant.advance(output.command, 0.5 * period);
  ASSERT_TRUE(solved(controller.prepare()));

  output = controller.feedback(plant.time(), plant.state());  // half a sample early
  EXPECT_EQ(output.status, ControllerStatus::kFallback);
  plant.advance(output.command, 0.5 * period);
  output = controller.feedback(plant.time(), plant.state());  // the prepared time, no prepare() since
  EXPECT_EQ(output.status, ControllerStatus::kFallback);
  plant.advance(output.command, period);
  // The newer measurement, predicted one sample on: the next feedback flies its plan.
  ASSERT_TRUE(solved(controller.prepare()));
  output = controller.feedback(plant.time(), plant.state());
  EXPECT_TRUE(solved(output)) << to_string(output.status);
  EXPECT_TRUE(output.sensitivity_corrected);
}

TEST(Controller, InvalidMeasurementGivesAStatusAndASafeCommand) {
  const Scenario s = testing::reference_scenario();
  Controller controller(s.problem, s.solver, s.controller);
  Eigen::VectorXd bad = s.initial_state;
  bad(kHeading) = std::nan("");
  ControllerOutput output;
  output = controller.step(0.0, bad);
  EXPECT_EQ(output.status, ControllerStatus::kInvalidMeasurement);
  ASSERT_EQ(output.command.forces.size(), 3);
  EXPECT_EQ(output.command.forces.norm(), 0.0);  // no plan yet: the safe stop
  EXPECT_EQ(output.command.azimuth_rates.norm(), 0.0);
  output = controller.step(0.0, Eigen::VectorXd::Zero(2));
  EXPECT_EQ(output.status, ControllerStatus::kInvalidMeasurement);

  // With a plan, a bad measurement keeps flying the plan.
  output = controller.step(0.0, s.initial_state);
  ASSERT_EQ(output.status, ControllerStatus::kSolved);
  const ControllerOutput after = controller.step(1.0, bad);
  EXPECT_EQ(after.status, ControllerStatus::kInvalidMeasurement);
  EXPECT_EQ(after.command.forces, output.command.forces);
}

// A solved plan far out of its region is not flown (ControllerOptions::max_plan_slack): the step
// is a fallback, here the safe stop, since there is no plan before it. Made cheap to leave: a
// 70 m wide region, the berth 200 m ahead at the opposite heading, a slack penalty of 10 instead
// of 1e7, and the plan turns through the region's faces (measured: slack 12.33 m).
TEST(PlanSlack, APlanFarOutOfItsRegionIsNotFlown) {
  Scenario s = testing::reference_scenario();
  s.problem.region = {{-300.0, -35.0}, {300.0, -35.0}, {300.0, 35.0}, {-300.0, 35.0}};
  s.problem.dock_pose = Eigen::Vector3d(100.0, 0.0, kPi);
  s.initial_state.setZero();
  s.initial_state(kNorth) = -100.0;
  ControllerOptions options = testing::generous_budget(s.controller);
  options.spatial_slack_penalty = 10.0;
  ASSERT_GT(options.max_plan_slack, 0.0);
  {
    Controller controller(s.problem, s.solver, options);
    const ControllerOutput output = controller.step(0.0, s.initial_state);
    EXPECT_TRUE(output.plan_rejected);
    EXPECT_EQ(output.solver_status, "Plan_Leaves_Region");
    EXPECT_EQ(output.status, ControllerStatus::kSafeStop);
    EXPECT_EQ(output.command.forces.norm(), 0.0);
    EXPECT_EQ(output.plan_slack_m, 0.0);
  }
  options.max_plan_slack = 0.0;
  Controller controller(s.problem, s.solver, options);
  const ControllerOutput output = controller.step(0.0, s.initial_state);
  std::printf("without the check: %s, plan slack %.2f m\n", to_string(output.status), output.plan_slack_m);
  EXPECT_FALSE(output.plan_rejected);
  EXPECT_EQ(output.status, ControllerStatus::kSolved);
  EXPECT_GT(output.plan_slack_m, ControllerOptions{}.max_plan_slack);
  EXPECT_LT(output.plan_slack_m, 50.0);
}

// Before the safe stop, the other guesses: every warm solve is held to one iteration, so they
// fail; the eleventh failure in a row would be the safe stop, and the cold solves from the other
// guesses (their own iteration budget) find a plan instead, which is then flown through the next
// ten failures; the next try waits replan_wait (30 s), so steps 22-24 are the safe stop, where
// without the recovery steps 11-24 would be (measured: 23 fallbacks, 3 safe stops, 1 recovery).
TEST(FailureRecovery, TheOtherGuessesAreTriedBeforeTheSafeStop) {
  const Scenario s = testing::reference_scenario();
  SimulationSettings settings = s.simulation;
  settings.time_limit = 24.0;
  ControllerOptions options = testing::generous_budget(s.controller);
  options.max_iterations = 1;
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, options, settings, s.initial_state);
  const ClosedLoopSummary& summary = run.summary;
  std::printf("%d steps, %d fallbacks, %d safe stops, %d recoveries\n", summary.steps, summary.fallbacks,
              summary.safe_stops, summary.failure_recoveries);
  ASSERT_EQ(summary.steps, 25);
  EXPECT_GE(summary.fallbacks, options.max_consecutive_failures);  // the one-iteration solves fail
  EXPECT_LE(summary.safe_stops, 3);
  EXPECT_EQ(summary.failure_recoveries, 1);
  int first = -1;
  for (int i = 0; i < summary.steps; ++i)
    if (run.samples[i].failure_recovery && first < 0) first = i;
  ASSERT_EQ(first, options.max_consecutive_failures + 1);
  EXPECT_EQ(run.samples[first].status, ControllerStatus::kSolved);
  for (int i = 1; i < first; ++i) EXPECT_EQ(run.samples[i].status, ControllerStatus::kFallback) << i;
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
}

TEST_P(ClosedLoop, WarmStartNeedsFewerIterationsThanColdFromTheSameState) {
  const Scenario s = scenario();
  Controller warm(s.problem, s.solver, s.controller);
  const ControllerOutput first = warm.step(0.0, s.initial_state);
  ASSERT_EQ(first.status, ControllerStatus::kSolved);
  PlantSimulator plant(s.problem.vessel, {});
  plant.reset(s.initial_state);
  plant.advance(first.command, 1.0);
  const ControllerOutput warm_step = warm.step(1.0, plant.state());
  ControllerOptions cold_options = s.controller;
  cold_options.warm_start = WarmStart::kCold;
  Controller cold(s.problem, s.solver, cold_options);
  const ControllerOutput cold_step = cold.step(1.0, plant.state());
  ASSERT_EQ(warm_step.status, ControllerStatus::kSolved);
  ASSERT_EQ(cold_step.status, ControllerStatus::kSolved);
  EXPECT_LT(warm_step.iterations, cold_step.iterations);
  std::printf("warm %d iterations (%.3f s), cold %d (%.3f s)\n", warm_step.iterations, warm_step.solve_time_s,
              cold_step.iterations, cold_step.solve_time_s);
}

// Soft spatial constraints: zero slack when the hard problem is feasible, and a plan back in from
// a start 2 m outside the region.
TEST(SoftSpatialConstraints, ZeroOnTheReferenceCaseAndRecoverFromOutside) {
  const Scenario s = testing::reference_scenario();
  DockingProblem soft = s.problem;
  soft.transcription.spatial_slack_penalty = ControllerOptions{}.spatial_slack_penalty;
  DockingSolver hard_solver(s.problem, s.solver), soft_solver(soft, s.solver);
  const SolveResult hard = hard_solver.solve(s.initial_state);
  const SolveResult relaxed = soft_solver.solve(s.initial_state);
  ASSERT_TRUE(hard.succeeded());
  ASSERT_TRUE(relaxed.succeeded());
  const int slacks = 30 * 4;
  ASSERT_EQ(relaxed.primal.size(), hard.primal.size() + slacks);
  EXPECT_LT(relaxed.primal.tail(slacks).maxCoeff(), 1e-6);
  EXPECT_NEAR(relaxed.objective, hard.objective, 1e-3 * hard.objective);  // different local optima agree closely

  // The starboard side of the hull (9.9 m off the centre line with the margin) 2 m beyond y = -250.
  Eigen::VectorXd outside = s.initial_state;
  outside(kEast) = -250.0 + 9.9 - 2.0;
  EXPECT_NE(hard_solver.solve(outside).status, SolveStatus::kSolved);
  const SolveResult recovered = soft_solver.solve(outside);
  ASSERT_TRUE(recovered.succeeded()) << recovered.detail;
  const Eigen::VectorXd slack = recovered.primal.tail(slacks);
  EXPECT_GT(slack(0), 1.0);               // the first collocation point cannot be inside yet
  EXPECT_LT(slack.tail(slacks - 8).maxCoeff(), 1e-6);  // back inside within the first intervals
}

TEST(Heading, DockHeadingIsUnwrappedNearTheMeasuredHeading) {
  EXPECT_NEAR(internal::unwrap_near(kPi / 2, 2 * kPi + 0.1), kPi / 2 + 2 * kPi, 1e-12);
  EXPECT_NEAR(internal::unwrap_near(kPi / 2, -2.0), kPi / 2 - 2 * kPi, 1e-12);  // -2 rad is nearer -3 pi / 2
  EXPECT_NEAR(internal::unwrap_near(kPi / 2, 0.3), kPi / 2, 1e-12);
  internal::DockingNlp nlp(testing::reference_scenario().problem);
  StateVector<double> x0 = StateVector<double>::Zero(8);
  x0(kHeading) = 4 * kPi;
  nlp.set_initial_state(x0);
  EXPECT_NEAR(nlp.node_target(0, 1)(2), kPi / 2 + 4 * kPi, 1e-12);
  EXPECT_NEAR(nlp.node_target(nlp.layout().intervals() - 1, nlp.layout().degree())(2), kPi / 2 + 4 * kPi, 1e-12);
}

// A dock heading half a turn from the start is ambiguous: the trivial guess takes the branch
// nearest the initial heading, and a warm start keeps the branch its guess ends on, whichever is
// nearer the measured heading now (so that a wobble of the heading does not flip the plan's turn).
TEST(Heading, WarmStartKeepsTheBranchItsGuessEndsOn) {
  Scenario s = testing::reference_scenario();
  s.problem.dock_pose(2) = kPi;
  DockingSolver solver(s.problem, s.solver);
  Eigen::VectorXd x0 = s.initial_state;
  x0(kHeading) = 0.01;  // nearer +pi (3.13 rad away) than -pi (3.15)
  const SolveResult cold = solver.solve(x0);
  ASSERT_TRUE(cold.succeeded()) << cold.detail;
  const int last = static_cast<int>(cold.trajectory.states.rows()) - 1;
  EXPECT_NEAR(cold.trajectory.states(last, kHeading), kPi, 0.05);
  // The same plan turned the other way round: every node's heading less one turn but the first,
  // which is the measured 0.01 rad (a different branch of the same direction).
  InitialGuess other_way;
  other_way.primal = cold.primal;
  const internal::DockingNlp nlp(s.problem);
  const internal::NlpLayout& layout = nlp.layout();
  for (int k = 0; k <= layout.intervals(); ++k)
    for (int j = 0; j <= (k == layout.intervals() ? 0 : layout.degree()); ++j)
      if (k > 0 || j > 0) other_way.primal(layout.state(k, j) + kHeading) -= 2 * kPi;
  const SolveResult warm = solver.solve(x0, other_way);
  ASSERT_TRUE(warm.succeeded()) << warm.detail;
  EXPECT_NEAR(warm.trajectory.states(last, kHeading), -kPi, 0.05) << "the warm start must keep turning its way";
}

// The disturbed plant of issue 9: 0.3 m/s current, plant M 20 % heavier and D 20 % weaker than
// the model's, a 1 s thrust lag, and the noise of DGNSS (0.1 m), a gyrocompass (0.1 deg), GNSS
// Doppler velocity (0.02 m/s), a rate gyro (0.02 deg/s) and azimuth feedback (0.5 deg).
SimulationSettings disturbed(SimulationSettings settings, double current_direction) {
  Disturbances& d = settings.disturbances;
  d.current = 0.3 * Eigen::Vector2d(std::cos(current_direction), std::sin(current_direction));
  d.mass_scale = 1.2;
  d.damping_scale = 0.8;
  d.thrust_time_constant = 1.0;
  d.measurement_noise.resize(8);
  d.measurement_noise << 0.1, 0.1, 0.1 * kPi / 180, 0.02, 0.02, 0.02 * kPi / 180, 0.5 * kPi / 180, 0.5 * kPi / 180;
  d.seed = 3;
  return settings;
}

// RMS position error over the samples from `from` seconds on.
double rms_position_error(const ClosedLoopRun& run, const Eigen::Vector3d& dock, double from) {
  double sum = 0.0;
  int count = 0;
  for (const Sample& sample : run.samples) {
    if (sample.time < from) continue;
    sum += std::pow(std::hypot(sample.state(0) - dock(0), sample.state(1) - dock(1)), 2);
    ++count;
  }
  return count ? std::sqrt(sum / count) : INFINITY;
}

// Holding the berth across a 0.3 m/s current: the plan under the estimated disturbance removes the
// offset that planning without one leaves (measured: 0.09 m and 0.45 m at the end).
TEST(DisturbedClosedLoop, StationKeepingInCurrentIsOffsetFreeWithTheEstimator) {
  Scenario s = testing::reference_scenario();
  Eigen::VectorXd at_berth = Eigen::VectorXd::Zero(8);
  at_berth.head<3>() = s.problem.dock_pose;
  SimulationSettings settings = disturbed(s.simulation, 0.0);  // from the north, across the hull
  settings.time_limit = 1.0;
  settings.dwell_time = 150.0;
  ControllerOptions options = testing::generous_budget(s.controller);
  double rms[2];
  for (const bool estimate : {true, false}) {
    options.estimator.enabled = estimate;
    const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, options, settings, at_berth);
    rms[estimate] = rms_position_error(run, s.problem.dock_pose, 100.0);
    EXPECT_GE(run.summary.min_boundary_distance_m, 0.0);
    if (estimate) {
      // At rest on the berth the estimate is the current's force on the hull (measured: 4 %).
      const Sample& last = run.samples.back();
      const Eigen::Vector2d error = (last.disturbance_estimate - last.disturbance_true).head<2>();
      EXPECT_LT(error.norm(), 0.15 * last.disturbance_true.head<2>().norm())
          << "estimated " << last.disturbance_estimate.transpose() << ", true " << last.disturbance_true.transpose();
    }
    std::printf("station keeping, estimator %s: RMS position error over the last 50 s %.3f m, final b %.0f N %.0f N %.0f N m\n",
                estimate ? "on " : "off", rms[estimate], run.samples.back().disturbance_estimate(0),
                run.samples.back().disturbance_estimate(1), run.samples.back().disturbance_estimate(2));
  }
  EXPECT_LT(rms[true], 0.5 * rms[false]) << "the estimator must remove most of the offset";
  EXPECT_LT(rms[true], 0.2);
}

// The same docking runs with a 150 s dwell, with and without the estimator, the current towards
// each of the four principal directions: the offset the plan without a disturbance model leaves
// at the berth, and how much of it the estimator removes (RMS over the last 60 s of the dwell).
// Over the last 30 s of a 60 s dwell the vessel was still settling and the sums followed rounding
// (measured: 0.726 / 1.609 m with / without, and built with -mavx2 -mfma 0.808 / 1.098 m); over
// the last 60 s of 150 s: 0.661 / 1.675 m, and 0.496 / 1.669 m with -mavx2 -mfma.
TEST(DisturbedClosedLoop, DockingInCurrentEndsCloserWithTheEstimator) {
  const Scenario s = testing::reference_scenario();
  ControllerOptions options = testing::generous_budget(s.controller);
  // The estimator's gain alone: the default berth pull also pulls the offset in (with it, measured
  // over the last 30 s of a 60 s dwell: 0.531 m with the estimator, 0.721 m without, summed over
  // the four directions).
  options.berth_pull_time_constant = 0.0;
  // And without the motion margin: with it the estimator's gain is lost at the berth (measured
  // over the last 30 s of a 60 s dwell, current towards 90 / 270 deg: 0.305 / 0.334 m with the estimator against 0.238 / 0.195 m
  // without; without the margin 0.144 / 0.121 against 0.673 / 0.291). Written up as the next
  // work in docs/benchmarks.md, "Safe at every instant".
  DockingProblem problem = s.problem;
  problem.transcription.motion_margin = false;
  double total[2] = {0.0, 0.0};
  for (int direction = 0; direction < 4; ++direction) {
    SimulationSettings settings = disturbed(s.simulation, direction * kPi / 2);
    settings.dwell_time = 150.0;
    double rms[2];
    for (const bool estimate : {true, false}) {
      options.estimator.enabled = estimate;
      const ClosedLoopRun run = run_closed_loop(problem, s.solver, options, settings, s.initial_state);
      EXPECT_TRUE(run.summary.success) << "towards " << direction * 90 << " deg, estimator " << estimate;
      rms[estimate] = rms_position_error(run, s.problem.dock_pose, run.samples.back().time - 60.0);
      total[estimate] += rms[estimate];
    }
    std::printf("current towards %3d deg: RMS error over the last 60 s of a 150 s dwell %.3f m with the estimator, "
                "%.3f m without\n",
                direction * 90, rms[true], rms[false]);
    // Per direction better (measured: at most 0.70 of it, towards 90 deg; 0.46 with -mavx2 -mfma).
    EXPECT_LT(rms[true], 0.9 * rms[false]) << "towards " << direction * 90 << " deg";
  }
  std::printf("sum over the four: %.3f m with, %.3f m without\n", total[true], total[false]);
  EXPECT_LT(total[true], 0.5 * total[false]);  // measured: 0.39 (0.30 with -mavx2 -mfma)
}

// The reference docking in that current from each of eight directions: docks, settles within the
// criterion for the dwell and keeps the hull inside the region.
class CurrentDirection : public ::testing::TestWithParam<int> {};

TEST_P(CurrentDirection, ReferenceDocksSettlesAndStaysInside) {
  const Scenario s = testing::reference_scenario();
  ControllerOptions options = testing::generous_budget(s.controller);
  const SimulationSettings settings = disturbed(s.simulation, GetParam() * kPi / 4);
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, options, settings, s.initial_state);
  const ClosedLoopSummary& summary = run.summary;
  std::printf("current towards %3d deg: settled %d at %.1f s, final %.3f m %.3f deg, closest %.2f m, %d fallbacks\n",
              GetParam() * 45, summary.settled, summary.time_to_dock_s, summary.final_position_error_m,
              summary.final_heading_error_deg, summary.min_boundary_distance_m, summary.fallbacks);
  EXPECT_TRUE(summary.settled);
  EXPECT_TRUE(summary.success);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
}

INSTANTIATE_TEST_SUITE_P(EightWays, CurrentDirection, ::testing::Range(0, 8),
                         [](const auto& info) { return "towards_" + std::to_string(info.param * 45) + "_deg"; });

// A single thruster failure during the reference docking (early at 10 s, turning at 55 s, on
// the final approach at 80 s; the docking takes 92 s without one): the controller reconfigures and
// docks with what is left, the hull inside the region throughout, and never commands the lost
// thruster after the alarm.
struct Failure {
  int thruster;
  double time;
  ThrusterStatus mode;
};

std::string failure_name(const Failure& f) {
  return northern_clipper().thrusters[f.thruster].name + "_" + to_string(f.mode) + "_at_" +
         std::to_string(static_cast<int>(f.time)) + "_s";
}

class SingleFailure : public ::testing::TestWithParam<Failure> {};

TEST_P(SingleFailure, ReferenceStillDocksInsideTheRegion) {
  const Failure f = GetParam();
  const Scenario s = testing::reference_scenario();
  SimulationSettings settings = s.simulation;
  settings.faults.push_back({f.thruster, f.time, f.mode});
  ControllerOptions options = testing::generous_budget(s.controller);
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, options, settings, s.initial_state);
  const ClosedLoopSummary& summary = run.summary;
  std::printf("thruster %d %s at %.0f s: settled %d at %.1f s, final %.3f m %.2f deg, closest %.2f m, %d fallbacks\n",
              f.thruster, to_string(f.mode), f.time, summary.settled, summary.time_to_dock_s,
              summary.final_position_error_m, summary.final_heading_error_deg, summary.min_boundary_distance_m,
              summary.fallbacks);
  EXPECT_EQ(summary.faults, 1);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0) << "left the region";
  EXPECT_TRUE(summary.settled);
  EXPECT_FALSE(summary.held);
  for (const Sample& sample : run.samples) {
    if (sample.time <= f.time) continue;
    if (f.mode == ThrusterStatus::kLost) EXPECT_EQ(sample.command.forces(f.thruster), 0.0) << "t = " << sample.time;
    if (f.mode == ThrusterStatus::kStuck) {
      EXPECT_EQ(sample.command.azimuth_rates(f.thruster), 0.0) << "t = " << sample.time;
      EXPECT_EQ(sample.state(kFirstAngle + f.thruster), run.samples.back().state(kFirstAngle + f.thruster));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Reference, SingleFailure,
    ::testing::Values(Failure{0, 10, ThrusterStatus::kLost}, Failure{0, 55, ThrusterStatus::kLost},
                      Failure{0, 80, ThrusterStatus::kLost}, Failure{1, 10, ThrusterStatus::kLost},
                      Failure{1, 55, ThrusterStatus::kLost}, Failure{1, 80, ThrusterStatus::kLost},
                      Failure{2, 10, ThrusterStatus::kLost}, Failure{2, 55, ThrusterStatus::kLost},
                      Failure{2, 80, ThrusterStatus::kLost}, Failure{0, 55, ThrusterStatus::kStuck},
                      Failure{1, 55, ThrusterStatus::kStuck}),
    [](const auto& info) { return failure_name(info.param); });

// A thruster lost (or an azimuth stuck) at the worst moment of the reference approach, flown with
// the fault-tolerant configuration (data/reference_path_envelope.json: the path margin and the
// fault envelope). The worst moment is found, not chosen: in the approach flown without a fault,
// the sample at which some vertex of S_b moves towards a face fastest for the room it has left,
// i.e. at which stopping short of the face takes the largest deceleration w^2 / (2 d). Measured:
// at 50 s, the stern running at 7.17 m/s towards the face x = -50 m, 201.6 m from it (0.127 m/s^2
// to stop, the envelope's 0.15 after its reaction time). Each single failure there: docked, S_b
// and the hull inside at every plant sub-step (measured: S_b at least 24.42 m inside, the berth's
// own clearance, in all five). The reference case as stated (data/reference.json) reaches
// 9.97 m/s towards that face 143.5 m from it (0.346 m/s^2) at 42 s, and azimuth 2 lost there leaves
// S_b 0.26 m from the face (`dockmpc dock` of each, docs/benchmarks.md, "Session 35").
struct FailureMode {
  int thruster;
  ThrusterStatus mode;
};

class WorstMomentFailure : public ::testing::TestWithParam<FailureMode> {};

double worst_moment(const ClosedLoopRun& run, const DockingProblem& problem, double* deceleration) {
  const ConvexRegion region = ConvexRegion::from_vertices(problem.region, "region");
  const std::vector<Eigen::Vector2d> boundary = VesselModel(problem.vessel).safety_boundary();
  double worst_time = 0.0;
  *deceleration = 0.0;
  for (const Sample& sample : run.samples) {
    const Eigen::VectorXd& x = sample.state;
    for (const Eigen::Vector2d& b : boundary) {
      const Eigen::Vector2d position = placed(b, x.head<3>());
      // The vertex's velocity: the body velocity plus r x b, turned into the world frame.
      const Eigen::Vector2d velocity =
          to_ned(x(kHeading), Eigen::Vector2d(x(kSurge) - x(kYawRate) * b.y(), x(kSway) + x(kYawRate) * b.x()));
      for (int f = 0; f < region.face_count(); ++f) {
        const Eigen::Vector2d normal = region.normals().row(f).transpose();
        const double towards = normal.dot(velocity), room = region.offsets()(f) - normal.dot(position);
        if (towards <= 0.0) continue;
        const double needed = towards * towards / (2.0 * std::max(room, 1e-3));
        if (needed > *deceleration) *deceleration = needed, worst_time = sample.time;
      }
    }
  }
  return worst_time;
}

TEST_P(WorstMomentFailure, FaultTolerantReferenceKeepsTheHullInside) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/data/reference_path_envelope.json");
  ASSERT_GT(s.problem.transcription.braking_deceleration, 0.0);
  ASSERT_TRUE(s.problem.transcription.path_margin);
  const ControllerOptions options = testing::generous_budget(s.controller);
  const ClosedLoopRun intact = run_closed_loop(s.problem, s.solver, options, s.simulation, s.initial_state);
  ASSERT_TRUE(intact.summary.success);
  double deceleration = 0.0;
  const double moment = worst_moment(intact, s.problem, &deceleration);
  // The envelope's own deceleration bounds what the plan asks of a stop (measured 0.127 m/s^2).
  EXPECT_GT(moment, 0.0);
  EXPECT_LE(deceleration, s.problem.transcription.braking_deceleration);

  const FailureMode f = GetParam();
  SimulationSettings settings = s.simulation;
  settings.faults.push_back({f.thruster, moment, f.mode});
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, options, settings, s.initial_state);
  const ClosedLoopSummary& summary = run.summary;
  std::printf("worst moment %.1f s (%.3f m/s^2 to stop); thruster %d %s there: docked %d at %.1f s, S_b %.3f m, hull %.3f m inside\n",
              moment, deceleration, f.thruster, to_string(f.mode), summary.docked, summary.time_to_dock_s,
              summary.min_boundary_distance_m, summary.min_hull_distance_m);
  EXPECT_EQ(summary.faults, 1);
  EXPECT_TRUE(summary.success);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0) << "S_b left the region";
  EXPECT_GE(summary.min_hull_distance_m, 0.0) << "the hull left the region";
  EXPECT_GE(summary.min_boundary_distance_m, 2.4);  // a tenth of the measured 24.42 m
}

// Without the envelope the same search finds a moment no stop after a failure can be sure of:
// the reference case as stated asks 0.346 m/s^2 at 42 s (measured), more than twice the 0.15 m/s^2
// that the envelope allows for what a single failure leaves (the assertion: twice).
TEST(WorstMoment, TheReferenceAsStatedAsksMoreOfAStopThanAFailureLeaves) {
  const Scenario s = testing::reference_scenario();
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, testing::generous_budget(s.controller), s.simulation, s.initial_state);
  ASSERT_TRUE(run.summary.success);
  double deceleration = 0.0;
  const double moment = worst_moment(run, s.problem, &deceleration);
  std::printf("reference as stated: worst moment %.1f s, %.3f m/s^2 to stop\n", moment, deceleration);
  EXPECT_GT(deceleration, 0.15 * 2.0);
}

INSTANTIATE_TEST_SUITE_P(Reference, WorstMomentFailure,
                         ::testing::Values(FailureMode{0, ThrusterStatus::kLost}, FailureMode{1, ThrusterStatus::kLost},
                                           FailureMode{2, ThrusterStatus::kLost}, FailureMode{0, ThrusterStatus::kStuck},
                                           FailureMode{1, ThrusterStatus::kStuck}),
                         [](const auto& info) {
                           return northern_clipper().thrusters[info.param.thruster].name + "_" + to_string(info.param.mode);
                         });

// Both azimuths lost before getting under way: the tunnel thruster alone cannot bring the vessel
// to the berth. It makes way towards it as long as its plans do (ControllerOptions::hold_progress),
// then the controller says the berth is out of reach and holds it where it is, inside the region
// (measured: from 380.8 m to 95.6 m, held from 577 s, S_b at least 21.7 m inside; before
// making way counted, it held at the start).
TEST(ThrusterFailures, BerthOutOfReachHoldsTheVesselInsideTheRegion) {
  const Scenario s = testing::reference_scenario();
  SimulationSettings settings = s.simulation;
  settings.time_limit = 900.0;
  settings.faults = {{0, 0.0, ThrusterStatus::kLost}, {1, 0.0, ThrusterStatus::kLost}};
  ControllerOptions options = testing::generous_budget(s.controller);
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, options, settings, s.initial_state);
  const ClosedLoopSummary& summary = run.summary;
  EXPECT_FALSE(summary.docked);
  EXPECT_FALSE(summary.success);
  EXPECT_TRUE(summary.held);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
  EXPECT_EQ(summary.fallbacks, 0);
  int first_hold = -1;
  for (int i = 0; i < static_cast<int>(run.samples.size()); ++i)
    if (run.samples[i].holding && first_hold < 0) first_hold = i;
  ASSERT_GE(first_hold, 0);
  for (int i = first_hold; i < static_cast<int>(run.samples.size()); ++i) EXPECT_TRUE(run.samples[i].holding);
  const Eigen::VectorXd& start = run.samples.front().state;
  const Eigen::VectorXd& held = run.samples[first_hold].state;
  const Eigen::VectorXd& end = run.samples.back().state;
  const double start_distance = std::hypot(start(0), start(1));  // the berth is at the origin
  const double held_distance = std::hypot(held(0), held(1));
  std::printf("held from t = %.0f s, %.1f m from the berth (%.1f m at the start): moved %.2f m, heading %.2f deg, in %.0f s\n",
              run.samples[first_hold].time, held_distance, start_distance,
              std::hypot(end(0) - held(0), end(1) - held(1)), (end(2) - held(2)) * 180 / kPi,
              run.samples.back().time - run.samples[first_hold].time);
  EXPECT_LT(held_distance, start_distance - 100.0);  // it made way first: 285.6 m measured
  EXPECT_LT(std::hypot(end(0) - held(0), end(1) - held(1)), 5.0);
  EXPECT_LT(std::hypot(end(3), end(4)), 0.05);
}

// Both azimuths lost at the start, the tunnel alone left, in a 0.1 m/s current towards the north.
ClosedLoopRun tunnel_alone_in_current(const Eigen::Vector3d& start_pose, double time_limit) {
  const Scenario s = testing::reference_scenario();
  SimulationSettings settings = s.simulation;
  settings.time_limit = time_limit;
  settings.faults = {{0, 0.0, ThrusterStatus::kLost}, {1, 0.0, ThrusterStatus::kLost}};
  settings.disturbances.current = Eigen::Vector2d(0.1, 0.0);
  const ControllerOptions options = testing::generous_budget(s.controller);
  EXPECT_TRUE(options.estimator.enabled);
  Eigen::VectorXd start = s.initial_state;
  start.head<3>() = start_pose;
  return run_closed_loop(s.problem, s.solver, options, settings, start);
}

// The same in a current the tunnel alone cannot hold (0.1 m/s towards the north, along the hull
// at the berth's heading): the controller makes way with the estimated current in its model,
// holds where its plans stop making way, and the vessel then drifts, slower than the water,
// inside the region (measured: held from 514 s, 51.0 m off the berth at the end, drifting
// 0.043 m/s over the last 300 s; S_b at least 24.42 m inside, its start's clearance, at every
// plant sub-step). A held vessel that cannot hold still keeps its region: the
// plan under the estimated disturbance keeps the spatial rows.
TEST(ThrusterFailures, HeldInACurrentItCannotHoldTheVesselStaysInside) {
  const ClosedLoopRun run = tunnel_alone_in_current(testing::reference_scenario().initial_state.head<3>(), 900.0);
  const ClosedLoopSummary& summary = run.summary;
  EXPECT_FALSE(summary.docked);
  EXPECT_TRUE(summary.held);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
  EXPECT_GE(summary.min_hull_distance_m, 0.0);
  EXPECT_GE(summary.min_boundary_distance_m, 2.4);  // a tenth of the measured 24.42 m
  const Sample& end = run.samples.back();
  const Sample* before = &run.samples.front();
  for (const Sample& sample : run.samples)
    if (sample.time <= end.time - 300.0) before = &sample;
  ASSERT_TRUE(before->holding);
  const double drift = std::hypot(end.state(0) - before->state(0), end.state(1) - before->state(1)) / (end.time - before->time);
  double first_hold = -1.0;
  for (const Sample& sample : run.samples)
    if (sample.holding && first_hold < 0.0) first_hold = sample.time;
  std::printf("held in a 0.1 m/s current from %.0f s: %.1f m from the berth at the end, drifting %.3f m/s over the last %.0f s, S_b %.2f m inside\n",
              first_hold, std::hypot(end.state(0), end.state(1)), drift, end.time - before->time, summary.min_boundary_distance_m);
  EXPECT_LT(drift, 0.1);  // slower than the water (measured 0.04 m/s)
}

// And where that current carries the vessel straight at a face: the same faults and current from a
// start 38 m off the north-east face, broadside to the current (x = 360 m, y = -100 m, heading
// 90 deg), 1500 s. The tunnel turns and moves the vessel clear before it holds (measured: S_b
// 1.065 m from that face at about 57 s, its closest over every plant sub-step; the hull 4.88 m;
// not docked, held).
TEST(ThrusterFailures, CarriedAtAFaceWithTheTunnelAloneTheVesselStaysInside) {
  const ClosedLoopRun run = tunnel_alone_in_current(Eigen::Vector3d(360.0, -100.0, kPi / 2), 1500.0);
  const ClosedLoopSummary& summary = run.summary;
  std::printf("carried at a face: docked %d, held %d, S_b %.3f m, hull %.3f m inside at the closest\n", summary.docked,
              summary.held, summary.min_boundary_distance_m, summary.min_hull_distance_m);
  EXPECT_TRUE(summary.held);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
  EXPECT_GE(summary.min_hull_distance_m, 0.0);
}

// A berth beyond the horizon is not out of reach: with a 60 s horizon the reference plans cannot
// end at the berth 381 m away, and after azimuth 1 is lost at 5 s the plans that only had to end
// at the berth made the controller hold the vessel at its start (measured: 379.8 m off at 400 s);
// plans that make way towards it (ControllerOptions::hold_progress) count, and it docks (measured:
// 101.1 s, S_b 24.4 m inside).
TEST(ThrusterFailures, AFarBerthBeyondTheHorizonIsNotOutOfReach) {
  Scenario s = testing::reference_scenario();
  s.problem.transcription.horizon = 60.0;
  s.problem.transcription.intervals = 6;
  SimulationSettings settings = s.simulation;
  settings.time_limit = 250.0;
  settings.faults = {{0, 5.0, ThrusterStatus::kLost}};
  ControllerOptions options = testing::generous_budget(s.controller);
  ASSERT_GT(options.hold_progress, 0.0);
  const ClosedLoopSummary summary = run_closed_loop(s.problem, s.solver, options, settings, s.initial_state).summary;
  std::printf("making way counts: docked %d at %.1f s, held %d, S_b %.3f m inside\n", summary.docked,
              summary.time_to_dock_s, summary.held, summary.min_boundary_distance_m);
  EXPECT_FALSE(summary.held);
  EXPECT_TRUE(summary.success);
  EXPECT_LT(summary.time_to_dock_s, 200.0);  // 101.1 s measured
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
  options.hold_progress = 1e9;  // only a plan that ends at the berth reaches it
  const ClosedLoopSummary ends_only = run_closed_loop(s.problem, s.solver, options, settings, s.initial_state).summary;
  std::printf("only plans that end at the berth: held %d, %.1f m off at the end\n", ends_only.held,
              ends_only.final_position_error_m);
  EXPECT_TRUE(ends_only.held);
  EXPECT_FALSE(ends_only.docked);
}

// A recorded fault run with the fault envelope (tests/data/NAME.json), in closed loop with a
// generous budget; its summary printed.
ClosedLoopSummary envelope_fault_run(const std::string& name) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/" + name + ".json");
  EXPECT_GT(s.problem.transcription.braking_deceleration, 0.0);
  EXPECT_GT(s.controller.spatial_backoff, 0.0);
  EXPECT_EQ(s.simulation.faults.size(), 1u);
  const ClosedLoopSummary summary =
      run_closed_loop(s.problem, s.solver, testing::generous_budget(s.controller), s.simulation, s.initial_state).summary;
  std::printf("%s: docked %d at %.1f s, %d tries before holding, held %d, S_b %.3f m inside\n", name.c_str(),
              summary.docked, summary.time_to_dock_s, summary.reach_recoveries, summary.held,
              summary.min_boundary_distance_m);
  return summary;
}

// The reference fault campaign's run 16 with the fault envelope: the plans came to rest in a
// corner of the region from the start, so after azimuth 2 was lost none reached the berth and,
// before the other guesses were tried, the controller held the vessel 202 m from it (then: one
// try, docked at 152.2 s). The corner was the back-off counted twice: the rows kept the stopping
// distance beyond it. With the stop allowed to use it (BrakingEnvelope::room) the plans reach the
// berth from the start (measured: no try, docked at 90.3 s, S_b 1.07 m inside).
TEST(ThrusterFailures, TheEnvelopesCornerWasTheBackOffCountedTwice) {
  const ClosedLoopSummary summary = envelope_fault_run("reference_faults_run16_envelope");
  EXPECT_EQ(summary.reach_recoveries, 0);
  EXPECT_FALSE(summary.held);
  EXPECT_TRUE(summary.success);
  EXPECT_LT(summary.time_to_dock_s, 120.0);  // the double-counted back-off's: 152.2 s
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
}

// Plans that do not reach the berth after a fault are tried from other guesses before the
// controller holds: the path margin and envelope thousand's run 697 (session 28), azimuth 1
// stuck at 5.0 s, 263 m from the berth (measured: 1 try, docked at 105.0 s, S_b 9.97 m inside).
// With both azimuths lost the tries find nothing and the vessel is still held
// (ThrusterFailures.BerthOutOfReachHoldsTheVesselInsideTheRegion).
TEST(ThrusterFailures, PlansThatDoNotReachAfterAFaultAreTriedFromOtherGuessesBeforeHolding) {
  const ClosedLoopSummary summary = envelope_fault_run("reference_faults_run697_path_envelope");
  EXPECT_GE(summary.reach_recoveries, 1);
  EXPECT_LE(summary.reach_recoveries, 5);  // measured: 1
  EXPECT_FALSE(summary.held);
  EXPECT_TRUE(summary.success);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
}

// The reference fault campaign's run 36 with one real-time iteration per sample (advanced step;
// docs/benchmarks.md, session 25): azimuth 1 lost at 12.7 s. The plan prepared before the alarm
// still used it, and one Newton step a sample from there never re-planned: the hull went 332.5 m
// out of the region (docked at 343.3 s). A change of a thruster's status now discards the
// prepared plan, and the warm solves run to convergence until one converges.
TEST(ThrusterFailures, RealTimeIterationsConvergeAgainAfterAFault) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/reference_faults_run36_rti1.json");
  ASSERT_EQ(s.controller.real_time_iterations, 1);
  ASSERT_EQ(s.controller.feedback, FeedbackScheme::kAdvancedStep);
  ASSERT_EQ(s.simulation.faults.size(), 1u);
  const double fault_time = s.simulation.faults[0].time;
  const ClosedLoopRun run =
      run_closed_loop(s.problem, s.solver, testing::generous_budget(s.controller), s.simulation, s.initial_state);
  const ClosedLoopSummary& summary = run.summary;
  // A step's iterations are its preparation's (Controller::step); the solve at the measurement
  // shows in the status (a converged plan flown, not a real-time iterate) and the latency.
  int converged_steps = 0, real_time_steps = 0;
  const Sample* first_after = nullptr;
  for (const Sample& sample : run.samples) {
    if (sample.time <= fault_time) continue;
    if (!first_after) first_after = &sample;
    if (sample.status == ControllerStatus::kRealTimeIterate) ++real_time_steps;
    else if (sample.status == ControllerStatus::kSolved || sample.status == ControllerStatus::kSolvedAcceptably) ++converged_steps;
  }
  ASSERT_NE(first_after, nullptr);
  std::printf("docked %d at %.1f s, S_b %.3f m and the hull %.3f m inside, %d fallbacks; after the fault %d "
              "converged plans flown (the first at %.1f s, feedback latency %.1f ms), then %d real-time iterates\n",
              summary.docked, summary.time_to_dock_s, summary.min_boundary_distance_m, summary.min_hull_distance_m,
              summary.fallbacks, converged_steps, first_after->time, 1e3 * first_after->feedback_latency_s,
              real_time_steps);
  EXPECT_EQ(first_after->status, ControllerStatus::kSolved);
  EXPECT_TRUE(summary.success);
  EXPECT_EQ(summary.fallbacks, 0);
  EXPECT_GE(summary.min_hull_distance_m, 0.0);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);  // measured: 31.965 m
  EXPECT_LE(converged_steps, 5);   // measured: 1
  EXPECT_GE(real_time_steps, 50);  // measured: 100: one step a sample again once converged
}

// Trondheim in current's run 68 with one real-time iteration per sample (advanced step;
// docs/benchmarks.md, session 26): after the disturbance estimate's first updates the shifted
// plan's dynamics rows were off by 2-29 (scaled), one Newton step a sample never closed them,
// and the vessel flew those iterates until no plan could keep S_b inside (1.215 m out). An
// iterate further from the dynamics than real_time_max_violation (1, scaled) now takes more
// Newton steps at its step until it is within. Since each step continues the last one's
// regularisation (session 27) the iterates stay nearer the dynamics and the run keeps S_b
// inside without the rule too (1.530 m); the rule still acts where an iterate is off.
TEST(RealTimeIterations, AnIterateOffTheDynamicsTakesMoreNewtonSteps) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/trondheim_current_run68_rti1.json");
  ASSERT_EQ(s.controller.real_time_iterations, 1);
  ASSERT_EQ(s.controller.feedback, FeedbackScheme::kAdvancedStep);
  const ControllerOptions options = testing::generous_budget(s.controller);
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, options, s.simulation, s.initial_state);
  const ClosedLoopSummary& summary = run.summary;
  int real_time_steps = 0, flagged = 0;
  for (const Sample& sample : run.samples) {
    real_time_steps += sample.status == ControllerStatus::kRealTimeIterate;
    flagged += sample.iterate_corrected;
  }
  std::printf("docked %d at %.1f s, S_b %.3f m inside, %d fallbacks, %d stalls; %d of %d steps corrected their "
              "iterate, %d real-time iterates flown\n",
              summary.docked, summary.time_to_dock_s, summary.min_boundary_distance_m, summary.fallbacks, summary.stalls,
              summary.corrected_iterates, summary.steps, real_time_steps);
  EXPECT_EQ(flagged, summary.corrected_iterates);
  EXPECT_TRUE(summary.success);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);  // measured: 0.958 m
  EXPECT_LT(summary.time_to_dock_s, 400.0);           // measured: 142.6 s (234.6 s with a fresh regularisation every step)
  EXPECT_GE(summary.corrected_iterates, 1);
  // Measured: 13 of 154 steps corrected and 152 real-time iterates flown; the bounds say the
  // correction is the exception and one step a sample the rule.
  EXPECT_LE(summary.corrected_iterates, 60);
  EXPECT_GE(real_time_steps, summary.steps * 9 / 10);

  // Without the rule (a bound no iterate reaches) no step is corrected.
  ControllerOptions without = options;
  without.real_time_max_violation = 1e12;
  const ClosedLoopSummary before = run_closed_loop(s.problem, s.solver, without, s.simulation, s.initial_state).summary;
  std::printf("without the rule: S_b %.3f m inside, %d corrected iterates\n", before.min_boundary_distance_m,
              before.corrected_iterates);
  EXPECT_EQ(before.corrected_iterates, 0);
  EXPECT_TRUE(before.success);  // measured: S_b 1.530 m inside
}

// Trondheim in current's run 48 with one real-time iteration per sample (tests/data/
// trondheim_current_run48_rti1.json): when each step searched its Hessian regularisation afresh
// (1e-4, 1e-2, 1), near the berth every step took 1 where the Hessian needed far less, each
// Newton step was a short gradient step, and the plan crept the last 15 m from 135 s to 390 s:
// docked at 406.8 s, where the converged loop docks at 168.2 s. Each step now continues the last
// one's regularisation, as the iterations of one solve do.
TEST(RealTimeIterations, EachStepContinuesTheLastRegularisation) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/trondheim_current_run48_rti1.json");
  ASSERT_EQ(s.controller.real_time_iterations, 1);
  const ControllerOptions options = testing::generous_budget(s.controller);
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, options, s.simulation, s.initial_state);
  const ClosedLoopSummary& summary = run.summary;
  int real_time_steps = 0;
  for (const Sample& sample : run.samples) real_time_steps += sample.status == ControllerStatus::kRealTimeIterate;
  std::printf("docked %d at %.1f s, S_b %.3f m inside, %d corrected iterates, %d of %d steps real-time\n", summary.docked,
              summary.time_to_dock_s, summary.min_boundary_distance_m, summary.corrected_iterates, real_time_steps,
              summary.steps);
  EXPECT_TRUE(summary.success);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);  // measured: 1.988 m
  // Measured: 168.7 s; a bound halfway to the 406.8 s of a fresh search every step.
  EXPECT_LT(summary.time_to_dock_s, 260.0);
  EXPECT_GE(real_time_steps, summary.steps - 10);  // measured: 177 of 180 (3 corrected)
}

// Trondheim in current's run 25 with one real-time iteration per sample (tests/data/
// trondheim_current_run25_rti1.json): after the estimator's first updates and on the approach
// the fraction to the boundary cut the one Newton step a sample to 0.0007-0.04, and with every
// step flown as cut (real_time_short_step 0) the vessel docks at 305.9 s, where the converged
// loop docks at 217.2 s. With real_time_short_step 1 (an option) a step not taken in full
// takes one more round.
TEST(RealTimeIterations, AStepCutShortTakesOneMoreRound) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/trondheim_current_run25_rti1.json");
  ASSERT_EQ(s.controller.real_time_iterations, 1);
  ASSERT_EQ(s.controller.real_time_short_step, 0.0);  // the default: off
  ControllerOptions options = testing::generous_budget(s.controller);
  options.real_time_short_step = 1.0;
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, options, s.simulation, s.initial_state);
  int two_step = 0, real_time_steps = 0;
  for (const Sample& sample : run.samples) {
    real_time_steps += sample.status == ControllerStatus::kRealTimeIterate;
    two_step += sample.status == ControllerStatus::kRealTimeIterate && !sample.iterate_corrected && sample.iterations == 2;
  }
  ControllerOptions never = options;
  never.real_time_short_step = 0.0;
  const ClosedLoopSummary flown = run_closed_loop(s.problem, s.solver, never, s.simulation, s.initial_state).summary;
  std::printf("docked %d at %.1f s (every step flown as cut: %.1f s), S_b %.3f m inside; %d of %d real-time steps "
              "took a second round\n",
              run.summary.docked, run.summary.time_to_dock_s, flown.time_to_dock_s, run.summary.min_boundary_distance_m,
              two_step, real_time_steps);
  EXPECT_TRUE(run.summary.success);
  EXPECT_GE(run.summary.min_boundary_distance_m, 0.0);  // measured: 2.015 m
  EXPECT_GE(two_step, 1);
  // Measured: 243.7 s against 305.9 s; the converged loop 217.2 s.
  EXPECT_LT(run.summary.time_to_dock_s, flown.time_to_dock_s - 20.0);
}

INSTANTIATE_TEST_SUITE_P(Backends, ClosedLoop, ::testing::Values(SolverBackend::kRiccati, SolverBackend::kIpopt),
                         [](const auto& info) { return std::string(to_string(info.param)); });

}  // namespace
}  // namespace dockmpc

namespace dockmpc {
namespace {

// Run 29 of the trondheim_current campaign (tests/data/trondheim_current_run29.json, as drawn:
// 0.01 m/s current, M +2 %, D +4 %, 0.73 s thrust lag, sensor noise): the plant ran astern at
// 0.52-0.55 m/s against the 0.5 m/s limit, the first interval's bounds made each NLP infeasible,
// and 40 of its 308 steps fell back after up to 117 iterations. With the first interval
// admitting the initial state: one fallback.
TEST(CampaignRegression, TrondheimInCurrentPlansPastAMeasuredSpeedBeyondItsLimit) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/trondheim_current_run29.json");
  const ClosedLoopRun run =
      run_closed_loop(s.problem, s.solver, s.controller, s.simulation, s.initial_state);
  EXPECT_TRUE(run.summary.success);
  EXPECT_LE(run.summary.fallbacks, 3) << "of " << run.summary.steps << " steps";
  EXPECT_GE(run.summary.min_hull_distance_m, 0.0);
}

}  // namespace
}  // namespace dockmpc
