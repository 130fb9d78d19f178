// The braking safe stop (src/braking_stop.hpp): what it commands, and what it does for a vessel
// whose every solve fails at speed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "braking_stop.hpp"
#include "command_limits.hpp"
#include "dockmpc/controller.hpp"
#include "dockmpc/simulator.hpp"
#include "nlp_fixtures.hpp"
#include "prediction.hpp"

namespace dockmpc {
namespace {

Eigen::Vector3d thrust_of(const VesselModel& model, const Eigen::VectorXd& state, const Command& command) {
  return model.thrust(state, internal::control_of(model, command));
}

// Over random states and every single fault: the forces and rates are within their limits
// (what command_limits.hpp would apply leaves them as they are), the thrust never feeds power
// into the motion, a lost thruster pushes nothing and a stuck azimuth does not turn, and at rest
// the command is zero.
TEST(BrakingStop, NeverPushesWithTheMotionAndKeepsEveryLimit) {
  const VesselModel model(northern_clipper());
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int n = model.thruster_count();
  int braking = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Eigen::VectorXd state = Eigen::VectorXd::Zero(model.state_size());
    state(kNorth) = 100.0 * unit(random);
    state(kEast) = 100.0 * unit(random);
    state(kHeading) = 3.0 * unit(random);
    state(kSurge) = 6.0 * unit(random);
    state(kSway) = 2.0 * unit(random);
    state(kYawRate) = 0.05 * unit(random);
    for (int a = 0; a < model.azimuth_count(); ++a) state(6 + a) = 3.0 * unit(random);
    std::vector<ThrusterStatus> status(n, ThrusterStatus::kWorking);
    const int fault = trial % (2 * n + 1) - 1;  // none, then each thruster lost, then each stuck
    if (fault >= 0) status[fault % n] = fault < n ? ThrusterStatus::kLost : ThrusterStatus::kStuck;
    const Command command = internal::braking_command(model, status, state);
    ASSERT_EQ(command.forces.size(), n);
    ASSERT_EQ(command.azimuth_rates.size(), model.azimuth_count());
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(command.forces(i), internal::applied_force(model, i, command.forces(i), status[i])) << trial;
      if (status[i] == ThrusterStatus::kLost) EXPECT_EQ(command.forces(i), 0.0);
    }
    for (int a = 0; a < model.azimuth_count(); ++a) {
      const ThrusterStatus s = status[model.azimuth_thruster(a)];
      EXPECT_EQ(command.azimuth_rates(a), internal::applied_rate(model, a, command.azimuth_rates(a), s)) << trial;
      if (s != ThrusterStatus::kWorking) EXPECT_EQ(command.azimuth_rates(a), 0.0);
    }
    const Eigen::Vector3d velocity = state.segment<3>(kSurge);
    const double power = thrust_of(model, state, command).dot(velocity);
    // The bound is exact (braking_stop.hpp); the slack is the rounding of the least squares.
    EXPECT_LE(power, 1e-6 * command.forces.norm() * velocity.norm()) << trial;
    if (power < 0.0) ++braking;
  }
  // Most random states leave some thruster able to push against the motion at its present angle.
  EXPECT_GT(braking, 1800);
  std::printf("braking in %d of 2000 random states\n", braking);

  Eigen::VectorXd rest = Eigen::VectorXd::Zero(model.state_size());
  const Command at_rest = internal::braking_command(model, std::vector<ThrusterStatus>(n, ThrusterStatus::kWorking), rest);
  EXPECT_EQ(at_rest.forces.norm(), 0.0);
  EXPECT_EQ(at_rest.azimuth_rates.norm(), 0.0);
  rest(kSurge) = std::numeric_limits<double>::quiet_NaN();
  const Command garbage = internal::braking_command(model, std::vector<ThrusterStatus>(n, ThrusterStatus::kWorking), rest);
  EXPECT_EQ(garbage.forces.norm(), 0.0);
  EXPECT_EQ(garbage.azimuth_rates.norm(), 0.0);
}

// The reference approach at 35 s (about 10 m/s), then every solve fails (a one-iteration limit)
// and the controller gives up at once (max_consecutive_failures 0): braking against the motion
// stops the vessel in a fraction of the distance it coasts with the thrusters idle.
TEST(BrakingStop, StopsTheVesselInAShorterDistanceThanCoasting) {
  const Scenario s = testing::reference_scenario();
  auto run = [&](SafeStop safe_stop, double& distance, double& final_speed) {
    ControllerOptions options = testing::generous_budget(s.controller);
    options.max_consecutive_failures = 0;
    options.safe_stop = safe_stop;
    Controller controller(s.problem, s.solver, options);
    PlantSimulator plant(s.problem.vessel, {});
    plant.reset(s.initial_state);
    double time = 0.0;
    for (; time < 35.0; time += 1.0) plant.advance(controller.step(time, plant.state()).command, 1.0);
    controller.set_iteration_limit(1);
    const Eigen::Vector2d from = plant.state().head<2>();
    distance = 0.0;
    Eigen::Vector2d last = from;
    for (int step = 0; step < 120; ++step, time += 1.0) {
      const ControllerOutput output = controller.step(time, plant.state());
      EXPECT_EQ(output.status, ControllerStatus::kSafeStop) << step;
      plant.advance(output.command, 1.0);
      distance += (plant.state().head<2>() - last).norm();
      last = plant.state().head<2>();
    }
    final_speed = plant.state().segment<2>(kSurge).norm();
    return from;
  };
  double braked = 0.0, coasted = 0.0, braked_speed = 0.0, coasted_speed = 0.0;
  run(SafeStop::kBrake, braked, braked_speed);
  run(SafeStop::kZeroThrust, coasted, coasted_speed);
  std::printf("in 120 s after giving up at 35 s: braking %.1f m (then %.3f m/s), coasting %.1f m (then %.3f m/s)\n", braked,
              braked_speed, coasted, coasted_speed);
  EXPECT_LT(braked, 0.5 * coasted);
  EXPECT_LT(braked_speed, coasted_speed);
}

}  // namespace
}  // namespace dockmpc
