#include "regions/region_planner.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "dockmpc/vessel.hpp"
#include "regions/safe_region.hpp"

namespace dockmpc::internal {

RegionPlanner::RegionPlanner(const DockingProblem& problem, const RegionOptions& options,
                             std::vector<Eigen::Vector2d> boundary)
    : options_(options),
      land_(problem.land),
      berth_(problem.dock_pose),
      astern_limit_(problem.astern_limit),
      boundary_(std::move(boundary)) {}

// Stern first, no faster than the problem's astern limit (measured: basin water run 113, targets
// drawn ahead at the nominal 1.5 m/s of a vessel limited to 0.5 m/s astern, weaved +-25 deg in
// the channel and put the hull 6.96 m onto the bank).
double RegionPlanner::pace() const {
  return astern_ ? std::min(options_.corridor.nominal_speed, astern_limit_) : options_.corridor.nominal_speed;
}

int RegionPlanner::faces_needed(const DockingProblem& problem, const RegionOptions& options) {
  switch (options.source) {
    case RegionSource::kGiven: return problem.region_faces;
    case RegionSource::kCorridor: return std::max(problem.region_faces, options.corridor.region.max_faces);
    case RegionSource::kSensed: return std::max(problem.region_faces, options.sensed.max_faces);
  }
  return problem.region_faces;
}

std::vector<Eigen::Vector2d> RegionPlanner::placeholder_region(const DockingProblem& problem) {
  if (!problem.region.empty()) return problem.region;
  const Eigen::Vector2d c = problem.dock_pose.head<2>();
  constexpr double kHalf = 1e4;
  return {c + Eigen::Vector2d(-kHalf, -kHalf), c + Eigen::Vector2d(kHalf, -kHalf), c + Eigen::Vector2d(kHalf, kHalf),
          c + Eigen::Vector2d(-kHalf, kHalf)};
}

void RegionPlanner::reset() {
  corridor_.reset();
  hold_.reset();
  assigns_until_retry_ = 0;
  corridor_error_.clear();
  route_.reset();
  route_progress_ = 0.0;
  astern_ = false;
  stage_ = 0;
  progress_ = 0.0;
  has_scan_ = false;
  sensed_.reset();
}

void RegionPlanner::set_scan(const RangeScan& scan) {
  scan_ = scan;
  has_scan_ = true;
}

const std::vector<LandPolygon>* RegionPlanner::charted_land() const {
  return options_.source == RegionSource::kCorridor ? &land_ : nullptr;
}

const ConvexRegion* RegionPlanner::current() const {
  if (options_.source == RegionSource::kCorridor && corridor_) return &corridor_->stage(stage_);
  if (options_.source == RegionSource::kCorridor && hold_) return &*hold_;
  if (options_.source == RegionSource::kSensed && sensed_) return &*sensed_;
  return nullptr;
}

void RegionPlanner::assign(const Eigen::VectorXd& state, double first_interval_s, bool guide, DockingSolver& solver,
                           const HandOver& hand_over) {
  if (options_.source == RegionSource::kCorridor) {
    follow_corridor(state, first_interval_s, solver, hand_over);
    if (guide && route_) guide_along_route(state, first_interval_s, solver);
  }
  if (options_.source == RegionSource::kSensed) use_scan(state, solver);
}

// The vessel's stage: the farthest of the next two (overlap, next region) that holds its S_b,
// never back. Node n's stage: the one the path reaches at the nominal pace by the node's time,
// at most one more than the node before (so the plan passes through each overlap), never
// behind the vessel's, and ahead of the node before only where the warm start's plan already
// has S_b in it then (HandOver). Handed on at the pace alone, a node whose S_b cannot be there
// yet (a vessel still turning towards a slip) makes backing in the cheapest plan (measured: 5
// of 32 marina starts backed into the slip and jammed 10-14 m short); handed on by the plan's
// own progress, the route's pull moves the plan on, and where it does not (a plan pressed
// into a face a few metres off the next stage), the pace does.
void RegionPlanner::follow_corridor(const Eigen::VectorXd& state, double first_interval_s, DockingSolver& solver,
                                    const HandOver& hand_over) {
  const Eigen::Vector3d pose = state.head<3>();
  if (!corridor_ && !plan_corridor_from(pose)) {
    hold_in_place(pose, solver);
    return;
  }
  const Corridor& corridor = *corridor_;
  constexpr double kBehind = 50.0, kAhead = 300.0;  // [m] the window the vessel's progress is searched in
  progress_ = std::max(progress_, corridor.arc_of(pose.head<2>(), progress_ - kBehind, progress_ + kAhead));
  const std::vector<Eigen::Vector2d> here = placed(boundary_, pose);
  for (int q = std::min(stage_ + 2, corridor.stage_count() - 1); q > stage_; --q)
    // Turned as it must be there (Corridor::may_enter), unless the stage it is in has lost it.
    if (holds(corridor.stage(q), here) && (may_enter(q, pose(2)) || !holds(corridor.stage(stage_), here))) {
      stage_ = q;
      break;
    }
  int previous = stage_;
  for (int node = 0; node < solver.spatial_node_count(); ++node) {
    const double time = solver.spatial_node_time(node, first_interval_s);
    const int target = corridor.stage_at_arc(progress_ + pace() * time);
    int q = std::clamp(target, previous, std::min(previous + 1, corridor.stage_count() - 1));
    // Stuck, a node is pushed into an overlap (odd q: a stage inside both regions) without the
    // plan there, never into the next region itself, whose faces alone would let S_b across the
    // land the region it leaves keeps out (measured: 2 of 32 marina starts swept the bow 10 m
    // over a finger's head so).
    const bool pushed = options_.corridor.hand_over_at_pace || (hand_over.at_pace && q % 2 == 1);
    if (q > previous && !pushed) {
      const Eigen::Vector3d planned = planned_pose(hand_over.plan, hand_over.plan_age + time, pose, solver);
      if (!holds(corridor.stage(q), placed(boundary_, planned)) || !may_enter(q, planned(2))) q = previous;
    }
    if (!solver.set_node_region(node, corridor.stage(q)))
      throw NoSafeRegion("corridor stage " + std::to_string(q) + " has more faces than the NLP has room for");
    previous = q;
  }
}

// Corridor::may_enter for a vessel on this route: stern first, the course it must keep into a
// region without room to turn is the path's reversed (the berth's own into the berth's region).
bool RegionPlanner::may_enter(int stage, double heading) const {
  const bool goal_link = (stage - 1) / 2 + 2 == static_cast<int>(corridor_->regions.size());
  return corridor_->may_enter(stage, astern_ && !goal_link ? heading + std::numbers::pi : heading);
}

Eigen::Vector3d RegionPlanner::planned_pose(const SolveResult* plan, double time, const Eigen::Vector3d& otherwise,
                                            const DockingSolver& solver) {
  if (!plan) return otherwise;
  if (planned_.size() != solver.state_size()) planned_.resize(solver.state_size());  // once
  solver.state_at(*plan, time, planned_);
  return planned_.head<3>();
}

// Plans the corridor from `pose` (and the route along it); false when none can be had. Then it is
// tried again only every kRetryAssigns solves, from wherever the vessel has got to.
bool RegionPlanner::plan_corridor_from(const Eigen::Vector3d& pose) {
  constexpr int kRetryAssigns = 10;
  if (assigns_until_retry_ > 0) {
    --assigns_until_retry_;
    return false;
  }
  try {
    corridor_ = plan_corridor(land_, boundary_, pose, berth_, options_.corridor);
  } catch (const NoSafeRegion& e) {
    assigns_until_retry_ = kRetryAssigns - 1;
    corridor_error_ = e.what();
    return false;
  }
  hold_.reset();
  corridor_error_.clear();
  stage_ = 0;
  progress_ = 0.0;
  route_progress_ = 0.0;
  astern_ = false;
  // One region holding start and berth: the berth is in plain sight, and the paper's pose cost
  // (every node drawn to the berth) docks at the vessel's own pace (measured: Trondheim from its
  // land in 190 s; drawn along the route at the nominal 1 m/s, 410 s). So too where the start's
  // region holds the berth's S_b but not with the berth margin, and the chain goes on into the
  // goal only for that (measured: channel water run 514 docked at 333.7 s along the route, 170.3 s
  // drawn to the berth).
  const bool in_plain_sight = holds(corridor_->regions.front(), placed(boundary_, berth_));
  if (options_.route.enabled && !in_plain_sight) {
    const double clearance = options_.corridor.path_clearance > 0.0 ? options_.corridor.path_clearance
                                                                    : internal::circumradius(boundary_);
    // The route's corners rounded only where the corridor has room for the vessel along the arc
    // (measured: a 60 m arc into a slip left both regions, and the bow jammed into the first's face).
    const Corridor& corridor = *corridor_;
    auto fits = [&](const Eigen::Vector3d& at) {
      const std::vector<Eigen::Vector2d> b = placed(boundary_, at);
      return std::any_of(corridor.regions.begin(), corridor.regions.end(),
                         [&](const ConvexRegion& region) { return holds(region, b); });
    };
    route_.emplace(corridor.path, berth_(2), land_, clearance, options_.route, fits);
    // A vessel that cannot turn where it starts and points more than 90 degrees off the way in
    // goes stern first (measured: basin water run 190, bow drawn along the channel, turned its
    // 84 m S_b in the 70 m channel, the plan's slack 24 m and the hull 20.7 m onto the bank).
    astern_ = options_.route.astern && !corridor.room_to_turn.front() &&
              std::abs(wrap_heading(pose(2) - route_->tangent_heading(0.0))) > 0.5 * std::numbers::pi;
  }
  return true;
}

// No corridor: every node keeps S_b in one region grown around the vessel's own (from the first
// failed plan, kept while the vessel's S_b stays in it), drawn to the berth inside it, so that a
// vessel whose corridor cannot be had stays clear of land instead of coasting with idle
// thrusters (measured: a breakwater start coasted 9 m onto the shore that way). Throws
// NoSafeRegion when S_b is already too near land for any region.
void RegionPlanner::hold_in_place(const Eigen::Vector3d& pose, DockingSolver& solver) {
  const std::vector<Eigen::Vector2d> here = placed(boundary_, pose);
  if (!hold_ || !holds(*hold_, here)) hold_ = safe_region(land_, here, berth_.head<2>(), options_.corridor.region);
  for (int node = 0; node < solver.spatial_node_count(); ++node)
    if (!solver.set_node_region(node, *hold_))
      throw NoSafeRegion("the region held without a corridor has more faces than the NLP has room for");
  solver.use_dock_pose_targets();
}

// Node n's target: the route's reference pose at the vessel's progress plus the nominal pace
// times the node's time (the berth beyond the route's end), its heading on the branch of the
// vessel's own heading at its progress, so that the plan turns the way the route does.
void RegionPlanner::guide_along_route(const Eigen::VectorXd& state, double first_interval_s, DockingSolver& solver) {
  const Route& route = *route_;
  constexpr double kBehind = 50.0, kAhead = 300.0;  // [m] the window the vessel's progress is searched in
  route_progress_ = std::max(route_progress_, route.arc_of(state.head<2>(), route_progress_ - kBehind,
                                                           route_progress_ + kAhead));
  const double branch = route_branch(state(kHeading));
  for (int node = 0; node < solver.cost_node_count(); ++node)
    solver.set_node_target(node, route_pose(branch, solver.cost_node_time(node, first_interval_s)));
}

double RegionPlanner::route_branch(double heading) const {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  return kTwoPi * std::round((heading - route_->reference(route_progress_, astern_)(2)) / kTwoPi);
}

Eigen::Vector3d RegionPlanner::route_pose(double branch, double time) const {
  Eigen::Vector3d pose = route_->reference(route_progress_ + pace() * time, astern_);
  pose(2) += branch;
  return pose;
}

void RegionPlanner::use_scan(const Eigen::VectorXd& state, DockingSolver& solver) {
  if (!has_scan_) throw NoSafeRegion("no range scan yet to build the region from");
  try {
    sensed_ = safe_region_from_scan(scan_, placed(boundary_, state.head<3>()), berth_.head<2>(), options_.sensed);
  } catch (const NoSafeRegion&) {
    if (!sensed_) throw;  // the last region found stays in use until a scan yields another
  }
  if (!solver.set_region(*sensed_)) throw NoSafeRegion("the sensed region has more faces than the NLP has room for");
}

}  // namespace dockmpc::internal
