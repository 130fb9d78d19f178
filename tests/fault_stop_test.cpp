// The stop towards a face after a single failure (face_stop_command, src/braking_stop.hpp) and
// its sweep over directions and azimuth angles (src/fault_stop_sweep.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "braking_stop.hpp"
#include "command_limits.hpp"
#include "dockmpc/geometry.hpp"
#include "fault_stop_sweep.hpp"

namespace dockmpc {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

// Surge ahead with both azimuths at their limits +-170 deg (pushing astern, their side forces and
// moments cancelling) and nothing failed: the stop is a straight line, m u' = -F - d u with
// F = 2 f_max cos(10 deg) (surge is decoupled in M and D), whose distance is
// (u0 - (F / d) ln(1 + d u0 / F)) m / d. The law must hold both azimuths there at full thrust.
TEST(FaultStop, AStraightStopCoversTheClosedFormDistance) {
  const VesselParameters vessel = northern_clipper();
  const VesselModel model(vessel);
  const double m = model.mass()(0, 0), d = model.damping()(0, 0);
  const double force = 2.0 * vessel.thrusters[0].max_force * std::cos(10.0 * kDegree);
  for (double speed : {0.5, 2.0, 5.0}) {
    Eigen::VectorXd state = Eigen::VectorXd::Zero(model.state_size());
    state(kSurge) = speed;
    state(kFirstAngle) = 170.0 * kDegree;
    state(kFirstAngle + 1) = -170.0 * kDegree;
    const internal::FaultStop stop =
        internal::fault_stop(vessel, -1, ThrusterStatus::kWorking, state, Eigen::Vector2d(1.0, 0.0));
    const double expected = (speed - force / d * std::log1p(d * speed / force)) * m / d;
    const double time = m / d * std::log1p(d * speed / force);
    ASSERT_TRUE(stop.stopped);
    // Sampled every 0.5 s, the farthest point can fall between samples: by at most the distance
    // of half a sample at the stop's deceleration (2 f_max / m = 0.58 m/s^2: 0.07 m).
    EXPECT_NEAR(stop.travel, expected, 0.08) << speed;
    EXPECT_LE(stop.travel, expected + 1e-6) << speed;
    EXPECT_NEAR(stop.stop_time, time, 0.5 + 1e-9) << speed;
    EXPECT_LT(stop.turned, 1e-6) << speed;
  }
}

// Over random states: the forces and rates are within their limits, a lost thruster pushes
// nothing, a stuck azimuth does not turn, every azimuth that pushes pushes within 60 deg of
// straight against the normal, and a vessel not moving towards the face gets the zero command.
TEST(FaultStop, TheLawPushesOnlyAgainstTheFaceAndKeepsEveryLimit) {
  const VesselModel model(northern_clipper());
  std::mt19937 random(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int n = model.thruster_count();
  int pushing = 0, idle = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Eigen::VectorXd state = Eigen::VectorXd::Zero(model.state_size());
    state(kHeading) = 3.0 * unit(random);
    state(kSurge) = 4.0 * unit(random);
    state(kSway) = 1.0 * unit(random);
    state(kYawRate) = 0.02 * unit(random);
    for (int a = 0; a < model.azimuth_count(); ++a) state(kFirstAngle + a) = 170.0 * kDegree * unit(random);
    const double face = std::numbers::pi * unit(random);
    const Eigen::Vector2d normal(std::cos(face), std::sin(face));
    std::vector<ThrusterStatus> status(n, ThrusterStatus::kWorking);
    const int failed = trial % (n + 1) - 1;
    if (failed >= 0) status[failed] = trial % 2 == 0 && failed < 2 ? ThrusterStatus::kStuck : ThrusterStatus::kLost;
    const Command command = internal::face_stop_command(model, status, state, normal);
    ASSERT_EQ(command.forces.size(), n);
    const double towards = normal.dot(to_ned(state(kHeading), state.segment<2>(kSurge)));
    if (!(towards > 0.0)) {
      EXPECT_EQ(command.forces.norm() + command.azimuth_rates.norm(), 0.0);
      ++idle;
      continue;
    }
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(command.forces(i), internal::applied_force(model, i, command.forces(i), status[i]));
      if (status[i] == ThrusterStatus::kLost) EXPECT_EQ(command.forces(i), 0.0);
    }
    for (int a = 0; a < model.azimuth_count(); ++a) {
      const int i = model.azimuth_thruster(a);
      EXPECT_EQ(command.azimuth_rates(a), internal::applied_rate(model, a, command.azimuth_rates(a), status[i]));
      if (command.forces(i) > 0.0) {
        const Eigen::Vector2d thrust = to_ned(state(kHeading), model.thrust_column(i, state(kFirstAngle + a)).head<2>());
        EXPECT_LT(thrust.dot(normal), -0.5 + 1e-12);
        ++pushing;
      }
    }
  }
  EXPECT_GT(pushing, 500);
  EXPECT_GT(idle, 500);
}

// An azimuth whose straight push lies the long way round its limits (at +155 deg, the push
// wanted at -150 deg: 305 deg through zero within +-170 deg) turns instead to the near limit,
// +170 deg, 40 deg off the push, pushing all the way (55 deg off now); one whose push is a short
// turn away still turns to it. Nothing failed; the vessel moves at 30 deg in the body frame
// towards a face of that normal, so the push wanted is at -150 deg. (The law before turned the
// first azimuth the long way: the worst cases of `dockmpc braking`, docs/formulation.md.)
TEST(FaultStop, AnAzimuthThatWouldTurnTheLongWayPushesFromItsNearLimit) {
  const VesselModel model(northern_clipper());
  const std::vector<ThrusterStatus> status(model.thruster_count(), ThrusterStatus::kWorking);
  Eigen::VectorXd state = Eigen::VectorXd::Zero(model.state_size());
  state(kSurge) = std::cos(30.0 * kDegree);
  state(kSway) = std::sin(30.0 * kDegree);
  state(kFirstAngle) = 155.0 * kDegree;       // the long way to -150 deg; +170 deg is 15 deg away
  state(kFirstAngle + 1) = -120.0 * kDegree;  // a short turn to -150 deg
  const Command command = internal::face_stop_command(model, status, state, Eigen::Vector2d(std::cos(30.0 * kDegree), std::sin(30.0 * kDegree)));
  EXPECT_GT(command.azimuth_rates(0), 0.0);  // towards +170 deg, not down through zero
  EXPECT_LT(command.azimuth_rates(1), 0.0);  // towards -150 deg
  EXPECT_EQ(command.forces(model.azimuth_thruster(0)), model.parameters().thrusters[0].max_force);
  // From +170 deg it stays there and pushes.
  state(kFirstAngle) = 170.0 * kDegree;
  const Command at_limit = internal::face_stop_command(model, status, state, Eigen::Vector2d(std::cos(30.0 * kDegree), std::sin(30.0 * kDegree)));
  EXPECT_EQ(at_limit.azimuth_rates(0), 0.0);
  EXPECT_EQ(at_limit.forces(model.azimuth_thruster(0)), model.parameters().thrusters[0].max_force);
}

// Northern Clipper on a coarse grid: every case of every single failure stops, no worst case is
// shorter than all the thrust and the damping at the start speed could make it
// (w^2 / (2 (sum f_max + d w) / m)), and the worst travel grows with speed. (A failure's worst
// can be shorter than nothing failed's: the law is not the best stop, and with both azimuths
// pushing off the centre line the tunnel cancels less of their moment.)
TEST(FaultStop, NorthernClipperStopsFromEveryCaseOfACoarseGrid) {
  const VesselParameters vessel = northern_clipper();
  const VesselModel model(vessel);
  internal::FaultStopSweepOptions options;
  options.speeds = {0.5, 2.0};
  options.direction_step = 60.0 * kDegree;
  options.angle_step = 60.0 * kDegree;
  const std::vector<internal::FaultStopRow> rows = internal::sweep_fault_stops(vessel, options);
  ASSERT_EQ(rows.size(), 2u * (1 + 3 + 2));  // none, three lost, two azimuths stuck
  double total = 0.0;
  for (const Thruster& t : vessel.thrusters) total += std::max(t.max_force, -t.min_force);
  const double damping = std::max(model.damping()(0, 0), model.damping()(1, 1));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const internal::FaultStopRow& row = rows[r];
    EXPECT_EQ(row.cases, 6 * 5 * 5) << row.failure;  // 6 directions, azimuth angles -120..120 each
    EXPECT_EQ(row.not_stopped, 0) << row.failure << " " << row.speed;
    const double largest_deceleration = (total + damping * row.speed) / std::min(model.mass()(0, 0), model.mass()(1, 1));
    EXPECT_GT(row.worst.travel, row.speed * row.speed / (2.0 * largest_deceleration)) << row.failure;
    if (r % 2 == 1) EXPECT_GT(row.worst.travel, rows[r - 1].worst.travel) << row.failure;
  }
  EXPECT_EQ(rows[0].failure, "none");
  EXPECT_EQ(rows[2].failure, "azimuth_1 lost");
  EXPECT_EQ(rows[10].failure, "azimuth_2 stuck");
}

// The least reaction time that covers every row: (travel - w^2 / (2 a)) / w at the worst row;
// not finite where a case did not stop or the deceleration is not positive.
TEST(FaultStop, TheCoveringReactionTimeIsTheWorstRowsAndInfiniteWithoutAStop) {
  std::vector<internal::FaultStopRow> rows(2);
  rows[0].speed = 1.0;
  rows[0].worst.travel = 20.0;
  rows[1].speed = 2.0;
  rows[1].worst.travel = 41.0;
  EXPECT_NEAR(internal::covering_reaction_time(rows, 0.15), 20.0 - 1.0 / 0.3, 1e-12);
  EXPECT_EQ(internal::covering_reaction_time(rows, 0.02), 0.0);  // w^2 / (2 a) alone covers both
  EXPECT_NEAR(internal::covering_reaction_time(rows, 0.05), 20.0 - 1.0 / 0.1, 1e-12);
  rows[1].worst.travel = 60.0;  // now the faster row needs more: (60 - 4 / 0.3) / 2
  EXPECT_NEAR(internal::covering_reaction_time(rows, 0.15), (60.0 - 4.0 / 0.3) / 2.0, 1e-12);
  EXPECT_EQ(internal::covering_reaction_time(rows, 0.0), std::numeric_limits<double>::infinity());
  rows[1].not_stopped = 1;
  EXPECT_EQ(internal::covering_reaction_time(rows, 0.15), std::numeric_limits<double>::infinity());
  internal::FaultStopSweepOptions bad;
  bad.speeds = {1.0, -1.0};
  EXPECT_THROW(internal::sweep_fault_stops(northern_clipper(), bad), std::invalid_argument);
}

}  // namespace
}  // namespace dockmpc
