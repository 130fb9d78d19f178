#include "dockmpc/route.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "dockmpc/geometry.hpp"
#include "dockmpc/model/field_error.hpp"
#include "regions/geometry.hpp"
#include "regions/safe_region.hpp"

namespace dockmpc {
namespace {

using internal::Point;
using internal::Segment;

// The arc rounding the corner at `corner` between unit directions `in` and `out`, tangent to
// both legs at `t` from the corner, sampled at most `spacing` apart (its ends included).
std::vector<Point> corner_arc(const Point& corner, const Point& in, const Point& out, double radius, double spacing) {
  const double turn = std::acos(std::clamp(in.dot(out), -1.0, 1.0));
  const double side = internal::cross(in, out) > 0.0 ? 1.0 : -1.0;
  const Point first = corner - radius * std::tan(0.5 * turn) * in;
  const Point centre = first + side * radius * Point(-in.y(), in.x());
  const Point from = first - centre;
  const double start = std::atan2(from.y(), from.x());
  const int pieces = std::max(1, static_cast<int>(std::ceil(radius * turn / spacing)));
  std::vector<Point> arc;
  for (int i = 0; i <= pieces; ++i) {
    const double angle = start + side * turn * i / pieces;
    arc.push_back(centre + radius * Point(std::cos(angle), std::sin(angle)));
  }
  return arc;
}

double smoothstep(double w) {
  w = std::clamp(w, 0.0, 1.0);
  return w * w * (3.0 - 2.0 * w);
}

}  // namespace

bool RouteOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(corner_radius >= 0.0) || !std::isfinite(corner_radius))
    return fail("corner_radius_m: must be finite and >= 0, got " + format_number(corner_radius));
  if (!(approach >= 0.0) || !std::isfinite(approach))
    return fail("approach_m: must be finite and >= 0, got " + format_number(approach));
  if (!(spacing > 0.0) || !std::isfinite(spacing) || spacing > 100.0)
    return fail("spacing_m: must be in (0, 100], got " + format_number(spacing));
  return true;
}

Route::Route(const std::vector<Eigen::Vector2d>& path, double berth_heading, const std::vector<LandPolygon>& land,
             double clearance, const RouteOptions& options, const std::function<bool(const Eigen::Vector3d&)>& fits)
    : options_(options) {
  std::string error;
  if (!options.IsValid(&error)) throw_field_error("route", error);
  std::vector<Point> corners;
  for (const Point& p : path) {
    if (!p.allFinite()) throw_field_error("route", "path points must be finite");
    if (corners.empty() || (p - corners.back()).norm() > 1e-9) corners.push_back(p);
  }
  if (corners.size() < 2) throw_field_error("route", "needs a path of at least two distinct points");
  if (!std::isfinite(berth_heading)) throw_field_error("route", "berth heading must be finite");
  const std::vector<Segment> land_edges = internal::edges(internal::land_polygons(land));
  const int legs = static_cast<int>(corners.size()) - 1;
  std::vector<double> leg_clearance(legs);
  for (int i = 0; i < legs; ++i) leg_clearance[i] = internal::distance(land_edges, {corners[i], corners[i + 1]});

  // The corners rounded: straight to each arc's first point, along the arc, on to the next.
  std::vector<Point> outline{corners.front()};
  auto straight_to = [&](const Point& end) {
    const Point from = outline.back();
    const int pieces = std::max(1, static_cast<int>(std::ceil((end - from).norm() / options.spacing)));
    for (int i = 1; i <= pieces; ++i) outline.push_back(from + (end - from) * (static_cast<double>(i) / pieces));
  };
  for (int c = 1; c < legs; ++c) {
    const Point in = (corners[c] - corners[c - 1]).normalized(), out = (corners[c + 1] - corners[c]).normalized();
    const double turn = std::acos(std::clamp(in.dot(out), -1.0, 1.0));
    const double room = 0.5 * std::min((corners[c] - corners[c - 1]).norm(), (corners[c + 1] - corners[c]).norm());
    const double needed = std::min({clearance, leg_clearance[c - 1], leg_clearance[c]}) - 1e-6;
    double radius = 0.0;
    std::vector<Point> arc;
    if (turn > 1e-6 && turn < std::numbers::pi - 1e-6) {
      for (double r = std::min(options.corner_radius, room / std::tan(0.5 * turn)); r >= 1.0; r *= 0.5) {
        std::vector<Point> candidate = corner_arc(corners[c], in, out, r, options.spacing);
        double nearest = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i + 1 < candidate.size(); ++i)
          nearest = std::min(nearest, internal::distance(land_edges, {candidate[i], candidate[i + 1]}));
        bool fitting = nearest >= needed;  // the poses are asked only of an arc clear of land
        for (std::size_t i = 0; fits && fitting && i + 1 < candidate.size(); ++i) {
          const Point d = candidate[i + 1] - candidate[i];
          fitting = fits({candidate[i].x(), candidate[i].y(), std::atan2(d.y(), d.x())});
        }
        if (fitting) {
          radius = r;
          arc = std::move(candidate);
          break;
        }
      }
    }
    radii_.push_back(radius);
    if (radius == 0.0) {
      straight_to(corners[c]);
      continue;
    }
    straight_to(arc.front());
    outline.insert(outline.end(), arc.begin() + 1, arc.end());
  }
  straight_to(corners.back());

  for (const Point& p : outline)
    if (points_.empty() || (p - points_.back()).norm() > 1e-9) points_.push_back(p);
  arc_.assign(points_.size(), 0.0);
  heading_.assign(points_.size() - 1, 0.0);
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    const Point d = points_[i + 1] - points_[i];
    arc_[i + 1] = arc_[i] + d.norm();
    const double raw = std::atan2(d.y(), d.x());
    heading_[i] = i == 0 ? raw : heading_[i - 1] + wrap_heading(raw - heading_[i - 1]);
  }
  berth_heading_ = heading_.back() + wrap_heading(berth_heading - heading_.back());
  astern_berth_heading_ = heading_.back() + std::numbers::pi + wrap_heading(berth_heading - heading_.back() - std::numbers::pi);
}

int Route::sample_before(double arc) const {
  const int i = static_cast<int>(std::upper_bound(arc_.begin(), arc_.end(), arc) - arc_.begin()) - 1;
  return std::clamp(i, 0, static_cast<int>(points_.size()) - 2);
}

Eigen::Vector2d Route::point(double arc) const {
  arc = std::clamp(arc, 0.0, length());
  const int i = sample_before(arc);
  const double t = std::clamp((arc - arc_[i]) / (arc_[i + 1] - arc_[i]), 0.0, 1.0);
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

// Between the midpoints of consecutive legs the heading is interpolated linearly, so that it is
// continuous along the route (a leg's own heading is constant).
double Route::tangent_heading(double arc) const {
  arc = std::clamp(arc, 0.0, length());
  const int i = sample_before(arc);
  const double middle = 0.5 * (arc_[i] + arc_[i + 1]);
  const int j = arc < middle ? i - 1 : i + 1;
  if (j < 0 || j >= static_cast<int>(heading_.size())) return heading_[i];
  const double other_middle = 0.5 * (arc_[j] + arc_[j + 1]);
  const double t = (arc - middle) / (other_middle - middle);
  return heading_[i] + t * (heading_[j] - heading_[i]);
}

Eigen::Vector3d Route::reference(double arc, bool astern) const {
  const double berth = astern ? astern_berth_heading_ : berth_heading_;
  if (arc >= length()) return {points_.back().x(), points_.back().y(), berth};
  const Point p = point(arc);
  const double course = tangent_heading(arc) + (astern ? std::numbers::pi : 0.0);
  const double w = options_.approach > 0.0 ? smoothstep(1.0 - (length() - arc) / options_.approach) : 0.0;
  // One branch of the berth heading for the whole approach (the one nearest the route's final
  // heading, or its reverse astern), so that the reference heading is continuous.
  return {p.x(), p.y(), course + w * (berth - course)};
}

double Route::arc_of(const Eigen::Vector2d& point, double from, double to) const {
  return internal::nearest_arc(points_, point, from, to);
}

}  // namespace dockmpc
