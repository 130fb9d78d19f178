// What one docking optimal-control problem is made of (PROBLEM.md sections 2-3): the vessel,
// the convex operating region, the docking pose, the cost weights and the transcription.
// The initial state is not part of the problem: it is an input of every solve.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "dockmpc/land.hpp"
#include "dockmpc/vessel.hpp"

namespace dockmpc {

// Weights of the stage cost
//   |eta - eta_d|^2_Q_pose + |nu|^2_Q_velocity + |f|^2_R_force + rho / (eps + det(T W^-1 T^T))
//   + w_b r_b^2 (1 - exp(-|p - p_d|^2 / (2 r_b^2))).
// The last term (the berth pull, off by default) is w_b / 2 |p - p_d|^2 near the berth and fades
// out beyond a few r_b: it pulls the last metres in where the quadratic pose term alone, weak
// enough for a calm transit, lets the vessel creep in exponentially; the transit is unchanged.
struct CostWeights {
  Eigen::Vector3d pose{1.0, 1.0, 1000.0};         // Q_eta diagonal [1/m^2, 1/m^2, 1/rad^2] per s
  Eigen::Vector3d velocity{100.0, 100.0, 1e5};    // Q_nu diagonal
  // R_f diagonal, one per thruster [1/N^2]; empty means 10 / f_max^2 for each thruster.
  Eigen::VectorXd force;
  // W diagonal, one per thruster; empty means all ones.
  Eigen::VectorXd thruster_weights;
  double singularity_weight = 100.0;   // rho
  double singularity_epsilon = 1.0;    // eps > 0
  double berth_weight = 0.0;           // w_b >= 0 [cost units per m^2 s]
  double berth_radius = 1.0;           // r_b > 0 [m]
};

// Where the hull-in-region constraints are imposed.
enum class SpatialPlacement {
  kCollocationPointsAndIntervalEnds,  // every collocation point and every interval end after t = 0
  kIntervalEnds,                      // interval ends only (a quarter of the rows for d = 3)
};

struct Transcription {
  double horizon = 300.0;  // T [s]
  int intervals = 30;      // N
  int degree = 3;          // d, Gauss-Legendre points per interval (1..9)
  SpatialPlacement spatial = SpatialPlacement::kCollocationPointsAndIntervalEnds;
  // 0: hard spatial constraints. > 0: soft ones, each spatial node's rows relaxed by one slack
  // s >= 0 [m] with the exact L1 penalty spatial_slack_penalty * s in the cost [cost units per m];
  // large enough, the slacks stay zero whenever the hard problem is feasible.
  double spatial_slack_penalty = 0.0;
  // The planned hull keeps this far inside the region [m] (a_f . p - b_f <= -spatial_backoff), so
  // that the plant, checked between the spatial nodes too, stays inside.
  double spatial_backoff = 0.0;
  // 0: hard speed limits (bounds on u, v, r at every state node after t = 0, widened on the first
  // interval to admit the initial state). > 0: soft ones, every limited speed at every such node
  // relaxed by its own slack e >= 0 with the exact L1 penalty speed_slack_penalty * e in the cost
  // [cost units per m/s, per rad/s for r]: a measured speed beyond a limit never makes the NLP infeasible.
  double speed_slack_penalty = 0.0;
  // Safe between the spatial nodes too: each node's rows are tightened by how far a vertex of S_b
  // can leave the chord to the neighbouring nodes at the node's own body velocity and yaw rate
  // (docs/formulation.md, "Safe between the nodes"). Off: the rows hold at the nodes only.
  bool motion_margin = true;
  // Safe on the whole plan: every collocation point's rows tightened by a bound on how far the
  // plan's own collocation polynomials can take an S_b vertex from the chords between the
  // spatial nodes (docs/formulation.md, "Safe on the whole path"); replaces the motion margin.
  // Needs the rows at the collocation points (SpatialPlacement::kCollocationPointsAndIntervalEnds).
  bool path_margin = false;
  // A speed envelope that survives a lost thruster: each spatial row is also tightened by the
  // distance the vessel needs to stop its motion towards that face with what a single thruster
  // failure leaves, braking_reaction_time [s] before braking at braking_deceleration [m/s^2]
  // (docs/formulation.md, "A speed envelope that survives a lost thruster"). 0: no envelope.
  double braking_deceleration = 0.0;
  double braking_reaction_time = 0.0;
};

struct DockingProblem {
  VesselParameters vessel = northern_clipper();
  std::vector<Eigen::Vector2d> region;             // S_s vertices, NED [m], either orientation
  // The land (quays, piers, shore), for regions computed from it (ControllerOptions::regions)
  // and for checking a docking against the land itself.
  std::vector<LandPolygon> land;
  // Rows per spatial node and S_b vertex in the NLP: room for regions of up to this many faces
  // when each node gets its own region (a corridor, a sensed region); 0 means the region's own.
  int region_faces = 0;
  Eigen::Vector3d dock_pose = Eigen::Vector3d::Zero();  // eta_d = [x, y, psi]
  CostWeights weights;
  Transcription transcription;
  // Optional speed limit |u|, |v|, |r| <= velocity_limit on every state node after t = 0
  // (a harbour speed limit); infinite by default.
  Eigen::Vector3d velocity_limit = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  // Optional lower limit on surge, u >= -astern_limit [m/s]: ships go slowly astern.
  double astern_limit = std::numeric_limits<double>::infinity();
};

// Fills the defaults that depend on the vessel (R_f, W) and checks every field; throws
// std::invalid_argument naming the field and value.
CostWeights resolved_weights(const CostWeights& weights, const VesselParameters& vessel);
void validate(const Transcription& transcription);

}  // namespace dockmpc
