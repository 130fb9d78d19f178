// Plane geometry shared by the controller, the regions and the checks, written once: headings
// wrapped, bodies placed at poses, polygon edges' outward normals and the 2-D cross product.
// NED frame: x north, y east, psi from north towards east [rad]; metres.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <vector>

namespace dockmpc {

// The angle in [-pi, pi] that differs from `angle` by whole turns.
inline double wrap_heading(double angle) { return std::remainder(angle, 2.0 * std::numbers::pi); }

// a x b, positive when b turns counter-clockwise (north towards east is clockwise seen from above,
// counter-clockwise in (x, y)) from a.
inline double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The unit normal pointing out of a counter-clockwise polygon across its edge `edge` (b - a).
inline Eigen::Vector2d outward_normal(const Eigen::Vector2d& edge) { return Eigen::Vector2d(edge.y(), -edge.x()).normalized(); }

// R(psi) v: a body-frame vector (x forward, y starboard) seen in NED.
inline Eigen::Vector2d to_ned(double heading, const Eigen::Vector2d& body) {
  const double c = std::cos(heading), s = std::sin(heading);
  return {c * body.x() - s * body.y(), s * body.x() + c * body.y()};
}

// R(psi)' v: an NED vector seen in the body frame.
inline Eigen::Vector2d to_body(double heading, const Eigen::Vector2d& ned) {
  const double c = std::cos(heading), s = std::sin(heading);
  return {c * ned.x() + s * ned.y(), -s * ned.x() + c * ned.y()};
}

// A body-frame point placed at pose [x, y, psi] in NED.
inline Eigen::Vector2d placed(const Eigen::Vector2d& body_point, const Eigen::Vector3d& pose) {
  const double c = std::cos(pose(2)), s = std::sin(pose(2));
  // Summed from the position outwards: the rounding the regions and clearances were measured with.
  return {pose(0) + c * body_point.x() - s * body_point.y(), pose(1) + s * body_point.x() + c * body_point.y()};
}

// Body-frame vertices (a hull, the safety boundary) placed at pose [x, y, psi] in NED.
std::vector<Eigen::Vector2d> placed(const std::vector<Eigen::Vector2d>& body_vertices, const Eigen::Vector3d& pose);

}  // namespace dockmpc
