#include "braking_stop.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "command_limits.hpp"
#include "dockmpc/geometry.hpp"

namespace dockmpc::internal {
namespace {

using Columns = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kBrakingMaxThrusters>;
using Forces = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kBrakingMaxThrusters, 1>;
using Stacked = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3 + kBrakingMaxThrusters, kBrakingMaxThrusters>;
using StackedRight = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3 + kBrakingMaxThrusters, 1>;

// The angle of alpha* + 2 pi k (or the nearer limit) that the azimuth can reach nearest its angle.
double reachable_target(double angle, double target, double lower, double upper) {
  double best = std::clamp(target, lower, upper);
  for (int k = -2; k <= 2; ++k) {
    const double candidate = target + 2.0 * std::numbers::pi * k;
    if (candidate >= lower && candidate <= upper && std::abs(candidate - angle) < std::abs(best - angle)) best = candidate;
  }
  return best;
}

// The turn of alpha* within the limits nearest the azimuth; where none lies within them (alpha*
// = pi between limits of +-170 deg), the limit nearer the azimuth, not the clamp of alpha*
// (which may lie across zero from it).
double pushing_angle(double angle, double target, double lower, double upper) {
  double best = std::abs(lower - angle) < std::abs(upper - angle) ? lower : upper;
  bool within = false;
  for (int k = -2; k <= 2; ++k) {
    const double candidate = target + 2.0 * std::numbers::pi * k;
    if (candidate >= lower && candidate <= upper && (!within || std::abs(candidate - angle) < std::abs(best - angle))) {
      best = candidate;
      within = true;
    }
  }
  return best;
}

// The face stop's goal: the turn of alpha* within the limits (pushing_angle), unless that turn
// is the long way round (over a quarter turn: the limits are between the azimuth and alpha*, as
// from +150 deg to -150 deg within +-170 deg, 300 deg through zero) and a limit already pushes
// within 60 deg of alpha*: then the nearer such limit, reached in a fraction of the time and
// pushing at cos(limit - alpha*) of full thrust all the way.
double face_stop_angle(double angle, double target, double lower, double upper) {
  const double goal = pushing_angle(angle, target, lower, upper);
  if (std::abs(goal - angle) <= std::numbers::pi / 2.0) return goal;
  double best = goal;
  for (const double limit : {lower, upper})
    if (std::cos(limit - target) > kFaceStopCosine && std::abs(limit - angle) < std::abs(best - angle)) best = limit;
  return best;
}

}  // namespace

Command braking_command(const VesselModel& model, const std::vector<ThrusterStatus>& status, const Eigen::VectorXd& state) {
  const int n = model.thruster_count();
  Command command;
  command.forces = Eigen::VectorXd::Zero(n);
  command.azimuth_rates = Eigen::VectorXd::Zero(model.azimuth_count());
  if (state.size() != model.state_size() || !state.allFinite() || static_cast<int>(status.size()) != n ||
      n > kBrakingMaxThrusters)
    return command;
  const std::vector<Thruster>& thrusters = model.parameters().thrusters;
  double lever = 1.0;
  for (const Thruster& t : thrusters) lever = std::max({lever, std::abs(t.position_x), std::abs(t.position_y)});
  const Eigen::Vector3d weight(1.0, 1.0, 1.0 / lever);
  const Eigen::Vector3d velocity = state.segment<3>(kSurge);  // (u, v, r)
  const double c = model.mass()(0, 0) / kBrakingTime;
  const Eigen::Vector3d target = -c * velocity.cwiseQuotient(weight.cwiseProduct(weight));

  Columns weighted(3, n);
  for (int i = 0; i < n; ++i) weighted.col(i) = weight.cwiseProduct(model.thrust_column(i, model.thruster_angle(state, i)));
  const Eigen::Vector3d weighted_target = weight.cwiseProduct(target);
  auto lower = [&](int i) { return status[i] == ThrusterStatus::kLost ? 0.0 : thrusters[i].min_force; };
  auto upper = [&](int i) { return status[i] == ThrusterStatus::kLost ? 0.0 : thrusters[i].max_force; };

  Forces best = Forces::Zero(n);
  {
    double best_cost = std::numeric_limits<double>::infinity();
    int combinations = 1;
    for (int i = 0; i < n; ++i) combinations *= 3;
    Forces f(n);
    for (int code = 0; code < combinations; ++code) {
      // Thruster i is free (0), at its lower (1) or at its upper bound (2).
      int free_count = 0, rest = code;
      std::array<int, kBrakingMaxThrusters> free{};
      for (int i = 0; i < n; ++i, rest /= 3) {
        const int place = rest % 3;
        const bool is_free = place == 0 && lower(i) < upper(i);
        f(i) = is_free ? 0.0 : place == 2 ? upper(i) : lower(i);
        if (is_free) free[free_count++] = i;
      }
      Eigen::Vector3d residual = weighted_target;
      for (int i = 0; i < n; ++i) residual -= weighted.col(i) * f(i);
      if (free_count > 0) {
        Stacked a = Stacked::Zero(3 + free_count, free_count);
        StackedRight b = StackedRight::Zero(3 + free_count);
        b.head<3>() = residual;
        for (int j = 0; j < free_count; ++j) {
          a.block<3, 1>(0, j) = weighted.col(free[j]);
          a(3 + j, j) = std::sqrt(kBrakingForceWeight);
        }
        const Forces solution = a.colPivHouseholderQr().solve(b);
        bool inside = true;
        for (int j = 0; j < free_count; ++j) {
          const int i = free[j];
          inside = inside && solution(j) >= lower(i) && solution(j) <= upper(i);
          f(i) = solution(j);
        }
        if (!inside) continue;
      }
      const double cost = (weighted * f - weighted_target).squaredNorm() + kBrakingForceWeight * f.squaredNorm();
      if (cost < best_cost) best_cost = cost, best = f;
    }
  }
  for (int i = 0; i < n; ++i) command.forces(i) = applied_force(model, i, best(i), status[i]);

  // The azimuths turn towards pushing against the translation.
  const Eigen::Vector2d push = target.head<2>();
  if (push.norm() > 0.0) {
    const double wanted = std::atan2(push.y(), push.x());
    for (int a = 0; a < model.azimuth_count(); ++a) {
      const int i = model.azimuth_thruster(a);
      const double angle = model.thruster_angle(state, i);
      const double goal = reachable_target(angle, wanted, thrusters[i].min_angle, thrusters[i].max_angle);
      command.azimuth_rates(a) = applied_rate(model, a, kBrakingTurnGain * (goal - angle), status[i]);
    }
  }
  return command;
}

Command face_stop_command(const VesselModel& model, const std::vector<ThrusterStatus>& status,
                          const Eigen::VectorXd& state, const Eigen::Vector2d& face_normal) {
  const int n = model.thruster_count();
  Command command;
  command.forces = Eigen::VectorXd::Zero(n);
  command.azimuth_rates = Eigen::VectorXd::Zero(model.azimuth_count());
  if (state.size() != model.state_size() || !state.allFinite() || static_cast<int>(status.size()) != n ||
      !face_normal.allFinite() || !(face_normal.norm() > 0.0))
    return command;
  const std::vector<Thruster>& thrusters = model.parameters().thrusters;
  const Eigen::Vector2d body_normal = to_body(state(kHeading), face_normal.normalized());
  const double towards = body_normal.dot(state.segment<2>(kSurge));
  if (!(towards > 0.0)) return command;
  const double wanted = std::atan2(-body_normal.y(), -body_normal.x());
  double moment = 0.0;
  for (int a = 0; a < model.azimuth_count(); ++a) {
    const int i = model.azimuth_thruster(a);
    const double angle = model.thruster_angle(state, i);
    const double goal = face_stop_angle(angle, wanted, thrusters[i].min_angle, thrusters[i].max_angle);
    command.azimuth_rates(a) = applied_rate(model, a, kBrakingTurnGain * (goal - angle), status[i]);
    const double force = std::cos(angle - wanted) > kFaceStopCosine ? thrusters[i].max_force : 0.0;
    command.forces(i) = applied_force(model, i, force, status[i]);
    moment += command.forces(i) * model.thrust_column(i, angle)(2);
  }
  // The fixed thrusters share out the azimuths' moment in proportion to their own arms.
  double arms = 0.0;
  for (int i = 0; i < n; ++i)
    if (model.angle_state(i) < 0 && status[i] != ThrusterStatus::kLost) arms += std::pow(model.thrust_column(i, thrusters[i].fixed_angle)(2), 2);
  for (int i = 0; i < n; ++i)
    if (model.angle_state(i) < 0 && arms > 0.0)
      command.forces(i) = applied_force(model, i, -moment * model.thrust_column(i, thrusters[i].fixed_angle)(2) / arms, status[i]);
  return command;
}

}  // namespace dockmpc::internal
