// Which region each spatial node of the next solve keeps S_b in (ControllerOptions::regions):
// the problem's own, a corridor's (planned once, from the first state it sees, to the berth),
// or the region built from the latest range scan. With a corridor it also guides the plan along
// its route (RegionOptions::route): each cost node's target is the route's pose the vessel would
// reach at the nominal speed (astern: no more than the astern limit) by the node's time, from the vessel's progress along the route.
// Where no corridor can be had, every node keeps one region grown around the vessel's S_b (and the
// corridor is tried again every few solves). Owned by the Controller; throws NoSafeRegion when no
// region can be had at all (the controller turns that into a fallback).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "dockmpc/region_options.hpp"
#include "dockmpc/corridor.hpp"
#include "dockmpc/range_sensor.hpp"
#include "dockmpc/solver.hpp"

namespace dockmpc::internal {

// How a spatial node moves on to the corridor's next stage (docs/formulation.md, "Assignment by
// time along the horizon"): never ahead of the nominal pace, and only where `plan` (the solve's
// warm start, made plan_age seconds ago) already has S_b in that stage at the node's time; the
// vessel's own S_b stands in for a missing plan. With at_pace (a vessel that makes no progress:
// its plan may never reach the next stage by itself), into an overlap at the nominal pace alone.
struct HandOver {
  const SolveResult* plan = nullptr;
  double plan_age = 0.0;  // [s]
  bool at_pace = false;
};

class RegionPlanner {
 public:
  RegionPlanner(const DockingProblem& problem, const RegionOptions& options, std::vector<Eigen::Vector2d> boundary);

  // Sets every spatial node's region in `solver` for a solve from `state` (NED pose first) on the
  // grid whose first interval is first_interval_s, and with `guide` and a route every cost node's
  // target, with nodes handed on from stage to stage as `hand_over` says. Does nothing for
  // RegionSource::kGiven.
  void assign(const Eigen::VectorXd& state, double first_interval_s, bool guide, DockingSolver& solver,
              const HandOver& hand_over = {});
  void set_scan(const RangeScan& scan);
  // Forgets the corridor and the scan (a new docking).
  void reset();

  const Corridor* corridor() const { return corridor_ ? &*corridor_ : nullptr; }
  const Route* route() const { return route_ ? &*route_ : nullptr; }
  // Why no corridor could be had (empty while one is in use or none was needed).
  const std::string& corridor_error() const { return corridor_error_; }
  double route_progress() const { return route_progress_; }
  // The 2 pi k that puts the route's reference heading at the vessel's progress nearest `heading`,
  // and the reference pose `time` seconds ahead at the pace (pace()) from that progress, its heading
  // on that branch (a route must exist).
  double route_branch(double heading) const;
  // Whether the route is followed stern first: decided with the corridor, for a vessel that
  // starts in a region without room to turn (Corridor::room_to_turn) more than 90 degrees off the
  // route's heading; the route's reference headings are then reversed (Route::reference).
  bool astern() const { return astern_; }
  Eigen::Vector3d route_pose(double branch, double time) const;
  // [m/s] the pace the route's targets and the hand-over advance at: the corridor's nominal
  // speed, stern first no more than the problem's astern limit.
  double pace() const;
  // The region the vessel is in (the corridor stage it has reached, or the sensed region); null before the first assign.
  const ConvexRegion* current() const;
  int stage() const { return stage_; }
  // The land the regions are planned from (RegionSource::kCorridor); null where the controller
  // knows only a given region or its range scans.
  const std::vector<LandPolygon>* charted_land() const;

  // The NLP's rows per node and S_b vertex that these options need, and a placeholder region
  // for building the NLP when the problem has none (never planned in: assign() comes first).
  static int faces_needed(const DockingProblem& problem, const RegionOptions& options);
  static std::vector<Eigen::Vector2d> placeholder_region(const DockingProblem& problem);

 private:
  bool plan_corridor_from(const Eigen::Vector3d& pose);
  bool may_enter(int stage, double heading) const;
  void hold_in_place(const Eigen::Vector3d& pose, DockingSolver& solver);
  void follow_corridor(const Eigen::VectorXd& state, double first_interval_s, DockingSolver& solver,
                       const HandOver& hand_over);
  // The warm start's pose `time` after it was made (`otherwise` without one).
  Eigen::Vector3d planned_pose(const SolveResult* plan, double time, const Eigen::Vector3d& otherwise,
                               const DockingSolver& solver);
  void guide_along_route(const Eigen::VectorXd& state, double first_interval_s, DockingSolver& solver);
  void use_scan(const Eigen::VectorXd& state, DockingSolver& solver);

  RegionOptions options_;
  std::vector<LandPolygon> land_;
  Eigen::Vector3d berth_;
  double astern_limit_;  // [m/s] DockingProblem::astern_limit
  std::vector<Eigen::Vector2d> boundary_;
  std::optional<Corridor> corridor_;
  std::optional<ConvexRegion> hold_;  // while no corridor can be had
  int assigns_until_retry_ = 0;       // of the corridor's planning
  std::string corridor_error_;        // why the last attempt failed
  int stage_ = 0;
  double progress_ = 0.0;  // [m] along the corridor's path
  Eigen::VectorXd planned_;  // a state of the warm start's plan (sized on first use)
  std::optional<Route> route_;
  double route_progress_ = 0.0;  // [m] along the route
  bool astern_ = false;          // the route is followed stern first (astern())
  RangeScan scan_;
  bool has_scan_ = false;
  std::optional<ConvexRegion> sensed_;
};

}  // namespace dockmpc::internal
