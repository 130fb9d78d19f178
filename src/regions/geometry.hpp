// Plane geometry for regions computed from land: segments, convex polygons (counter-clockwise
// vertex lists), half-planes {p : normal . p <= offset}. Exact predicates where a test needs
// them (segment crossing, point in polygon); distances in metres.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dockmpc/geometry.hpp"
#include "dockmpc/region.hpp"

namespace dockmpc::internal {

using Point = Eigen::Vector2d;
using Polygon = std::vector<Point>;

struct Segment {
  Point a, b;
};

struct HalfPlane {
  Point normal;  // unit
  double offset;
};

using dockmpc::cross;  // dockmpc/geometry.hpp

// The closest points of two segments and their distance (0 when they cross or touch).
struct ClosestPoints {
  Point on_first, on_second;
  double distance;
};
ClosestPoints closest_points(const Segment& first, const Segment& second);
bool segments_intersect(const Segment& first, const Segment& second);
// The smallest distance of `segment` (a point when a == b) from any of `edges`; infinite when there are none.
double distance(const std::vector<Segment>& edges, const Segment& segment);

// The distance along the polyline of its point nearest `point`, among those at distances in
// [from, to]. Runs at every solve: arc lengths accumulated on the way, no copy of the polyline;
// legs outside [from, to] are skipped before clamping (a clamp with its bounds crossed is undefined).
double nearest_arc(const std::vector<Point>& polyline, const Point& point, double from, double to);

// Even-odd rule; any simple polygon, either orientation.
bool contains(const Polygon& polygon, const Point& point);
// The polygons (any simple ones, either orientation) share a point: an edge crosses an edge,
// or one lies inside the other.
bool polygons_intersect(const Polygon& first, const Polygon& second);
// The smallest distance between the boundaries of two polygons; 0 when they intersect.
double polygon_distance(const Polygon& first, const Polygon& second);

// The part of `segment` in the half-plane; false when nothing of it is left.
bool clip(Segment& segment, const HalfPlane& half_plane);
// The convex polygon cut by the half-plane (Sutherland-Hodgman on one plane).
Polygon clip(const Polygon& convex, const HalfPlane& half_plane);
// Counter-clockwise convex hull without collinear points (Andrew's monotone chain).
Polygon convex_hull(std::vector<Point> points);
double area(const Polygon& polygon);  // signed: positive counter-clockwise
Point centroid(const Polygon& convex);
// Repeated and collinear vertices dropped, relative to the polygon's size.
Polygon simplified(const Polygon& convex);
// The intersection of two convex polygons (counter-clockwise); empty when they do not overlap.
Polygon intersection(const Polygon& first, const Polygon& second);
// The largest distance of a vertex from the origin: a body turned any way about its origin stays within it.
double circumradius(const Polygon& body);
// The radius of the largest disc inside a convex region (its Chebyshev radius): a body turned
// any way about one point fits in the region iff its circumradius is at most this.
double inscribed_radius(const ConvexRegion& region);

// Smallest distance from a vertex of `boundary` (S_b or S_v, body frame) placed at `pose` to the
// region's boundary: negative when a vertex lies outside, by how far the farthest one does.
double boundary_distance(const ConvexRegion& region, const std::vector<Eigen::Vector2d>& boundary,
                         const Eigen::Vector3d& pose);
// Every edge of every polygon, closing edges included.
std::vector<Segment> edges(const std::vector<Polygon>& polygons);

}  // namespace dockmpc::internal
