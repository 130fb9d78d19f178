#include "regions/geometry.hpp"
#include "dockmpc/geometry.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace dockmpc::internal {
namespace {

// The point of segment [a, b] nearest p.
Point nearest_on(const Segment& s, const Point& p) {
  const Point d = s.b - s.a;
  const double length2 = d.squaredNorm();
  if (length2 == 0.0) return s.a;
  return s.a + std::clamp((p - s.a).dot(d) / length2, 0.0, 1.0) * d;
}

// Sign of the turn a -> b -> c: +1 left, -1 right, 0 collinear (exact for these doubles up to rounding of one product).
int orientation(const Point& a, const Point& b, const Point& c) {
  const double turn = cross(b - a, c - a);
  return (turn > 0.0) - (turn < 0.0);
}

bool on_segment(const Segment& s, const Point& p) {
  return std::min(s.a.x(), s.b.x()) <= p.x() && p.x() <= std::max(s.a.x(), s.b.x()) &&
         std::min(s.a.y(), s.b.y()) <= p.y() && p.y() <= std::max(s.a.y(), s.b.y());
}

double size_of(const Polygon& polygon) {
  double extent = 1.0;
  for (const Point& p : polygon) extent = std::max(extent, p.cwiseAbs().maxCoeff());
  return extent;
}

}  // namespace

double distance(const std::vector<Segment>& edges, const Segment& segment) {
  double smallest = std::numeric_limits<double>::infinity();
  for (const Segment& e : edges) smallest = std::min(smallest, closest_points(e, segment).distance);
  return smallest;
}

double nearest_arc(const std::vector<Point>& polyline, const Point& point, double from, double to) {
  double best_arc = std::max(from, 0.0), best = std::numeric_limits<double>::infinity();
  double start = 0.0;
  for (std::size_t i = 0; i + 1 < polyline.size(); ++i) {
    const Point d = polyline[i + 1] - polyline[i];
    const double span = d.norm(), end = start + span;
    const double low = std::max(start, from), high = std::min(end, to);
    if (span > 0.0 && low <= high) {
      const double s = std::clamp(start + (point - polyline[i]).dot(d) / span, low, high);
      const double distance = (polyline[i] + (s - start) / span * d - point).norm();
      if (distance < best) best = distance, best_arc = s;
    }
    start = end;
  }
  return std::min(best_arc, start);
}

double circumradius(const Polygon& body) {
  double largest = 0.0;
  for (const Point& p : body) largest = std::max(largest, p.norm());
  return largest;
}

// The largest disc touches three faces (two where they are parallel and a third bounds it):
// every triple's equidistant point is tried and the largest that lies inside by its radius kept.
double boundary_distance(const ConvexRegion& region, const std::vector<Eigen::Vector2d>& boundary,
                         const Eigen::Vector3d& pose) {
  double smallest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& v : boundary) smallest = std::min(smallest, -region.margin(placed(v, pose)));
  return smallest;
}

double inscribed_radius(const ConvexRegion& region) {
  const auto& normals = region.normals();
  const Eigen::VectorXd& offsets = region.offsets();
  const int faces = region.face_count();
  double best = 0.0;
  for (int i = 0; i < faces; ++i)
    for (int j = i + 1; j < faces; ++j)
      for (int k = j + 1; k < faces; ++k) {
        // a_f . p + r = b_f for f in {i, j, k}: unknowns p (2) and r.
        Eigen::Matrix3d lhs;
        Eigen::Vector3d rhs;
        int row = 0;
        for (int f : {i, j, k}) {
          lhs.row(row) << normals(f, 0), normals(f, 1), 1.0;
          rhs(row++) = offsets(f);
        }
        const Eigen::FullPivLU<Eigen::Matrix3d> lu(lhs);
        if (!lu.isInvertible()) continue;
        const Eigen::Vector3d solution = lu.solve(rhs);
        const double radius = solution(2);
        if (radius > best && -region.margin(solution.head<2>()) >= radius - 1e-9 * (1.0 + radius)) best = radius;
      }
  return best;
}

bool segments_intersect(const Segment& s, const Segment& t) {
  const int o1 = orientation(s.a, s.b, t.a), o2 = orientation(s.a, s.b, t.b);
  const int o3 = orientation(t.a, t.b, s.a), o4 = orientation(t.a, t.b, s.b);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && on_segment(s, t.a)) || (o2 == 0 && on_segment(s, t.b)) || (o3 == 0 && on_segment(t, s.a)) ||
         (o4 == 0 && on_segment(t, s.b));
}

ClosestPoints closest_points(const Segment& s, const Segment& t) {
  if (segments_intersect(s, t)) {
    const Point d = s.b - s.a, e = t.b - t.a;
    const double denominator = cross(d, e);
    const Point p = denominator == 0.0 ? nearest_on(s, t.a) : Point(s.a + cross(t.a - s.a, e) / denominator * d);
    return {p, p, 0.0};
  }
  ClosestPoints best{s.a, nearest_on(t, s.a), 0.0};
  best.distance = (best.on_first - best.on_second).norm();
  auto consider = [&](const Point& on_first, const Point& on_second) {
    const double distance = (on_first - on_second).norm();
    if (distance < best.distance) best = {on_first, on_second, distance};
  };
  consider(s.b, nearest_on(t, s.b));
  consider(nearest_on(s, t.a), t.a);
  consider(nearest_on(s, t.b), t.b);
  return best;
}

bool contains(const Polygon& polygon, const Point& p) {
  bool inside = false;
  const int n = static_cast<int>(polygon.size());
  for (int i = 0, j = n - 1; i < n; j = i++) {
    const Point& a = polygon[i];
    const Point& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

bool polygons_intersect(const Polygon& first, const Polygon& second) {
  const std::vector<Segment> e1 = edges({first}), e2 = edges({second});
  for (const Segment& s : e1)
    for (const Segment& t : e2)
      if (segments_intersect(s, t)) return true;
  return contains(first, second.front()) || contains(second, first.front());
}

double polygon_distance(const Polygon& first, const Polygon& second) {
  if (polygons_intersect(first, second)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : edges({first}))
    for (const Segment& t : edges({second})) best = std::min(best, closest_points(s, t).distance);
  return best;
}

bool clip(Segment& segment, const HalfPlane& h) {
  const double da = h.normal.dot(segment.a) - h.offset, db = h.normal.dot(segment.b) - h.offset;
  if (da > 0.0 && db > 0.0) return false;
  if (da > 0.0) segment.a = segment.a + da / (da - db) * (segment.b - segment.a);
  else if (db > 0.0) segment.b = segment.a + da / (da - db) * (segment.b - segment.a);
  return true;
}

Polygon clip(const Polygon& convex, const HalfPlane& h) {
  Polygon out;
  out.reserve(convex.size() + 1);
  const int n = static_cast<int>(convex.size());
  for (int i = 0; i < n; ++i) {
    const Point& p = convex[i];
    const Point& q = convex[(i + 1) % n];
    const double dp = h.normal.dot(p) - h.offset, dq = h.normal.dot(q) - h.offset;
    if (dp <= 0.0) out.push_back(p);
    if ((dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0)) out.push_back(p + dp / (dp - dq) * (q - p));
  }
  return out;
}

Polygon convex_hull(std::vector<Point> points) {
  std::sort(points.begin(), points.end(),
            [](const Point& a, const Point& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  Polygon hull(2 * points.size());
  int k = 0;
  for (const Point& p : points) {
    while (k >= 2 && cross(hull[k - 1] - hull[k - 2], p - hull[k - 2]) <= 0.0) --k;
    hull[k++] = p;
  }
  for (int i = static_cast<int>(points.size()) - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[k - 1] - hull[k - 2], points[i] - hull[k - 2]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

double area(const Polygon& polygon) {
  double twice = 0.0;
  const int n = static_cast<int>(polygon.size());
  for (int i = 0; i < n; ++i) twice += cross(polygon[i], polygon[(i + 1) % n]);
  return 0.5 * twice;
}

Point centroid(const Polygon& convex) {
  const double a = area(convex);
  const int n = static_cast<int>(convex.size());
  if (std::abs(a) < 1e-12) {
    Point mean = Point::Zero();
    for (const Point& p : convex) mean += p;
    return mean / std::max(n, 1);
  }
  Point c = Point::Zero();
  for (int i = 0; i < n; ++i) {
    const Point& p = convex[i];
    const Point& q = convex[(i + 1) % n];
    c += (p + q) * cross(p, q);
  }
  return c / (6.0 * a);
}

Polygon simplified(const Polygon& convex) {
  const double scale = size_of(convex);
  Polygon out = convex;
  bool changed = true;
  while (changed && out.size() >= 3) {
    changed = false;
    const int n = static_cast<int>(out.size());
    for (int i = 0; i < n; ++i) {
      const Point& prev = out[(i + n - 1) % n];
      const Point& p = out[i];
      const Point& next = out[(i + 1) % n];
      // The same tolerances ConvexRegion::from_vertices judges by, with room to spare.
      const bool repeated = (p - prev).norm() <= 1e-6 * scale;
      const bool collinear = std::abs(cross(p - prev, next - p)) <= 1e-7 * scale * scale;
      if (repeated || collinear) {
        out.erase(out.begin() + i);
        changed = true;
        break;
      }
    }
  }
  return out;
}

Polygon intersection(const Polygon& first, const Polygon& second) {
  Polygon out = first;
  const int n = static_cast<int>(second.size());
  for (int i = 0; i < n && !out.empty(); ++i) {
    const Point edge = second[(i + 1) % n] - second[i];
    const Point normal = outward_normal(edge);
    out = clip(out, {normal, normal.dot(second[i])});
  }
  out = simplified(out);
  if (out.size() < 3 || area(out) <= 0.0) return {};
  return out;
}

std::vector<Segment> edges(const std::vector<Polygon>& polygons) {
  std::vector<Segment> out;
  for (const Polygon& polygon : polygons)
    for (std::size_t i = 0; i < polygon.size(); ++i) out.push_back({polygon[i], polygon[(i + 1) % polygon.size()]});
  return out;
}

}  // namespace dockmpc::internal
