// The controller under hostile input: whatever the measurement, the time or the solver does,
// step() returns a status and a command within every thruster limit, and never throws.
#include <gtest/gtest.h>

#include <utility>

#include <cmath>
#include <limits>

#include "dockmpc/controller.hpp"
#include "dockmpc/scenario.hpp"
#include "dockmpc/simulator.hpp"
#include "nlp_fixtures.hpp"
#include "prediction.hpp"

namespace dockmpc {
namespace {

// A controller never throws into its caller's loop: step and feedback are noexcept, so the tests
// below check statuses and commands, not exceptions.
static_assert(noexcept(std::declval<Controller&>().step(0.0, std::declval<const Eigen::VectorXd&>())));
static_assert(noexcept(std::declval<Controller&>().feedback(0.0, std::declval<const Eigen::VectorXd&>())));

// Every force within its thruster's limits, every rate within its azimuth's, all finite.
void expect_within_limits(const Scenario& s, const Command& command, const std::string& context) {
  const VesselModel model(s.problem.vessel);
  ASSERT_EQ(command.forces.size(), model.thruster_count()) << context;
  ASSERT_EQ(command.azimuth_rates.size(), model.azimuth_count()) << context;
  for (int i = 0; i < model.thruster_count(); ++i) {
    const Thruster& t = s.problem.vessel.thrusters[i];
    EXPECT_TRUE(std::isfinite(command.forces(i))) << context;
    EXPECT_GE(command.forces(i), t.min_force) << context << ", thruster " << i;
    EXPECT_LE(command.forces(i), t.max_force) << context << ", thruster " << i;
  }
  for (int a = 0; a < model.azimuth_count(); ++a) {
    const Thruster& t = s.problem.vessel.thrusters[model.azimuth_thruster(a)];
    EXPECT_TRUE(std::isfinite(command.azimuth_rates(a))) << context;
    EXPECT_LE(std::abs(command.azimuth_rates(a)), t.max_rate) << context << ", azimuth " << a;
  }
}

bool solved(ControllerStatus status) {
  return status == ControllerStatus::kSolved || status == ControllerStatus::kSolvedAcceptably;
}

// A controller that has flown the reference case for a few samples, and its plant.
struct Flying {
  Scenario s = testing::reference_scenario();
  Controller controller{s.problem, s.solver, testing::generous_budget(s.controller)};
  PlantSimulator plant{s.problem.vessel, {}};
  double time = 0.0;
  ControllerOutput last;
  explicit Flying(int samples = 3) {
    plant.reset(s.initial_state);
    for (int i = 0; i < samples; ++i) advance();
  }
  void advance() {
    last = controller.step(time, plant.state());
    plant.advance(last.command, 1.0);
    time += 1.0;
  }
};

TEST(HostileInput, NonFiniteValueInAnyComponentIsRejectedWithASafeCommand) {
  Flying f;
  ASSERT_TRUE(solved(f.last.status));
  const double values[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()};
  for (int i = 0; i < f.plant.state().size(); ++i) {
    for (double value : values) {
      Eigen::VectorXd measurement = f.plant.state();
      measurement(i) = value;
      ControllerOutput output;
      output = f.controller.step(f.time, measurement);
      const std::string context = "component " + std::to_string(i) + " = " + std::to_string(value);
      EXPECT_EQ(output.status, ControllerStatus::kInvalidMeasurement) << context;
      expect_within_limits(f.s, output.command, context);
    }
  }
  for (double value : values) {
    const ControllerOutput output = f.controller.step(value, f.plant.state());
    EXPECT_EQ(output.status, ControllerStatus::kInvalidMeasurement) << "time " << value;
    expect_within_limits(f.s, output.command, "time " + std::to_string(value));
  }
  // More bad samples in a row than max_consecutive_failures: the safe stop, zero command.
  Eigen::VectorXd measurement = f.plant.state();
  measurement(kSurge) = std::numeric_limits<double>::quiet_NaN();
  ControllerOutput output;
  for (int i = 0; i <= f.s.controller.max_consecutive_failures; ++i) output = f.controller.step(f.time, measurement);
  EXPECT_EQ(output.command.forces.norm(), 0.0);
  EXPECT_EQ(output.command.azimuth_rates.norm(), 0.0);
  // A good measurement afterwards: back to solving.
  output = f.controller.step(f.time, f.plant.state());
  EXPECT_TRUE(solved(output.status)) << to_string(output.status);
}

TEST(HostileInput, TimeGoingBackwardsIsAStaleMeasurement) {
  Flying f;
  const ControllerOutput output = f.controller.step(f.time - 2.5, f.plant.state());
  EXPECT_EQ(output.status, ControllerStatus::kInvalidMeasurement);
  expect_within_limits(f.s, output.command, "time backwards");
  // Time moving on again: solved, and the plan continues.
  f.advance();
  EXPECT_TRUE(solved(f.last.status)) << to_string(f.last.status);
  expect_within_limits(f.s, f.last.command, "after time backwards");
}

TEST(HostileInput, TimeJumpingAnHourStartsAFreshPlan) {
  Flying f;
  f.time += 3600.0;  // far beyond the 300 s horizon: the previous plan says nothing about now
  f.advance();
  EXPECT_TRUE(solved(f.last.status)) << to_string(f.last.status);
  EXPECT_DOUBLE_EQ(f.last.plan_start_time, f.time - 1.0);
  expect_within_limits(f.s, f.last.command, "an hour later");
  f.advance();
  EXPECT_TRUE(solved(f.last.status)) << to_string(f.last.status);
}

TEST(HostileInput, StateFarOutsideTheRegionGetsAStatusAndALimitedCommand) {
  Flying f;
  Eigen::VectorXd far = f.plant.state();
  far(kNorth) += 5000.0;  // 5 km beyond the region's northern face
  ControllerOutput output;
  output = f.controller.step(f.time, far);
  expect_within_limits(f.s, output.command, "5 km outside");
  // 5 km of slack at every node is no plan the solver accepts within its budget (measured: the
  // fallback): the previous plan's command, within the limits, and the status that says so.
  std::printf("5 km outside: %s\n", to_string(output.status));
  EXPECT_EQ(output.status, ControllerStatus::kFallback) << to_string(output.status);
}

TEST(HostileInput, HeadingOfAMillionRadiansPlansAsItsWrappedHeading) {
  const Scenario s = testing::reference_scenario();
  ControllerOptions options = testing::generous_budget(s.controller);
  options.estimator.enabled = false;  // compare the plans from the very same state
  Controller wound(s.problem, s.solver, options), wrapped(s.problem, s.solver, options);
  Eigen::VectorXd x = s.initial_state;
  x(kHeading) = 1e6;
  ControllerOutput a;
  a = wound.step(0.0, x);
  x(kHeading) = std::remainder(1e6, 2.0 * std::numbers::pi);
  const ControllerOutput b = wrapped.step(0.0, x);
  ASSERT_TRUE(solved(a.status)) << to_string(a.status);
  ASSERT_TRUE(solved(b.status));
  expect_within_limits(s, a.command, "heading 1e6 rad");
  const VesselModel model(s.problem.vessel);
  for (int i = 0; i < model.thruster_count(); ++i)
    EXPECT_NEAR(a.command.forces(i), b.command.forces(i), 1e-3 * s.problem.vessel.thrusters[i].max_force) << i;
  for (int r = 0; r < model.azimuth_count(); ++r)
    EXPECT_NEAR(a.command.azimuth_rates(r), b.command.azimuth_rates(r), 1e-3) << r;
  // And with the estimator, which must wrap its heading innovation too.
  Controller estimating(s.problem, s.solver, testing::generous_budget(s.controller));
  x(kHeading) = 1e6;
  const ControllerOutput c = estimating.step(0.0, x);
  EXPECT_TRUE(solved(c.status)) << to_string(c.status);
  x(kHeading) = 1e6 + 0.001;
  const ControllerOutput d = estimating.step(1.0, x);
  EXPECT_TRUE(solved(d.status)) << to_string(d.status);
  expect_within_limits(s, d.command, "heading 1e6 rad, estimator");
}

// A measured speed a little beyond a limit (noise, thrust lag or current carry the plant past
// what the plan kept): both backends still plan, and the plan is back within the limits from
// the second interval on (the first interval's nodes admit the initial state's values only).
// The closed-loop regression of the campaign run that found it is in closed_loop_test.
TEST(HostileInput, MeasuredSpeedBeyondItsLimitStillPlans) {
  for (SolverBackend backend : {SolverBackend::kRiccati, SolverBackend::kIpopt}) {
    Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/data/trondheim.json");
    s.solver.backend = backend;
    ControllerOptions options = testing::generous_budget(s.controller);
    options.estimator.enabled = false;  // plan from exactly this state
    Controller controller(s.problem, s.solver, options);
    const char* name = backend == SolverBackend::kRiccati ? "riccati" : "ipopt";
    ASSERT_TRUE(solved(controller.step(0.0, s.initial_state).status)) << name;
    // A warm step 9 s on, from a state beyond two limits.
    const double time = 9.0;
    const Trajectory& first = controller.plan();
    int row = 0;
    while (row + 1 < first.time.size() && first.time(row + 1) <= time) ++row;
    Eigen::VectorXd x = first.states.row(row).transpose();
    x(kSurge) = -(s.problem.astern_limit + 0.03);      // astern, 0.03 m/s beyond its limit
    x(kSway) = -(s.problem.velocity_limit(1) + 0.02);  // sideways, 0.02 m/s beyond
    const ControllerOutput output = controller.step(time, x);
    ASSERT_TRUE(solved(output.status)) << name << ": " << output.solver_status;
    expect_within_limits(s, output.command, name);
    // The plan from that state, solved cold: back within the limits after the first interval
    // (where the bounds admit the initial state's values).
    DockingSolver solver(s.problem, s.solver);
    const SolveResult plan = solver.solve(x);
    ASSERT_TRUE(plan.succeeded()) << name << ": " << plan.detail;
    const double first_interval =
        plan.first_interval_s > 0.0 ? plan.first_interval_s : s.problem.transcription.horizon / s.problem.transcription.intervals;
    int checked = 0;
    for (int row = 0; row < plan.trajectory.time.size(); ++row) {
      if (plan.trajectory.time(row) < first_interval + 1e-6) continue;
      EXPECT_GE(plan.trajectory.states(row, kSurge), -s.problem.astern_limit - 1e-6) << name << " t " << plan.trajectory.time(row);
      EXPECT_GE(plan.trajectory.states(row, kSway), -s.problem.velocity_limit(1) - 1e-6) << name << " t " << plan.trajectory.time(row);
      ++checked;
    }
    EXPECT_GT(checked, 100) << name;
  }
}

// Ipopt failing at every step (its iteration limit cut to one): the fallback flies the last
// plan, then the safe stop; the commands stay within the limits and nothing throws.
TEST(HostileInput, IpoptFailingAtEveryStepFallsBackThenStopsSafely) {
  Scenario s = testing::reference_scenario();
  s.solver.backend = SolverBackend::kIpopt;
  Controller controller(s.problem, s.solver, testing::generous_budget(s.controller));
  PlantSimulator plant(s.problem.vessel, {});
  plant.reset(s.initial_state);
  ControllerOutput output = controller.step(0.0, plant.state());
  ASSERT_TRUE(solved(output.status));
  controller.set_iteration_limit(1);
  const int failures = s.controller.max_consecutive_failures;
  for (int step = 1; step <= failures + 3; ++step) {
    plant.advance(output.command, 1.0);
    output = controller.step(step, plant.state());
    EXPECT_FALSE(output.solver_status.empty());
    expect_within_limits(s, output.command, "step " + std::to_string(step));
    if (step <= failures) {
      EXPECT_EQ(output.status, ControllerStatus::kFallback) << step;
    } else {
      // The braking safe stop (the default): the thrust pushes against the motion, never with it.
      EXPECT_EQ(output.status, ControllerStatus::kSafeStop) << step;
      const VesselModel model(s.problem.vessel);
      const Eigen::Vector3d thrust = model.thrust(plant.state(), internal::control_of(model, output.command));
      EXPECT_LT(thrust.dot(plant.state().segment<3>(kSurge)), 0.0) << step;
    }
  }
  // From the very first step: no plan at all, the safe stop at once.
  Controller never(s.problem, s.solver, testing::generous_budget(s.controller));
  never.set_iteration_limit(1);
  output = never.step(0.0, s.initial_state);
  EXPECT_EQ(output.status, ControllerStatus::kSafeStop);
  EXPECT_EQ(output.command.forces.norm(), 0.0);
  EXPECT_EQ(output.command.azimuth_rates.norm(), 0.0);
}

// Regions from land that cannot be had: a corridor through a dam, a sensed region before any
// scan. The controller returns the safe stop (no plan yet), never throws; with a scan it plans.
TEST(HostileInput, NoRegionFromTheLandGivesTheSafeStop) {
  Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/data/pier.json");
  s.problem.land.push_back({"dam", {{250, -320}, {270, -320}, {270, 320}, {250, 320}}});
  Controller dammed(s.problem, s.solver, testing::generous_budget(s.controller));
  ControllerOutput output;
  // No corridor through the dam: the vessel is held in a region grown around its own S_b.
  output = dammed.step(0.0, s.initial_state);
  EXPECT_TRUE(solved(output.status)) << to_string(output.status);
  EXPECT_EQ(dammed.corridor(), nullptr);
  EXPECT_NE(dammed.corridor_error().find("no corridor: no path"), std::string::npos) << dammed.corridor_error();
  ASSERT_NE(dammed.current_region(), nullptr);
  EXPECT_FALSE(touches_land(s.problem.land, dammed.current_region()->vertices()));
  // And no region at all (S_b already over the quay): the safe stop.
  Eigen::VectorXd on_the_quay = s.initial_state;
  on_the_quay(kNorth) = 100.0;  // on the pier
  on_the_quay(kEast) = 0.0;
  Controller stranded(s.problem, s.solver, testing::generous_budget(s.controller));
  output = stranded.step(0.0, on_the_quay);
  EXPECT_EQ(output.status, ControllerStatus::kSafeStop);
  EXPECT_EQ(output.command.forces.norm(), 0.0);
  EXPECT_EQ(stranded.current_region(), nullptr);

  Scenario t = load_scenario(DOCKMPC_SOURCE_DIR "/data/trondheim.json");
  use_regions(t, RegionSource::kSensed);
  Controller sensing(t.problem, t.solver, testing::generous_budget(t.controller));
  output = sensing.step(0.0, t.initial_state);
  EXPECT_EQ(output.status, ControllerStatus::kSafeStop) << "no scan yet";
  EXPECT_EQ(sensing.current_region(), nullptr);
  PlantSimulator plant(t.problem.vessel, {});
  plant.reset(t.initial_state);
  RangeScan scan;
  plant.scan(t.problem.land, t.simulation.sensor, scan);
  sensing.set_range_scan(scan);
  output = sensing.step(1.0, t.initial_state);
  EXPECT_TRUE(solved(output.status)) << to_string(output.status);
  ASSERT_NE(sensing.current_region(), nullptr);
  EXPECT_FALSE(touches_land(t.problem.land, sensing.current_region()->vertices()));
}

}  // namespace
}  // namespace dockmpc
