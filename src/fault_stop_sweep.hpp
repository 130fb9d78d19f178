// How far the safety boundary S_b travels towards a face before the vessel stops, after a single
// thruster failure, measured in the plant (`dockmpc braking`; docs/formulation.md, "A speed
// envelope that survives a lost thruster").
//
// For each failure (none, each thruster lost, each azimuth stuck at its angle), each speed and
// each direction of motion in the body frame, and each combination of azimuth angles on a grid,
// the plant starts at heading 0 moving at that speed in that direction (no yaw rate, no current)
// with the failure already in place, and face_stop_command (src/braking_stop.hpp) stops the motion
// towards the face whose normal is the motion's own direction. The travel is how far the S_b
// vertex farthest along the normal moves along it, the vessel's rotation included, until the
// speed along the normal is zero. The law is a stop that exists, not the best one: its travel is
// an upper bound on the least stopping distance from that state, on the grid only.
#pragma once

#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dockmpc/vessel.hpp"

namespace dockmpc::internal {

struct FaultStopSweepOptions {
  std::vector<double> speeds = {0.5, 1.0, 2.0, 3.0, 5.0};  // [m/s]
  double direction_step = std::numbers::pi / 6.0;  // [rad] over the full turn
  double angle_step = std::numbers::pi / 6.0;      // [rad] each azimuth within its limits
  double sample_period = 0.5;  // [s] the law's command held over a sample
  double time_limit = 300.0;   // [s] a case not stopped by then counts as not stopped
};

// Both throw std::invalid_argument for options that are not positive and finite (fault_stop also
// for a failed thruster out of range or a stuck one that is not an azimuth).

// One stop: from `state` (the plant's layout) with `failed` thruster (-1: none) in `status`,
// face_stop_command held over each sample towards the face of NED normal `normal`.
struct FaultStop {
  bool stopped = false;  // the speed along the normal reached zero before the time limit
  double travel = 0.0;     // [m] of the S_b vertex farthest along the normal, along it
  double stop_time = 0.0;  // [s]
  double turned = 0.0;     // [rad] the largest heading change
};
FaultStop fault_stop(const VesselParameters& vessel, int failed, ThrusterStatus status, const Eigen::VectorXd& state,
                     const Eigen::Vector2d& normal, const FaultStopSweepOptions& options = {});

// The worst case of one failure at one speed.
struct FaultStopWorst {
  double travel = 0.0;          // [m]
  double direction = 0.0;       // [rad] of the motion in the body frame
  std::vector<double> angles;   // [rad] the azimuths' angles at the start
  double stop_time = 0.0;       // [s]
  double turned = 0.0;          // [rad] the largest heading change on the way
};

struct FaultStopRow {
  std::string failure;  // "none", "NAME lost", "NAME stuck"
  double speed = 0.0;
  int cases = 0;
  int not_stopped = 0;  // cases still moving towards the face at time_limit (their travel is not counted)
  FaultStopWorst worst;
};

std::vector<FaultStopRow> sweep_fault_stops(const VesselParameters& vessel, const FaultStopSweepOptions& options = {});

// The least reaction time t_r with which t_r w + w^2 / (2 deceleration) covers every row's worst
// travel at its speed w (0 when the deceleration term alone does); +infinity for a deceleration
// that is not positive or a row with cases not stopped.
double covering_reaction_time(const std::vector<FaultStopRow>& rows, double deceleration);

}  // namespace dockmpc::internal
