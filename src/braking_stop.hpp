// The braking safe stop (ControllerOptions::safe_stop = SafeStop::kBrake): the command the
// controller sends when it gives up on planning, computed from the measured state alone.
//
// The working thrusters push against the vessel's motion nu = (u, v, r) as their limits allow at
// the azimuths' present angles: bounded least squares
//     min || W (T(alpha) f - tau_d) ||^2 + epsilon ||f||^2   s.t.   min_force <= f <= max_force (0 for a lost thruster),
// with W = diag(1, 1, 1 / L), L the largest thruster lever, and tau_d = -c W^-2 nu, c = m / kBrakingTime
// (m the surge mass: tau_d would take the surge out in kBrakingTime), solved exactly by trying
// every active set (each thruster free, at its lower or at its upper bound); epsilon (1e-6, N^2
// per N^2) picks the least forces among equal fits (thrusters pushing against each other fit a
// zero tau_d as well as idle ones). Since f = 0 is feasible (min_force <= 0 <= max_force), the
// optimum tau = T f has tau' W^2 tau <= 2 tau' W^2 tau_d = -2 c tau' nu: the thrust never feeds
// power into the motion (tau' nu <= 0), and it is zero for a vessel at rest. Every working azimuth turns, at up to its rate limit, towards pushing straight against
// the translation. The forces and rates are within the limits command_limits.hpp applies.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dockmpc/command.hpp"
#include "dockmpc/vessel.hpp"

namespace dockmpc::internal {

inline constexpr double kBrakingTime = 10.0;       // [s] the time tau_d would take out the surge in
inline constexpr double kBrakingTurnGain = 1.0;    // [1/s] azimuth rate per radian to its braking angle
inline constexpr double kBrakingForceWeight = 1e-6;  // epsilon
inline constexpr int kBrakingMaxThrusters = 8;     // every active set tried up to this many (3^8)

inline constexpr double kFaceStopCosine = 0.5;     // an azimuth pushes once within 60 deg of its face-stop angle

// The braking command for `state` (PROBLEM.md's [x, y, psi, u, v, r, alpha...]); the zero command
// for a state that is not finite or not of the model's size, or a vessel of more than
// kBrakingMaxThrusters thrusters.
Command braking_command(const VesselModel& model, const std::vector<ThrusterStatus>& status, const Eigen::VectorXd& state);

// A stop towards one face (`face_normal`, NED, pointing out of the region): the motion along it is
// taken out as fast as this simple law can, whatever it does across it. Every working azimuth
// turns at up to kBrakingTurnGain per radian (its rate limit) towards pushing straight against
// the normal (to the nearer angle limit where that lies beyond them; to the near limit instead
// where the turn is the long way round the limits and that limit pushes within 60 deg of the
// normal already) and pushes at full thrust once within 60 deg of it; a stuck azimuth pushes
// likewise at its frozen angle; the fixed-angle
// thrusters cancel the azimuths' yaw moment as far as they can. Zero once the vessel no longer
// moves towards the face. What it is for: a stop that exists, so that the distance it takes is an
// upper bound on the least stopping distance (src/fault_stop_sweep.hpp). The zero command for a
// state that is not finite or not of the model's size.
Command face_stop_command(const VesselModel& model, const std::vector<ThrusterStatus>& status,
                          const Eigen::VectorXd& state, const Eigen::Vector2d& face_normal);

}  // namespace dockmpc::internal
