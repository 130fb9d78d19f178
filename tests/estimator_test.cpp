// The disturbance estimator on the simulated plant (include/dockmpc/estimator.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <Eigen/Eigenvalues>
#include <numbers>

#include "dockmpc/estimator.hpp"
#include "dockmpc/simulator.hpp"
#include "prediction.hpp"

namespace dockmpc {
namespace {

// The noise of the sensors the estimator's defaults describe: DGNSS position, gyrocompass
// heading, GNSS Doppler velocity, rate gyro, azimuth angle feedback.
Eigen::VectorXd realistic_noise() {
  Eigen::VectorXd noise(8);
  noise << 0.1, 0.1, 0.1 * std::numbers::pi / 180, 0.02, 0.02, 0.02 * std::numbers::pi / 180, 0.5 * std::numbers::pi / 180,
      0.5 * std::numbers::pi / 180;
  return noise;
}

// A plant that is the estimator's model under a constant bias b (NED force and yaw moment), with
// noisy measurements, thrusters holding a constant command while the vessel turns: from b = 0 the
// estimate must reach b, the state estimate must beat the raw measurement, and the covariance
// must stay bounded and positive definite.
TEST(DisturbanceEstimator, ConvergesToAConstantForceBiasFromAWrongStart) {
  const VesselParameters vessel = northern_clipper();
  const VesselModel model(vessel);
  const Eigen::Vector3d bias(6e4, -4e4, 1.5e6);
  Disturbances noise_only;
  noise_only.measurement_noise = realistic_noise();
  PlantSimulator sensor(vessel, noise_only);  // only its measure(), on the states set below
  DisturbanceEstimator estimator(vessel, EstimatorOptions{});
  Command command;
  command.forces = Eigen::Vector3d(1e5, 1.2e5, -4e4);
  command.azimuth_rates = Eigen::Vector2d::Zero();
  StateVector<double> x = StateVector<double>::Zero(8);
  x(kHeading) = 0.4;
  ControlVector<double> u(5);
  u << command.forces, command.azimuth_rates;
  double largest_variance = 0.0, largest_error = 0.0, estimate_error = 0.0, measurement_error = 0.0;
  for (int step = 0; step <= 400; ++step) {
    sensor.reset(Eigen::VectorXd(x), step);
    const Eigen::VectorXd measured = sensor.measure();
    ASSERT_TRUE(estimator.update(step, measured, command));
    largest_variance = std::max(largest_variance, estimator.covariance().diagonal().head(8).maxCoeff());
    if (step >= 300) {
      const Eigen::Vector3d error = estimator.disturbance() - bias;
      largest_error = std::max(largest_error, error.head<2>().norm() / bias.head<2>().norm());
      EXPECT_LT(std::abs(error(2)), 0.2 * std::abs(bias(2))) << "t = " << step;
      estimate_error += (estimator.state() - Eigen::VectorXd(x)).head<2>().squaredNorm();
      measurement_error += (measured - Eigen::VectorXd(x)).head<2>().squaredNorm();
    }
    x = internal::predict_state(model, x, u, 1.0, bias);
  }
  std::printf("force bias within %.1f %% over the last 100 s; position error %.3f m (measured %.3f m); "
              "largest state variance %.3g\n",
              100 * largest_error, std::sqrt(estimate_error / 101), std::sqrt(measurement_error / 101), largest_variance);
  EXPECT_LT(largest_error, 0.1);  // from 100 % at the start; measured 8.6 %
  EXPECT_LT(estimate_error, 0.5 * measurement_error) << "the filter must beat the raw position fix";
  // Bounded: no state variance grows past the largest measurement variance (0.1 m squared).
  EXPECT_LT(largest_variance, 0.011);
  const Eigen::MatrixXd& p = estimator.covariance();
  EXPECT_LT((p - p.transpose()).norm(), 1e-9 * p.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(p).eigenvalues().minCoeff(), 0.0);
}

TEST(DisturbanceEstimator, RejectsBadMeasurementsAndRestartsAfterAGap) {
  const VesselParameters vessel = northern_clipper();
  DisturbanceEstimator estimator(vessel, EstimatorOptions{});
  Command idle{Eigen::Vector3d::Zero(), Eigen::Vector2d::Zero()};
  Eigen::VectorXd x = Eigen::VectorXd::Zero(8);
  EXPECT_FALSE(estimator.update(0.0, Eigen::VectorXd::Zero(5), idle));
  x(0) = NAN;
  EXPECT_FALSE(estimator.update(0.0, x, idle));
  EXPECT_FALSE(estimator.initialised());
  x(0) = 10.0;
  ASSERT_TRUE(estimator.update(0.0, x, idle));
  EXPECT_DOUBLE_EQ(estimator.state()(0), 10.0);
  x(0) = 500.0;  // an hour later, far away: a restart at the measurement, not a filtered jump
  ASSERT_TRUE(estimator.update(3600.0, x, idle));
  EXPECT_DOUBLE_EQ(estimator.state()(0), 500.0);
  x(0) = 600.0;  // time going backwards: a restart too
  ASSERT_TRUE(estimator.update(100.0, x, idle));
  EXPECT_DOUBLE_EQ(estimator.state()(0), 600.0);
  EstimatorOptions bad;
  bad.position_std = -1.0;
  try {
    DisturbanceEstimator rejected(vessel, bad);
    FAIL() << "a negative standard deviation was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("estimator.position_std_m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dockmpc
