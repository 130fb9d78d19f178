// A corridor through a harbour that no one convex region covers: from the start pose to the
// berth, a chain of convex safe regions, each overlapping the next by at least the safety
// boundary (docs/formulation.md, "Corridors").
//
// plan_corridor() first finds a coarse path for the vessel's centre: A* over a grid of the
// water at least `path_clearance` from land to a point `final_leg` astern of the berth (the last
// leg then comes in along the berth's heading), then pulled taut (shortcuts where the straight
// line keeps that clearance). The first region is grown from the start pose towards the path's
// next corner; then, walking along the path, the farthest pose (on the path, heading along it)
// whose S_b still fits in the last region becomes the link to a new region grown from that pose,
// until a region holds the berth's S_b with berth_margin to spare (a region grown from the berth
// itself is tried at every link). The overlap of each pair of consecutive regions is kept (cut to
// max_faces) for the plan's hand-over from one region to the next. Deterministic; throws
// NoSafeRegion when no path or no chain is found.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "dockmpc/land.hpp"
#include "dockmpc/region.hpp"

namespace dockmpc {

struct CorridorOptions {
  double grid_cell = 5.0;        // [m] of the coarse path's grid
  double path_clearance = 0.0;   // [m] of the coarse path from land; 0: S_b's radius (any heading fits)
  double margin = 300.0;         // [m] the grid spans the start and berth grown by this
  int max_regions = 24;
  // [m/s] the pace along the path at which the controller hands the plan's nodes from one region
  // to the next (by their time along the horizon).
  double nominal_speed = 1.0;
  // true: nodes are handed on at the nominal pace alone, whether or not the plan can be there by
  // then (before session 12; a vessel still turning then backs into a slip). false: only where
  // the warm start's plan already has S_b in the next stage (docs/formulation.md).
  bool hand_over_at_pace = false;
  // [m] the path's last leg comes in straight along the berth's heading from this far astern of
  // the berth (halved where its S_b would not be clear of land; none when it would be shorter
  // than half the vessel's length); < 0: the vessel's length, or twice it where no chain of
  // regions can be had with one (a slip's mouth reached from across it). 0: none.
  double final_leg = -1.0;
  // [m] the berth's S_b lies at least this far inside the last region where the water allows
  // (the Controller sets its spatial back-off here, so that the plan can reach the berth).
  double berth_margin = 0.0;
  // Read by the Controller: a vessel held in the safe stop for more than this many steps in a
  // row (past ControllerOptions::max_consecutive_failures) forgets its corridor, and the next
  // step plans one from where the vessel is, at most once per replan_interval [s]. A corridor
  // planned from the start can leave the vessel, after a disturbance or a fault, where its
  // regions no longer let any warm solve converge (channel run 906 of the fault-tolerant
  // configuration: 644 steps at rest, then S_b onto the land; docs/benchmarks.md, "Session 33").
  // A run whose safe stop is shorter is unchanged. 0: never.
  int replan_after_safe_stops = 20;
  double replan_interval = 60.0;  // [s]
  // Read by the Controller: after a fault, where it would hold because the plans no longer reach
  // the berth (ControllerOptions::hold_after_plans), it first forgets the corridor and plans one
  // from where the vessel is (at most once per replan_interval), and holds only if the plans
  // from that one do not reach either. The corridor planned before the fault can be what they
  // cannot follow with the thrust that is left (marina runs 18, 23, 24, 37, 46, 48 of
  // data/campaigns/marina_faults.json, azimuth 1 lost or stuck: held 13-160 m off the
  // berth, which each reaches from there on a new corridor; docs/benchmarks.md, "Session 34").
  // A run that never comes to hold is unchanged. false: hold at once.
  bool replan_before_holding = true;
  SafeRegionOptions region;
  bool IsValid(std::string* error) const;
};

struct Corridor {
  std::vector<Eigen::Vector2d> path;      // the taut coarse path, start to berth, NED [m]
  std::vector<ConvexRegion> regions;      // in order along the path
  std::vector<ConvexRegion> overlaps;     // overlaps[i]: regions[i] and regions[i + 1] both
  std::vector<Eigen::Vector3d> links;     // links[i]: a pose [x, y, psi] whose S_b lies in overlaps[i]
  std::vector<double> link_arc;           // [m] the links' distance along the path
  // [rad] links[i]: the heading to enter regions[i + 1] with where S_b cannot turn in it: the
  // berth's for the berth's region, the path's course otherwise (a link's own heading may differ).
  std::vector<double> link_course;
  std::vector<bool> room_to_turn;         // room_to_turn[i]: S_b turns a full circle somewhere in regions[i]
  // The most faces of any region or overlap: the NLP's rows per spatial node and S_b vertex.
  int max_faces() const;
  // Stage q: regions[q / 2] for even q, overlaps[q / 2] for odd q; 2 * regions.size() - 1 stages.
  int stage_count() const { return 2 * static_cast<int>(regions.size()) - 1; }
  const ConvexRegion& stage(int q) const { return q % 2 == 0 ? regions[q / 2] : overlaps[q / 2]; }
  // Distance along the path of the point of the path nearest `point`, searched in [from, to].
  double arc_of(const Eigen::Vector2d& point, double from = 0.0, double to = 1e300) const;
  // The stage a pose at distance `arc` along the path is in: 2 i in region i's stretch.
  int stage_at_arc(double arc) const;
  // Whether a vessel at `heading` [rad] may be handed into stage q >= 1: always where the region
  // it leads into has room to turn S_b or the region it leaves has none, else only within 90
  // degrees of link_course (a vessel that cannot turn there must arrive turned).
  bool may_enter(int stage, double heading) const;
};

// `boundary`: the safety boundary S_b, body frame. Poses [x, y, psi], NED.
Corridor plan_corridor(const std::vector<LandPolygon>& land, const std::vector<Eigen::Vector2d>& boundary,
                       const Eigen::Vector3d& start, const Eigen::Vector3d& berth, const CorridorOptions& options = {});

}  // namespace dockmpc
