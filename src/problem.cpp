#include "dockmpc/problem.hpp"

#include <cmath>

#include "dockmpc/model/field_error.hpp"

namespace dockmpc {

CostWeights resolved_weights(const CostWeights& weights, const VesselParameters& vessel) {
  CostWeights resolved = weights;
  const int n = static_cast<int>(vessel.thrusters.size());
  if (resolved.force.size() == 0) {
    resolved.force.resize(n);
    for (int i = 0; i < n; ++i) {
      const double limit = std::max(std::abs(vessel.thrusters[i].min_force), std::abs(vessel.thrusters[i].max_force));
      resolved.force(i) = 10.0 / (limit * limit);
    }
  }
  if (resolved.thruster_weights.size() == 0) resolved.thruster_weights = Eigen::VectorXd::Ones(n);
  if (resolved.force.size() != n)
    throw_field_error("weights.force", "needs one weight per thruster (" + std::to_string(n) + "), got " +
                                           std::to_string(resolved.force.size()));
  if (resolved.thruster_weights.size() != n)
    throw_field_error("weights.thruster_weights", "needs one weight per thruster (" + std::to_string(n) +
                                                      "), got " + std::to_string(resolved.thruster_weights.size()));
  auto check_nonnegative = [](const std::string& field, const Eigen::VectorXd& values) {
    for (int i = 0; i < values.size(); ++i)
      if (!std::isfinite(values(i)) || values(i) < 0.0)
        throw_field_error(field + "[" + std::to_string(i) + "]", "must be finite and >= 0, got " + format_number(values(i)));
  };
  check_nonnegative("weights.pose", resolved.pose);
  check_nonnegative("weights.velocity", resolved.velocity);
  check_nonnegative("weights.force", resolved.force);
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(resolved.thruster_weights(i)) || resolved.thruster_weights(i) <= 0.0)
      throw_field_error("weights.thruster_weights[" + std::to_string(i) + "]",
                        "must be finite and > 0, got " + format_number(resolved.thruster_weights(i)));
  if (!std::isfinite(resolved.singularity_weight) || resolved.singularity_weight < 0.0)
    throw_field_error("weights.singularity_weight", "must be finite and >= 0, got " + format_number(resolved.singularity_weight));
  if (!std::isfinite(resolved.singularity_epsilon) || resolved.singularity_epsilon <= 0.0)
    throw_field_error("weights.singularity_epsilon", "must be finite and > 0, got " + format_number(resolved.singularity_epsilon));
  if (!(resolved.berth_weight >= 0.0) || !std::isfinite(resolved.berth_weight))
    throw_field_error("weights.berth_weight", "must be finite and >= 0, got " + format_number(resolved.berth_weight));
  if (!(resolved.berth_radius > 0.0) || !std::isfinite(resolved.berth_radius))
    throw_field_error("weights.berth_radius_m", "must be finite and > 0, got " + format_number(resolved.berth_radius));
  return resolved;
}

void validate(const Transcription& t) {
  if (!std::isfinite(t.horizon) || t.horizon <= 0.0)
    throw_field_error("transcription.horizon", "must be finite and > 0, got " + format_number(t.horizon));
  if (t.intervals < 1 || t.intervals > 10000)
    throw_field_error("transcription.intervals", "must be in 1..10000, got " + std::to_string(t.intervals));
  if (!std::isfinite(t.speed_slack_penalty) || t.speed_slack_penalty < 0.0)
    throw_field_error("transcription.speed_slack_penalty", "must be finite and >= 0, got " + format_number(t.speed_slack_penalty));
  if (!std::isfinite(t.spatial_slack_penalty) || t.spatial_slack_penalty < 0.0)
    throw_field_error("transcription.spatial_slack_penalty",
                      "must be finite and >= 0, got " + format_number(t.spatial_slack_penalty));
  // 0 turns the envelope off; a deceleration below 1 mm/s^2 would ask for kilometres to stop.
  if (!(t.braking_deceleration == 0.0 || (t.braking_deceleration >= 1e-3 && t.braking_deceleration <= 10.0)))
    throw_field_error("transcription.braking_deceleration",
                      "must be 0 (no envelope) or in [0.001, 10] m/s^2, got " + format_number(t.braking_deceleration));
  if (!(t.braking_reaction_time >= 0.0 && t.braking_reaction_time <= 600.0))
    throw_field_error("transcription.braking_reaction_time_s", "must be in [0, 600] s, got " + format_number(t.braking_reaction_time));
  if (!std::isfinite(t.spatial_backoff) || t.spatial_backoff < 0.0)
    throw_field_error("transcription.spatial_backoff_m", "must be finite and >= 0, got " + format_number(t.spatial_backoff));
  if (t.degree < 1 || t.degree > 9)
    throw_field_error("transcription.degree", "must be in 1..9, got " + std::to_string(t.degree));
  if (t.path_margin && t.spatial != SpatialPlacement::kCollocationPointsAndIntervalEnds)
    throw_field_error("transcription.path_margin",
                      "needs the spatial rows at the collocation points (transcription.spatial "
                      "\"collocation_points_and_interval_ends\"), got \"interval_ends\"");
}

}  // namespace dockmpc
