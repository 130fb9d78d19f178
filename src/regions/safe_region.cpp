#include "regions/safe_region.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dockmpc/geometry.hpp"
#include "dockmpc/model/field_error.hpp"

namespace dockmpc {
namespace internal {
namespace {

// To the centimetre: a place in a harbour, not a number to read back.
std::string point_text(const Point& p) {
  // Appended piece by piece: g++ 12 at -O3 warns (-Wrestrict, a false positive) on the chained operator+.
  std::string text("(");
  text += format_number(std::round(100.0 * p.x()) / 100.0);
  text += ", ";
  text += format_number(std::round(100.0 * p.y()) / 100.0);
  text += ")";
  return text;
}

// The obstacle piece nearest the seed, and the pair of closest points.
struct Nearest {
  int piece = -1;
  ClosestPoints points{};
};

// An axis-aligned box, for a cheap lower bound on distances: most of a harbour's land is far
// from the seed, and the box test skips it without the exact segment distances.
struct Box {
  Point low, high;
  double distance(const Box& other) const {
    const Point gap = (other.low - high).cwiseMax(low - other.high).cwiseMax(0.0);
    return gap.norm();
  }
};

Box box_of(const Polygon& polygon) {
  Box box{polygon.front(), polygon.front()};
  for (const Point& p : polygon) {
    box.low = box.low.cwiseMin(p);
    box.high = box.high.cwiseMax(p);
  }
  return box;
}

Box box_of(const Segment& s) { return {s.a.cwiseMin(s.b), s.a.cwiseMax(s.b)}; }

Nearest nearest_piece(const std::vector<Segment>& pieces, const Polygon& seed) {
  Nearest best;
  best.points.distance = std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(seed.size());
  const Box seed_box = box_of(seed);
  for (int i = 0; i < static_cast<int>(pieces.size()); ++i) {
    if (seed_box.distance(box_of(pieces[i])) >= best.points.distance) continue;
    for (int e = 0; e < n; ++e) {
      const ClosestPoints c = closest_points(pieces[i], {seed[e], seed[(e + 1) % n]});
      if (c.distance < best.points.distance) best = {i, c};
    }
  }
  return best;
}

// No obstacle within `clearance` of the seed (nor crossing it).
bool clear(const std::vector<Segment>& obstacles, const Polygon& seed, double clearance) {
  const Box seed_box = box_of(seed);
  const int n = static_cast<int>(seed.size());
  for (const Segment& s : obstacles) {
    if (seed_box.distance(box_of(s)) > clearance) continue;
    // An obstacle wholly inside the seed crosses none of its edges.
    if (contains(seed, s.a)) return false;
    for (int e = 0; e < n; ++e)
      if (closest_points(s, {seed[e], seed[(e + 1) % n]}).distance <= clearance) return false;
  }
  return true;
}

// The seed moved straight towards `towards` as far as the swept polygon stays clear.
Polygon swept(const std::vector<Segment>& obstacles, const Polygon& seed, const Point& towards,
              const SafeRegionOptions& options) {
  Point direction = towards - centroid(seed);
  const double limit = 0.8 * options.reach;  // the sweep stays well inside the bounding box
  if (direction.norm() > limit) direction *= limit / direction.norm();
  auto sweep = [&](double fraction) {
    std::vector<Point> points = seed;
    for (const Point& p : seed) points.push_back(p + fraction * direction);
    return convex_hull(points);
  };
  if (direction.norm() < 1e-9) return seed;
  if (clear(obstacles, sweep(1.0), options.clearance)) return sweep(1.0);
  double low = 0.0, high = 1.0;
  for (int i = 0; i < 24; ++i) {
    const double middle = 0.5 * (low + high);
    (clear(obstacles, sweep(middle), options.clearance) ? low : high) = middle;
  }
  return low > 0.0 ? sweep(low) : seed;
}

// Half-planes at the obstacles nearest the seed, nearest first, until no obstacle is left
// within `clearance` of the region; the region is the seed's box cut by them.
Polygon separating_region(const std::vector<Segment>& obstacles, const Polygon& seed,
                          const SafeRegionOptions& options) {
  Point low = seed.front(), high = seed.front();
  for (const Point& p : seed) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  low.array() -= options.reach;
  high.array() += options.reach;
  Polygon region{low, {high.x(), low.y()}, high, {low.x(), high.y()}};
  std::vector<Segment> pieces;
  for (Segment s : obstacles) {
    bool inside = true;
    for (int e = 0; e < 4 && inside; ++e) {
      const Point edge = region[(e + 1) % 4] - region[e];
      const Point normal = outward_normal(edge);
      // Obstacles just outside the box still count: the region must keep its clearance from them.
      inside = clip(s, {normal, normal.dot(region[e]) + options.clearance});
    }
    if (inside) pieces.push_back(s);
  }
  while (!pieces.empty()) {
    const Nearest nearest = nearest_piece(pieces, seed);
    const Point gap = nearest.points.on_first - nearest.points.on_second;
    const HalfPlane plane{gap.normalized(), gap.normalized().dot(nearest.points.on_first) - options.clearance};
    region = clip(region, plane);
    // What lies beyond the plane by more than the clearance is excluded for good; the nearest
    // piece lies wholly beyond it, so the loop ends.
    const HalfPlane relevant{plane.normal, plane.offset + options.clearance - 1e-9 * (1.0 + std::abs(plane.offset))};
    std::vector<Segment> left;
    for (int i = 0; i < static_cast<int>(pieces.size()); ++i) {
      Segment s = pieces[i];
      if (i != nearest.piece && clip(s, relevant)) left.push_back(s);
    }
    pieces = std::move(left);
  }
  return simplified(region);
}

}  // namespace

std::vector<Polygon> land_polygons(const std::vector<LandPolygon>& land) {
  std::vector<Polygon> polygons;
  for (std::size_t i = 0; i < land.size(); ++i) {
    const LandPolygon& piece = land[i];
    const std::string field = "land[" + std::to_string(i) + "] '" + piece.name + "'";
    if (piece.vertices.size() < 3)
      throw_field_error(field, "needs at least 3 vertices, got " + std::to_string(piece.vertices.size()));
    for (const Point& v : piece.vertices)
      if (!v.allFinite() || v.cwiseAbs().maxCoeff() > 1e7)
        throw_field_error(field, "vertices must be finite and within 1e7 m of the origin, got " + point_text(v));
    polygons.push_back(piece.vertices);
  }
  return polygons;
}

Polygon with_at_most(Polygon region, const Polygon& seed, int max_faces) {
  while (static_cast<int>(region.size()) > max_faces) {
    const int n = static_cast<int>(region.size());
    int best = -1;
    double best_area = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      const Point& prev = region[(i + n - 1) % n];
      const Point& next = region[(i + 1) % n];
      const Point chord = next - prev;
      const Point normal = outward_normal(chord);
      bool keeps_seed = true;
      for (const Point& p : seed) keeps_seed = keeps_seed && normal.dot(p - prev) <= 0.0;
      const double cut = std::abs(cross(region[i] - prev, next - prev));
      if (keeps_seed && cut < best_area) {
        best = i;
        best_area = cut;
      }
    }
    if (best < 0) return {};
    region.erase(region.begin() + best);
    region = simplified(region);
  }
  return region;
}

bool holds(const ConvexRegion& region, const Polygon& polygon) {
  for (const Point& p : polygon)
    if (region.margin(p) > 1e-9) return false;
  return true;
}

ConvexRegion region_clear_of(const std::vector<Segment>& obstacles, const Polygon& seed, const Point& towards,
                             const SafeRegionOptions& options, const std::string& what) {
  if (!clear(obstacles, seed, options.clearance))
    throw NoSafeRegion("no safe region: the seed around " + point_text(centroid(seed)) + " comes within " +
                       format_number(options.clearance) + " m of " + what);
  Polygon grown = swept(obstacles, seed, towards, options);
  Polygon best;
  double best_area = -1.0;
  for (int pass = 0; pass <= options.growth_passes; ++pass) {
    const Polygon region = with_at_most(separating_region(obstacles, grown, options), grown, options.max_faces);
    if (region.size() < 3) break;
    const double a = area(region);
    if (a <= best_area * 1.01) break;
    best = region;
    best_area = a;
    // The next seed: the swept seed and the region shrunk about the seed's centre (inside it, so clear).
    const Point c = centroid(grown);
    std::vector<Point> points = grown;
    for (const Point& p : region) points.push_back(c + 0.9 * (p - c));
    grown = convex_hull(points);
  }
  if (best.size() < 3)
    throw NoSafeRegion("no safe region around " + point_text(centroid(seed)) + ": nothing convex with at most " +
                       std::to_string(options.max_faces) + " faces holds the seed clear of " + what);
  try {
    return ConvexRegion::from_vertices(best, "safe region");
  } catch (const std::invalid_argument& e) {
    throw NoSafeRegion(std::string("no valid safe region around ") + point_text(centroid(seed)) + ": " + e.what());
  }
}

}  // namespace internal

bool SafeRegionOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(reach > 0.0) || !std::isfinite(reach)) return fail("reach_m: must be finite and > 0, got " + format_number(reach));
  if (!(clearance >= 0.0) || !std::isfinite(clearance))
    return fail("clearance_m: must be finite and >= 0, got " + format_number(clearance));
  if (max_faces < 3 || max_faces > 64) return fail("max_faces: must be in [3, 64], got " + std::to_string(max_faces));
  if (growth_passes < 0 || growth_passes > 20)
    return fail("growth_passes: must be in [0, 20], got " + std::to_string(growth_passes));
  return true;
}

std::vector<Eigen::Vector2d> placed(const std::vector<Eigen::Vector2d>& body, const Eigen::Vector3d& pose) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(body.size());
  for (const Eigen::Vector2d& v : body) out.push_back(placed(v, pose));
  return out;
}

ConvexRegion safe_region(const std::vector<LandPolygon>& land, const std::vector<Eigen::Vector2d>& seed,
                         const Eigen::Vector2d& towards, const SafeRegionOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw_field_error("safe region options", error);
  if (!towards.allFinite()) throw_field_error("safe region target", "must be finite");
  // Validates the seed (finite, convex) and orders it counter-clockwise.
  const internal::Polygon ordered = ConvexRegion::from_vertices(seed, "safe region seed").vertices();
  const std::vector<internal::Segment> land_edges = internal::edges(internal::land_polygons(land));  // validates the land
  for (const LandPolygon& piece : land)
    if (internal::contains(piece.vertices, ordered.front()))
      throw NoSafeRegion("no safe region: the seed around " + internal::point_text(internal::centroid(ordered)) +
                         " lies on land '" + piece.name + "'");
  return internal::region_clear_of(land_edges, ordered, towards, options, "land");
}

bool touches_land(const std::vector<LandPolygon>& land, const std::vector<Eigen::Vector2d>& polygon) {
  for (const LandPolygon& piece : land)
    if (internal::polygons_intersect(piece.vertices, polygon)) return true;
  return false;
}

double land_distance(const std::vector<LandPolygon>& land, const std::vector<Eigen::Vector2d>& polygon) {
  double smallest = std::numeric_limits<double>::infinity();
  for (const LandPolygon& piece : land) smallest = std::min(smallest, internal::polygon_distance(piece.vertices, polygon));
  return smallest;
}

}  // namespace dockmpc
