// What a thruster makes of a command: the force or azimuth rate clipped to its limits, zero for
// a non-finite one (a drive ignores garbage), no force from a lost thruster and no turning of a
// stuck or lost azimuth. Shared by the controller's command law, the plant simulator and the
// estimator's prediction, so that all three agree on what is applied.
#pragma once

#include <algorithm>
#include <cmath>

#include "dockmpc/vessel.hpp"

namespace dockmpc::internal {

inline double applied_force(const VesselModel& model, int thruster, double force,
                            ThrusterStatus status = ThrusterStatus::kWorking) {
  const Thruster& t = model.parameters().thrusters[thruster];
  return std::isfinite(force) && status != ThrusterStatus::kLost ? std::clamp(force, t.min_force, t.max_force) : 0.0;
}

// `status` is that of the azimuth's thruster, model.azimuth_thruster(azimuth).
inline double applied_rate(const VesselModel& model, int azimuth, double rate,
                           ThrusterStatus status = ThrusterStatus::kWorking) {
  const double limit = model.parameters().thrusters[model.azimuth_thruster(azimuth)].max_rate;
  return std::isfinite(rate) && status == ThrusterStatus::kWorking ? std::clamp(rate, -limit, limit) : 0.0;
}

}  // namespace dockmpc::internal
