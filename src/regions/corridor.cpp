#include "dockmpc/corridor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <utility>
#include <vector>

#include "dockmpc/geometry.hpp"
#include "dockmpc/model/field_error.hpp"
#include "regions/geometry.hpp"
#include "regions/safe_region.hpp"

namespace dockmpc {
namespace {

using internal::Point;
using internal::Polygon;
using internal::Segment;

std::string pose_text(const Eigen::Vector3d& pose) {
  return "(" + format_number(pose(0)) + ", " + format_number(pose(1)) + ")";
}

// Half the largest extent of the body along its own x axis (half a ship's length).
double half_length(const Polygon& body) {
  double low = 0.0, high = 0.0;
  for (const Point& p : body) low = std::min(low, p.x()), high = std::max(high, p.x());
  return 0.5 * (high - low);
}

// The convex polygon grown by at least `margin` on every side: the hull of each vertex moved
// `margin / cos(pi / 16)` in 16 directions (an inscribed 16-gon's inradius is margin).
Polygon dilated(const Polygon& convex, double margin) {
  if (margin <= 0.0) return convex;
  constexpr int kDirections = 16;
  const double reach = margin / std::cos(std::numbers::pi / kDirections);
  std::vector<Point> points;
  for (const Point& v : convex)
    for (int i = 0; i < kDirections; ++i) {
      const double angle = 2.0 * std::numbers::pi * (i + 0.5) / kDirections;
      points.push_back(v + reach * Point(std::cos(angle), std::sin(angle)));
    }
  return internal::simplified(internal::convex_hull(points));
}

// The chain's goal: grown from the berth's S_b with `margin` to spare on every side, so that the
// plan can put S_b on the berth inside its back-off.
ConvexRegion berth_region(const std::vector<LandPolygon>& land, const Polygon& berth_boundary, const Point& towards,
                          double margin, const SafeRegionOptions& options) {
  return safe_region(land, dilated(berth_boundary, margin), towards, options);
}

// Half the smallest width of a convex polygon: over its edges, the farthest vertex from the edge's line.
double half_width(const Polygon& convex) {
  double smallest = std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(convex.size());
  for (int e = 0; e < n; ++e) {
    const Point edge = convex[(e + 1) % n] - convex[e];
    const Point normal = outward_normal(edge);
    double widest = 0.0;
    for (const Point& p : convex) widest = std::max(widest, std::abs(normal.dot(p - convex[e])));
    smallest = std::min(smallest, widest);
  }
  return 0.5 * smallest;
}

bool on_land(const std::vector<Polygon>& land, const Point& p) {
  for (const Polygon& polygon : land)
    if (internal::contains(polygon, p)) return true;
  return false;
}

// A* over the grid (8 neighbours). A cell nearer land than `narrowest` is blocked, except under
// the start's and the berth's S_b, so that a path can leave a start or reach a berth close to a
// quay; between `narrowest` and `clearance` a step costs more the nearer land it is, so the path
// keeps `clearance` wherever the water allows.
std::vector<Point> grid_path(const std::vector<Polygon>& land, const std::vector<Segment>& land_edges,
                             const Polygon& start_boundary, const Polygon& berth_boundary, const Point& start,
                             const Point& berth, double narrowest, double clearance, const CorridorOptions& options) {
  const Point low = start.cwiseMin(berth).array() - options.margin;
  const Point high = start.cwiseMax(berth).array() + options.margin;
  const double cell = options.grid_cell;
  const int nx = static_cast<int>(std::ceil((high.x() - low.x()) / cell)) + 1;
  const int ny = static_cast<int>(std::ceil((high.y() - low.y()) / cell)) + 1;
  if (static_cast<double>(nx) * ny > 4e6)
    throw_field_error("corridor.grid_cell_m", "gives more than 4 million cells; make it coarser, got " + format_number(cell));
  auto centre = [&](int i, int j) { return Point(low.x() + i * cell, low.y() + j * cell); };
  // Per cell: 0 blocked, else the factor a step into it costs (1 in open water).
  std::vector<double> penalty(static_cast<std::size_t>(nx) * ny);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const Point p = centre(i, j);
      const double d = on_land(land, p) ? 0.0 : internal::distance(land_edges, {p, p});
      const bool under_ends = internal::contains(start_boundary, p) || internal::contains(berth_boundary, p);
      penalty[i * ny + j] = (d < narrowest && !under_ends) ? 0.0 : 1.0 + 10.0 * std::max(0.0, clearance - d) / clearance;
    }
  auto index_of = [&](const Point& p) {
    const int i = std::clamp(static_cast<int>(std::lround((p.x() - low.x()) / cell)), 0, nx - 1);
    const int j = std::clamp(static_cast<int>(std::lround((p.y() - low.y()) / cell)), 0, ny - 1);
    return i * ny + j;
  };
  const int source = index_of(start), target = index_of(berth);
  penalty[source] = std::max(penalty[source], 1.0);
  penalty[target] = std::max(penalty[target], 1.0);
  std::vector<double> cost(penalty.size(), std::numeric_limits<double>::infinity());
  std::vector<int> parent(penalty.size(), -1);
  auto heuristic = [&](int c) { return (centre(c / ny, c % ny) - centre(target / ny, target % ny)).norm(); };
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[source] = 0.0;
  open.push({heuristic(source), source});
  while (!open.empty()) {
    const auto [estimate, c] = open.top();
    open.pop();
    if (c == target) break;
    if (estimate > cost[c] + heuristic(c) + 1e-9) continue;
    const int i = c / ny, j = c % ny;
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj) {
        const int a = i + di, b = j + dj;
        if ((di == 0 && dj == 0) || a < 0 || b < 0 || a >= nx || b >= ny || penalty[a * ny + b] == 0.0) continue;
        const double step = cell * std::sqrt(double(di * di + dj * dj)) * penalty[a * ny + b];
        if (cost[c] + step < cost[a * ny + b]) {
          cost[a * ny + b] = cost[c] + step;
          parent[a * ny + b] = c;
          open.push({cost[a * ny + b] + heuristic(a * ny + b), a * ny + b});
        }
      }
  }
  if (!std::isfinite(cost[target]))
    throw NoSafeRegion("no corridor: no path for the vessel (" + format_number(narrowest) + " m from land) from " +
                       pose_text({start.x(), start.y(), 0}) + " to the berth at " + pose_text({berth.x(), berth.y(), 0}));
  std::vector<Point> path{berth};
  for (int c = parent[target]; c >= 0 && c != source; c = parent[c]) path.push_back(centre(c / ny, c % ny));
  path.push_back(start);
  std::reverse(path.begin(), path.end());
  return path;
}

// Shortcuts: from each kept point, the farthest later point in straight sight (the line keeps
// the clearance, or as much as its ends have).
std::vector<Point> pulled_taut(const std::vector<Point>& path, const std::vector<Segment>& land_edges, double clearance) {
  auto end_clearance = [&](const Point& p) { return std::min(clearance, internal::distance(land_edges, {p, p})); };
  std::vector<Point> taut{path.front()};
  std::size_t at = 0;
  while (at + 1 < path.size()) {
    std::size_t next = at + 1;
    for (std::size_t j = path.size() - 1; j > at + 1; --j) {
      const double needed = std::min(end_clearance(path[at]), end_clearance(path[j])) - 1e-6;
      if (internal::distance(land_edges, {path[at], path[j]}) >= needed) {
        next = j;
        break;
      }
    }
    taut.push_back(path[next]);
    at = next;
  }
  return taut;
}

struct PathWalk {
  std::vector<Point> points;
  std::vector<double> arc;  // at each point
  explicit PathWalk(std::vector<Point> p) : points(std::move(p)), arc(points.size(), 0.0) {
    for (std::size_t i = 1; i < points.size(); ++i) arc[i] = arc[i - 1] + (points[i] - points[i - 1]).norm();
  }
  double length() const { return arc.back(); }
  int leg(double s) const {
    const int i = static_cast<int>(std::upper_bound(arc.begin(), arc.end(), s) - arc.begin()) - 1;
    return std::clamp(i, 0, static_cast<int>(points.size()) - 2);
  }
  Point at(double s) const {
    const int i = leg(s);
    const double span = arc[i + 1] - arc[i];
    const double t = span > 0.0 ? std::clamp((s - arc[i]) / span, 0.0, 1.0) : 0.0;
    return points[i] + t * (points[i + 1] - points[i]);
  }
  double heading(double s) const {
    const Point d = points[leg(s) + 1] - points[leg(s)];
    return std::atan2(d.y(), d.x());
  }
  // The next corner after s (the berth at the end).
  Point corner_after(double s) const {
    for (std::size_t i = 0; i < points.size(); ++i)
      if (arc[i] > s + 1.0) return points[i];
    return points.back();
  }
};

// Whether somewhere along the path the region holds S_b at every heading from `from` to `to`
// (15 degree steps, either way round): a turn on the spot that fits.
bool turns_within(const ConvexRegion& region, const Polygon& body, const PathWalk& walk, double from, double to,
                  double spacing) {
  const double shorter = wrap_heading(to - from);
  for (double turn : {shorter, shorter - std::copysign(2.0 * std::numbers::pi, shorter)}) {
    const int steps = static_cast<int>(std::ceil(std::abs(turn) / (std::numbers::pi / 12.0)));
    for (double s = 0.0; s <= walk.length(); s += spacing) {
      const Point p = walk.at(s);
      bool fits = true;
      for (int k = 0; k <= steps && fits; ++k)
        fits = internal::holds(region, placed(body, {p.x(), p.y(), from + turn * k / std::max(steps, 1)}));
      if (fits) return true;
    }
  }
  return false;
}

ConvexRegion overlap_of(const ConvexRegion& a, const ConvexRegion& b, const Polygon& link_boundary, int max_faces) {
  const Polygon both = internal::with_at_most(internal::intersection(a.vertices(), b.vertices()), link_boundary, max_faces);
  if (both.size() < 3)
    throw NoSafeRegion("no corridor: the overlap of two regions at the link " +
                       pose_text({link_boundary.front().x(), link_boundary.front().y(), 0.0}) +
                       " cannot be cut to " + std::to_string(max_faces) + " faces around the vessel");
  return ConvexRegion::from_vertices(both, "corridor overlap");
}

}  // namespace

bool CorridorOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(grid_cell > 0.0) || !std::isfinite(grid_cell)) return fail("grid_cell_m: must be finite and > 0, got " + format_number(grid_cell));
  if (!(path_clearance >= 0.0) || !std::isfinite(path_clearance))
    return fail("path_clearance_m: must be finite and >= 0, got " + format_number(path_clearance));
  if (!(margin > 0.0) || !std::isfinite(margin)) return fail("margin_m: must be finite and > 0, got " + format_number(margin));
  if (max_regions < 1 || max_regions > 1000) return fail("max_regions: must be in [1, 1000], got " + std::to_string(max_regions));
  if (!(nominal_speed > 0.0) || !std::isfinite(nominal_speed))
    return fail("nominal_speed_m_s: must be finite and > 0, got " + format_number(nominal_speed));
  if (!std::isfinite(final_leg)) return fail("final_leg_m: must be finite, got " + format_number(final_leg));
  if (!(berth_margin >= 0.0) || !std::isfinite(berth_margin))
    return fail("berth_margin_m: must be finite and >= 0, got " + format_number(berth_margin));
  if (replan_after_safe_stops < 0)
    return fail("replan_after_safe_stops: must be >= 0, got " + std::to_string(replan_after_safe_stops));
  if (!(replan_interval >= 0.0) || !std::isfinite(replan_interval))
    return fail("replan_interval_s: must be finite and >= 0, got " + format_number(replan_interval));
  std::string region_error;
  if (!region.IsValid(&region_error)) return fail("region." + region_error);
  return true;
}

int Corridor::max_faces() const {
  int most = 0;
  for (const ConvexRegion& r : regions) most = std::max(most, r.face_count());
  for (const ConvexRegion& r : overlaps) most = std::max(most, r.face_count());
  return most;
}

double Corridor::arc_of(const Eigen::Vector2d& point, double from, double to) const {
  return internal::nearest_arc(path, point, from, to);
}

int Corridor::stage_at_arc(double arc) const {
  int region = 0;
  while (region < static_cast<int>(link_arc.size()) && arc >= link_arc[region]) ++region;
  return 2 * region;
}

// Held out of a region without room to turn unless turned as it must be there: a start beyond a
// slip's mouth, bow away from the berth, lies in the slip's own region already and was handed
// into it, where it cannot turn, and backed in (measured: marina water runs 35 and 43 jammed 14 m
// short, 158.6 degrees off). Held by the heading alone, a vessel that must back in through a wide
// region stalled (the breakwater's berth faces out of its basin).
bool Corridor::may_enter(int stage, double heading) const {
  const std::size_t link = static_cast<std::size_t>((stage - 1) / 2);
  return room_to_turn[link + 1] || !room_to_turn[link] ||
         std::abs(wrap_heading(heading - link_course[link])) <= 0.5 * std::numbers::pi;
}

namespace {
Corridor plan_chain(const std::vector<LandPolygon>& land, const std::vector<Eigen::Vector2d>& boundary,
                    const Eigen::Vector3d& start, const Eigen::Vector3d& berth, const CorridorOptions& options,
                    double berth_margin, double final_leg);

// Which regions S_b can turn a full circle in: RegionPlanner hands a vessel into the others only
// with the heading it needs there (`Corridor::link_course`).
Corridor with_turning_room(Corridor corridor, const std::vector<Eigen::Vector2d>& boundary) {
  const double swing = internal::circumradius(boundary);
  for (const ConvexRegion& region : corridor.regions) corridor.room_to_turn.push_back(internal::inscribed_radius(region) >= swing);
  return corridor;
}
}  // namespace

// With the berth margin where a chain can be had with it (measured: the basin's goal region then
// holds the berth 1.5 m inside, and the vessel reaches it instead of stopping 0.56 m short), else
// without. The default last leg is the vessel's length, and where no chain can be had with it,
// twice that: in a slip a leg of one length starts with the bow already between the piers, and a
// path that reaches it from across the slip's mouth has no pose in both the region outside and
// the slip's own (measured: 7 of 32 marina starts from the water had no corridor at any step).
Corridor plan_corridor(const std::vector<LandPolygon>& land, const std::vector<Eigen::Vector2d>& boundary,
                       const Eigen::Vector3d& start, const Eigen::Vector3d& berth, const CorridorOptions& options) {
  const double length = 2.0 * half_length(ConvexRegion::from_vertices(boundary, "safety boundary").vertices());
  const std::vector<double> legs = options.final_leg < 0.0 ? std::vector<double>{length, 2.0 * length}
                                                           : std::vector<double>{options.final_leg};
  std::vector<std::pair<double, double>> attempts;  // (berth margin, last leg), in order
  for (double leg : legs) {
    if (options.berth_margin > 0.0) attempts.emplace_back(options.berth_margin, leg);
    attempts.emplace_back(0.0, leg);
  }
  for (std::size_t i = 0; i + 1 < attempts.size(); ++i) {
    try {
      return with_turning_room(plan_chain(land, boundary, start, berth, options, attempts[i].first, attempts[i].second),
                               boundary);
    } catch (const NoSafeRegion&) {
    }
  }
  return with_turning_room(
      plan_chain(land, boundary, start, berth, options, attempts.back().first, attempts.back().second), boundary);
}

namespace {

Corridor plan_chain(const std::vector<LandPolygon>& land, const std::vector<Eigen::Vector2d>& boundary,
                    const Eigen::Vector3d& start, const Eigen::Vector3d& berth, const CorridorOptions& options,
                    double berth_margin, double final_leg) {
  std::string error;
  if (!options.IsValid(&error)) throw_field_error("corridor", error);
  if (!start.allFinite() || !berth.allFinite()) throw_field_error("corridor", "start and berth poses must be finite");
  const Polygon body = ConvexRegion::from_vertices(boundary, "safety boundary").vertices();
  const std::vector<Polygon> land_shapes = internal::land_polygons(land);
  const std::vector<Segment> land_edges = internal::edges(land_shapes);
  const double clearance = options.path_clearance > 0.0 ? options.path_clearance : internal::circumradius(body);
  const Polygon start_boundary = placed(body, start), berth_boundary = placed(body, berth);

  Corridor corridor;
  // The last leg comes in along the berth's heading: from the pose `final_leg` astern of the
  // berth (halved while its S_b is not clear of land by the regions' clearance, or the leg
  // itself is not), so that a ship reaches a slip or a narrow berth already straight. A leg
  // shorter than half the vessel's length is none: its corner, too tight to round, would sit
  // right at the berth (measured: a 21 m leg left a sharp 90 degree turn in the breakwater's route).
  const Point along(std::cos(berth(2)), std::sin(berth(2)));
  double leg = final_leg;
  const double shortest = std::max(options.grid_cell, std::min(leg, half_length(body)));
  Point approach = berth.head<2>();
  for (; leg > 0.0 && leg >= shortest; leg *= 0.5) {
    const Point p = berth.head<2>() - leg * along;
    const Polygon b = placed(body, {p.x(), p.y(), berth(2)});
    if (!touches_land(land, b) && land_distance(land, b) >= options.region.clearance &&
        internal::distance(land_edges, {p, berth.head<2>()}) >= half_width(body)) {
      approach = p;
      break;
    }
  }
  const bool has_leg = (approach - berth.head<2>()).norm() > 0.0;
  const Polygon approach_boundary = placed(body, {approach.x(), approach.y(), berth(2)});
  corridor.path = pulled_taut(grid_path(land_shapes, land_edges, start_boundary, has_leg ? approach_boundary : berth_boundary,
                                        start.head<2>(), approach, half_width(body), clearance, options),
                              land_edges, clearance);
  if (has_leg) corridor.path.push_back(berth.head<2>());
  const PathWalk walk(corridor.path);
  // The region grown from the berth, towards the last corner before it: the chain's goal.
  const ConvexRegion goal = berth_region(land, berth_boundary, walk.points[walk.points.size() - 2], berth_margin, options.region);
  // One region for the whole way only where the vessel can also turn to the berth's heading in it:
  // a start in a slip's band beyond the fingers, bow away from the berth, lies in the slip's
  // region, which is too narrow to turn in, and backs in (measured: marina water runs 35 and 43
  // jammed 14 m short, 158.6 degrees off); its own region, grown from the start, has the room.
  if (internal::holds(goal, start_boundary) && turns_within(goal, body, walk, start(2), berth(2), options.grid_cell)) {
    corridor.regions.push_back(goal);
    return corridor;
  }
  corridor.regions.push_back(safe_region(land, start_boundary, walk.corner_after(0.0), options.region));
  double arc = 0.0;
  const double step = std::min(1.0, options.grid_cell / 5.0);
  // Headings a link may take at a path pose: along the path (and the berth's, for the goal), and
  // only where those stall, any heading in 15 degree steps nearest the path's first, as a ship
  // turns through a tight corner or leaves a start that lies across the path (measured: breakwater
  // starts off the mole's head and across the path at a berth-side quay stalled without them).
  auto headings = [&](double s, bool sweep, bool goal) {
    std::vector<double> h{walk.heading(s)};
    if (goal) h.push_back(berth(2));
    if (sweep)
      for (int k = 1; k <= 12; ++k)
        for (int sign : {1, -1})
          if (k < 12 || sign > 0) h.push_back(walk.heading(s) + sign * k * std::numbers::pi / 12.0);
    return h;
  };
  // The chain ends in a region that holds the berth's S_b with the berth margin to spare, as the
  // goal does: one that holds it only just leaves the plan, which keeps its back-off inside, short
  // of the berth (measured: channel water run 452's third region, grown from a link at the inner
  // corner, held the berth's S_b 0.24 m inside its diagonal face; the vessel stopped 2.5 m short
  // of the berth for 1200 s, every step "solved").
  const Polygon berth_held = dilated(berth_boundary, berth_margin);
  while (true) {
    const ConvexRegion& last = corridor.regions.back();
    if (internal::holds(last, berth_held)) return corridor;
    double farthest = -1.0;
    Eigen::Vector3d link;
    for (bool sweep : {false, true}) {
      // A link straight into the goal region: a path pose in both.
      for (double s = walk.length(); s >= arc; s -= step) {
        for (double heading : headings(s, sweep, true)) {
          const Eigen::Vector3d pose(walk.at(s).x(), walk.at(s).y(), heading);
          const Polygon b = placed(body, pose);
          if (internal::holds(last, b) && internal::holds(goal, b)) {
            corridor.links.push_back(pose);
            corridor.link_arc.push_back(s);
            corridor.link_course.push_back(berth(2));
            corridor.overlaps.push_back(overlap_of(last, goal, b, options.region.max_faces));
            corridor.regions.push_back(goal);
            return corridor;
          }
        }
      }
      // Otherwise the farthest path pose still in the last region seeds the next one.
      for (double s = arc + step; s <= walk.length(); s += step)
        for (double heading : headings(s, sweep, false)) {
          const Eigen::Vector3d pose(walk.at(s).x(), walk.at(s).y(), heading);
          if (internal::holds(last, placed(body, pose))) {
            farthest = s, link = pose;
            break;
          }
        }
      if (farthest > arc + step) break;
    }
    if (farthest <= arc + step || static_cast<int>(corridor.regions.size()) >= options.max_regions)
      throw NoSafeRegion("no corridor: the chain of regions stalls at " + pose_text({walk.at(arc).x(), walk.at(arc).y(), 0.0}) +
                         ", " + format_number(arc) + " m along the path of " + format_number(walk.length()) + " m");
    const Polygon link_boundary = placed(body, link);
    const ConvexRegion next = safe_region(land, link_boundary, walk.corner_after(farthest), options.region);
    corridor.links.push_back(link);
    corridor.link_arc.push_back(farthest);
    corridor.link_course.push_back(walk.heading(farthest));
    corridor.overlaps.push_back(overlap_of(last, next, link_boundary, options.region.max_faces));
    corridor.regions.push_back(next);
    arc = farthest;
  }
}

}  // namespace

}  // namespace dockmpc
