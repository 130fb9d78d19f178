// The way in: a reference route from the start to the berth, and the poses the plan is drawn to
// along it (docs/formulation.md, "Route guidance").
//
// A Route is a corridor's taut path with its corners rounded by circular arcs (as large as
// corner_radius allows while an arc keeps the clearance its two legs keep from land, and no
// larger than half of either leg), sampled every `spacing` metres; its heading is the tangent's,
// continuous along the route (no wrap). reference(arc) is the pose the plan is drawn to at a
// distance `arc` along it: the route's point, with its tangent heading turning smoothly to the
// berth's over the last `approach` metres; at and beyond the end, the berth pose itself, so that
// near the berth route guidance is the paper's pose cost. Astern, the pose is the same but the
// heading is the tangent's reverse (stern first), turning to the berth's over the approach.
#pragma once

#include <Eigen/Core>
#include <string>
#include <functional>
#include <vector>

#include "dockmpc/land.hpp"

namespace dockmpc {

struct RouteOptions {
  // With regions from a corridor, the plan's cost nodes are drawn to the route ahead of the
  // vessel (off: to the berth, as with a given region).
  bool enabled = true;
  double corner_radius = 60.0;  // [m] the largest arc rounding a corner
  double approach = 150.0;      // [m] the last stretch over which the heading turns to the berth's
  double spacing = 1.0;         // [m] between the route's samples
  // A vessel that starts where it cannot turn, pointing more than 90 degrees off the route, follows
  // it stern first. Off by default: measured on the basin's 200 (docs/benchmarks.md, "Session 15"),
  // it docked run 190 that put the hull on land bow first, but its stern-first tracking weaves
  // +-25 deg in the channel, and run 113 put the hull 6.96 m onto the bank that way.
  bool astern = false;
  bool IsValid(std::string* error) const;
};

class Route {
 public:
  // `path`: NED points from the start to the berth (at least two, finite); `berth_heading` [rad];
  // `clearance` [m]: the most an arc must keep from land (less where its legs keep less).
  // Throws std::invalid_argument for bad options or a path of fewer than two points.
  // `fits` (optional): whether the vessel may stand at a pose [x, y, psi]; a corner's arc is
  // rounded only as widely as keeps every pose along it, at the arc's heading, where it fits.
  Route(const std::vector<Eigen::Vector2d>& path, double berth_heading, const std::vector<LandPolygon>& land,
        double clearance, const RouteOptions& options = {},
        const std::function<bool(const Eigen::Vector3d&)>& fits = {});

  double length() const { return arc_.back(); }
  // At `arc` metres along the route, clamped to [0, length()]: the point, the tangent heading
  // (continuous along the route), the reference pose.
  Eigen::Vector2d point(double arc) const;
  double tangent_heading(double arc) const;
  Eigen::Vector3d reference(double arc, bool astern = false) const;
  // The distance along the route of its point nearest `point`, searched in [from, to].
  double arc_of(const Eigen::Vector2d& point, double from = 0.0, double to = 1e300) const;
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  // The corners' radii, one per interior corner of the path (0: left sharp, no arc was clear).
  const std::vector<double>& corner_radii() const { return radii_; }

 private:
  int sample_before(double arc) const;

  RouteOptions options_;
  std::vector<Eigen::Vector2d> points_;
  std::vector<double> arc_;      // [m] at each sample
  std::vector<double> heading_;  // [rad] of the leg from each sample to the next, unwrapped
  std::vector<double> radii_;
  double berth_heading_;         // on the branch nearest the route's final heading
  double astern_berth_heading_;  // on the branch nearest its reverse
};

}  // namespace dockmpc
