// A convex polygonal operating region S_s = { p : A_s p <= b_s } in the NED plane (PROBLEM.md
// section 2), built from its vertices in either orientation.
//
// Rows of A_s are unit outward normals, so a_i . p - b_i is the signed distance of p beyond face
// i and `margin(p) = max_i (a_i . p - b_i)` is <= 0 exactly when p is inside; for a point inside,
// -margin(p) is its distance to the boundary. Vertices are kept counter-clockwise in (x, y).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace dockmpc {

class ConvexRegion {
 public:
  // Throws std::invalid_argument naming `field` unless the vertices are at least 3, finite,
  // within 1e7 m of the origin, distinct, with no three consecutive ones collinear, and convex.
  static ConvexRegion from_vertices(std::vector<Eigen::Vector2d> vertices,
                                    const std::string& field = "region");

  int face_count() const { return static_cast<int>(offsets_.size()); }
  const Eigen::Matrix<double, Eigen::Dynamic, 2>& normals() const { return normals_; }  // A_s
  const Eigen::VectorXd& offsets() const { return offsets_; }                           // b_s
  const std::vector<Eigen::Vector2d>& vertices() const { return vertices_; }
  double margin(const Eigen::Vector2d& point) const;

 private:
  std::vector<Eigen::Vector2d> vertices_;
  Eigen::Matrix<double, Eigen::Dynamic, 2> normals_;
  Eigen::VectorXd offsets_;
};

}  // namespace dockmpc
