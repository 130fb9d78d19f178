#include "fault_stop_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "braking_stop.hpp"
#include "dockmpc/geometry.hpp"
#include "dockmpc/simulator.hpp"

namespace dockmpc::internal {
namespace {

struct Failure {
  std::string name;
  int thruster = -1;  // -1: none
  ThrusterStatus status = ThrusterStatus::kWorking;
};

std::vector<Failure> single_failures(const VesselParameters& vessel) {
  std::vector<Failure> failures{{"none"}};
  for (int i = 0; i < static_cast<int>(vessel.thrusters.size()); ++i)
    failures.push_back({vessel.thrusters[i].name + " lost", i, ThrusterStatus::kLost});
  for (int i = 0; i < static_cast<int>(vessel.thrusters.size()); ++i)
    if (vessel.thrusters[i].kind == ThrusterKind::kAzimuth)
      failures.push_back({vessel.thrusters[i].name + " stuck", i, ThrusterStatus::kStuck});
  return failures;
}

// Every azimuth's angles on the grid within its limits; all combinations for up to two azimuths,
// one angle for all beyond that (the grid's size stays that of two).
std::vector<std::vector<double>> angle_grid(const VesselModel& model, double step) {
  std::vector<std::vector<double>> per_azimuth;
  for (int a = 0; a < model.azimuth_count(); ++a) {
    const Thruster& t = model.parameters().thrusters[model.azimuth_thruster(a)];
    std::vector<double> angles;
    const double first = std::ceil(t.min_angle / step) * step;
    for (double angle = first; angle <= t.max_angle + 1e-12; angle += step) angles.push_back(std::min(angle, t.max_angle));
    if (angles.empty()) angles.push_back(t.min_angle);
    per_azimuth.push_back(angles);
  }
  std::vector<std::vector<double>> grid{{}};
  if (per_azimuth.size() <= 2) {
    for (const std::vector<double>& angles : per_azimuth) {
      std::vector<std::vector<double>> longer;
      for (const std::vector<double>& prefix : grid)
        for (double angle : angles) {
          longer.push_back(prefix);
          longer.back().push_back(angle);
        }
      grid = longer;
    }
  } else {
    grid.clear();
    for (double angle : per_azimuth.front()) {
      std::vector<double> all;
      for (const std::vector<double>& angles : per_azimuth) all.push_back(std::clamp(angle, angles.front(), angles.back()));
      grid.push_back(all);
    }
  }
  return grid;
}

// The farthest S_b vertex along `normal` (NED) for the pose in `state`.
double reach(const VesselModel& model, const Eigen::VectorXd& state, const Eigen::Vector2d& normal) {
  double farthest = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& v : model.safety_boundary())
    farthest = std::max(farthest, normal.dot(placed(v, state.head<3>())));
  return farthest;
}

void validate(const FaultStopSweepOptions& options) {
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!positive(options.direction_step) || !positive(options.angle_step) || !positive(options.sample_period) ||
      !positive(options.time_limit) || options.speeds.empty() ||
      !std::all_of(options.speeds.begin(), options.speeds.end(), positive))
    throw std::invalid_argument("fault stop sweep: speeds, steps, sample period and time limit must be positive and finite");
}

}  // namespace

FaultStop fault_stop(const VesselParameters& vessel, int failed, ThrusterStatus status, const Eigen::VectorXd& state,
                     const Eigen::Vector2d& normal, const FaultStopSweepOptions& options) {
  validate(options);
  const VesselModel model(vessel);
  std::vector<ThrusterStatus> statuses(vessel.thrusters.size(), ThrusterStatus::kWorking);
  PlantSimulator plant(vessel, Disturbances{});
  plant.reset(state);
  if (failed >= 0) {
    plant.set_thruster_status(failed, status);  // throws for a thruster out of range
    statuses[failed] = status;
  }
  const double start = reach(model, state, normal), start_heading = state(kHeading);
  FaultStop stop;
  const int samples = static_cast<int>(std::ceil(options.time_limit / options.sample_period));
  for (int k = 0; k < samples && !stop.stopped; ++k) {
    plant.advance(face_stop_command(model, statuses, plant.state(), normal), options.sample_period);
    const Eigen::VectorXd& now = plant.state();
    stop.travel = std::max(stop.travel, reach(model, now, normal) - start);
    stop.turned = std::max(stop.turned, std::abs(now(kHeading) - start_heading));
    stop.stopped = !(normal.dot(to_ned(now(kHeading), now.segment<2>(kSurge))) > 0.0);
    stop.stop_time = plant.time();
  }
  return stop;
}

std::vector<FaultStopRow> sweep_fault_stops(const VesselParameters& vessel, const FaultStopSweepOptions& options) {
  validate(options);
  const VesselModel model(vessel);
  const std::vector<std::vector<double>> angles = angle_grid(model, options.angle_step);
  const int directions = std::max(1, static_cast<int>(std::lround(2.0 * std::numbers::pi / options.direction_step)));
  std::vector<FaultStopRow> rows;
  for (const Failure& failure : single_failures(vessel)) {
    for (double speed : options.speeds) {
      FaultStopRow row;
      row.failure = failure.name;
      row.speed = speed;
      row.worst.travel = -std::numeric_limits<double>::infinity();
      for (int d = 0; d < directions; ++d) {
        const double direction = 2.0 * std::numbers::pi * d / directions;
        const Eigen::Vector2d normal(std::cos(direction), std::sin(direction));  // NED at heading 0
        for (const std::vector<double>& start_angles : angles) {
          Eigen::VectorXd state = Eigen::VectorXd::Zero(model.state_size());
          state(kSurge) = speed * normal.x();
          state(kSway) = speed * normal.y();
          for (int a = 0; a < model.azimuth_count(); ++a) state(kFirstAngle + a) = start_angles[a];
          const FaultStop stop = fault_stop(vessel, failure.thruster, failure.status, state, normal, options);
          ++row.cases;
          if (!stop.stopped) {
            ++row.not_stopped;
            continue;
          }
          if (stop.travel > row.worst.travel) row.worst = {stop.travel, direction, start_angles, stop.stop_time, stop.turned};
        }
      }
      if (row.not_stopped == row.cases) row.worst.travel = std::numeric_limits<double>::infinity();
      rows.push_back(row);
    }
  }
  return rows;
}

double covering_reaction_time(const std::vector<FaultStopRow>& rows, double deceleration) {
  if (!(deceleration > 0.0) || !std::isfinite(deceleration)) return std::numeric_limits<double>::infinity();
  double reaction = 0.0;
  for (const FaultStopRow& row : rows) {
    if (row.not_stopped > 0) return std::numeric_limits<double>::infinity();
    const double w = row.speed;
    reaction = std::max(reaction, (row.worst.travel - w * w / (2.0 * deceleration)) / w);
  }
  return reaction;
}

}  // namespace dockmpc::internal
