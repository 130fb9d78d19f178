#include "dockmpc/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace dockmpc {
namespace {

Command idle(const VesselModel& model) {
  return {Eigen::VectorXd::Zero(model.thruster_count()), Eigen::VectorXd::Zero(model.azimuth_count())};
}

TEST(PlantSimulator, SurgeDecaysExponentiallyWithoutThrust) {
  const VesselParameters vessel = northern_clipper();
  PlantSimulator plant(vessel, Disturbances{});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(8);
  x(kSurge) = 2.0;
  plant.reset(x);
  plant.advance(idle(plant.model()), 20.0);
  // Surge is decoupled in M and D: u(t) = u0 exp(-D11 / M11 t), x(t) = u0 M11 / D11 (1 - exp(...)).
  const double rate = vessel.damping(0, 0) / vessel.mass(0, 0);
  EXPECT_NEAR(plant.state()(kSurge), 2.0 * std::exp(-rate * 20.0), 1e-9);
  EXPECT_NEAR(plant.state()(kNorth), 2.0 / rate * (1.0 - std::exp(-rate * 20.0)), 1e-7);
  EXPECT_NEAR(plant.time(), 20.0, 1e-12);
}

TEST(PlantSimulator, AzimuthsFollowRatesWithinTheirLimits) {
  const VesselParameters vessel = northern_clipper();
  PlantSimulator plant(vessel, Disturbances{});
  plant.reset(Eigen::VectorXd::Zero(8));
  Command command = idle(plant.model());
  command.azimuth_rates << 1.0, -0.1;  // the first beyond the 12 deg/s limit
  plant.advance(command, 2.0);
  EXPECT_NEAR(plant.state()(kFirstAngle), 2.0 * vessel.thrusters[0].max_rate, 1e-12);
  EXPECT_NEAR(plant.state()(kFirstAngle + 1), -0.2, 1e-12);
  plant.advance(command, 30.0);  // runs into the +170 deg stop and stays there
  EXPECT_NEAR(plant.state()(kFirstAngle), vessel.thrusters[0].max_angle, 1e-9);
}

TEST(PlantSimulator, ForcesAreClippedAndLagged) {
  const VesselParameters vessel = northern_clipper();
  Disturbances disturbances;
  disturbances.thrust_time_constant = 2.0;
  PlantSimulator plant(vessel, disturbances);
  plant.reset(Eigen::VectorXd::Zero(8));
  Command command = idle(plant.model());
  command.forces << 1e9, -1e5, 0.0;
  plant.advance(command, 2.0);
  EXPECT_NEAR(plant.applied_forces()(0), vessel.thrusters[0].max_force * (1.0 - std::exp(-1.0)), 1.0);
  EXPECT_NEAR(plant.applied_forces()(1), 0.0, 1e-9);  // azimuth thrust is never negative
}

TEST(PlantSimulator, CurrentCarriesAnIdleVesselAlong) {
  Disturbances disturbances;
  disturbances.current = Eigen::Vector2d(0.0, 0.2);
  PlantSimulator plant(northern_clipper(), disturbances);
  plant.reset(Eigen::VectorXd::Zero(8));
  plant.advance(idle(plant.model()), 3000.0);
  // Drifting with the water: speed over ground 0.2 m/s; the sway-yaw coupling of D turns the hull
  // a little, so a small northward component remains.
  EXPECT_NEAR(std::hypot(plant.state()(kSurge), plant.state()(kSway)), 0.2, 1e-3);
  EXPECT_NEAR(plant.state()(kEast), 0.2 * 3000.0, 0.2 * 3000.0 * 0.05);
  EXPECT_LT(std::abs(plant.state()(kNorth)), 0.01 * plant.state()(kEast));
}

TEST(PlantSimulator, NoiseIsSeededAndRejectsBadSettings) {
  Disturbances disturbances;
  disturbances.measurement_noise = Eigen::VectorXd::Constant(8, 0.1);
  disturbances.seed = 42;
  PlantSimulator a(northern_clipper(), disturbances), b(northern_clipper(), disturbances);
  a.reset(Eigen::VectorXd::Zero(8));
  b.reset(Eigen::VectorXd::Zero(8));
  const Eigen::VectorXd first = a.measure();
  EXPECT_EQ(first, b.measure());
  EXPECT_GT(first.norm(), 0.0);
  disturbances.mass_scale = -1.0;
  EXPECT_THROW(PlantSimulator(northern_clipper(), disturbances), std::invalid_argument);
}

}  // namespace
}  // namespace dockmpc
