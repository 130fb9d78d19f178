#include "dockmpc/region.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dockmpc/geometry.hpp"
#include "dockmpc/model/field_error.hpp"

namespace dockmpc {
namespace {

std::string vertex_text(const Eigen::Vector2d& v) {
  return "(" + format_number(v.x()) + ", " + format_number(v.y()) + ")";
}

}  // namespace

ConvexRegion ConvexRegion::from_vertices(std::vector<Eigen::Vector2d> vertices, const std::string& field) {
  const int n = static_cast<int>(vertices.size());
  if (n < 3) throw_field_error(field, "needs at least 3 vertices, got " + std::to_string(n));
  double extent = 0.0;
  for (int i = 0; i < n; ++i) {
    if (!vertices[i].allFinite())
      throw_field_error(field + "[" + std::to_string(i) + "]", "must be finite, got " + vertex_text(vertices[i]));
    // A local NED frame spans a harbour, not a planet; beyond this the squared lengths used
    // below overflow (found by the region fuzzer: a face normal of zero length at 3e231 m).
    constexpr double kLargest = 1e7;
    if (vertices[i].cwiseAbs().maxCoeff() > kLargest)
      throw_field_error(field + "[" + std::to_string(i) + "]",
                        "must lie within 1e7 m of the frame's origin, got " + vertex_text(vertices[i]));
    extent = std::max(extent, vertices[i].cwiseAbs().maxCoeff());
  }
  double twice_area = 0.0;
  for (int i = 0; i < n; ++i) twice_area += cross(vertices[i], vertices[(i + 1) % n]);
  if (twice_area < 0.0) std::reverse(vertices.begin(), vertices.end());
  // Collinearity is judged relative to the polygon's size so that metres and kilometres behave alike.
  const double tolerance = 1e-9 * std::max(1.0, extent * extent);
  for (int i = 0; i < n; ++i)
    if ((vertices[(i + 1) % n] - vertices[i]).norm() <= 1e-9 * std::max(1.0, extent))
      throw_field_error(field, "has a repeated vertex " + vertex_text(vertices[i]));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = vertices[i];
    const Eigen::Vector2d& b = vertices[(i + 1) % n];
    const Eigen::Vector2d& c = vertices[(i + 2) % n];
    const double turn = cross(b - a, c - b);
    if (std::abs(turn) <= tolerance)
      throw_field_error(field, "is degenerate: vertices " + vertex_text(a) + ", " + vertex_text(b) +
                                   ", " + vertex_text(c) + " are collinear");
    if (turn < 0.0) throw_field_error(field, "is not convex at vertex " + vertex_text(b));
  }
  // A star-shaped self-intersecting polygon turns the same way at every vertex; its winding
  // (total turning) is more than one full turn.
  double turning = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d e1 = vertices[(i + 1) % n] - vertices[i];
    const Eigen::Vector2d e2 = vertices[(i + 2) % n] - vertices[(i + 1) % n];
    turning += std::atan2(cross(e1, e2), e1.dot(e2));
  }
  if (turning > 2.0 * 3.14159265358979323846 + 1e-6)
    throw_field_error(field, "is not convex: its edges cross each other");

  ConvexRegion region;
  region.vertices_ = std::move(vertices);
  region.normals_.resize(n, 2);
  region.offsets_.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = region.vertices_[i];
    const Eigen::Vector2d edge = region.vertices_[(i + 1) % n] - a;
    const Eigen::Vector2d normal = outward_normal(edge);
    region.normals_.row(i) = normal.transpose();
    region.offsets_(i) = normal.dot(a);
  }
  return region;
}

// Face by face rather than as one matrix product, which would allocate its dynamic temporary
// (the controller calls this at every solve).
double ConvexRegion::margin(const Eigen::Vector2d& point) const {
  double largest = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < offsets_.size(); ++i)
    largest = std::max(largest, normals_(i, 0) * point.x() + normals_(i, 1) * point.y() - offsets_(i));
  return largest;
}

}  // namespace dockmpc
