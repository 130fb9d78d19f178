// One spatial constraint row: face (a, b) of the region and vertex v of the safety boundary,
//   g(x, y, psi) = a . (R(psi) v + [x, y]) - b <= 0,
// with dg/dpsi = a . R'(psi) v and d2g/dpsi2 = -a . R(psi) v.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace dockmpc::internal {

template <class Scalar>
Scalar spatial_margin(const Eigen::Vector2d& normal, double offset, const Eigen::Vector2d& vertex,
                      const Scalar& north, const Scalar& east, const Scalar& heading) {
  using std::cos;
  using std::sin;
  const Scalar c = cos(heading), s = sin(heading);
  return normal.x() * (c * vertex.x() - s * vertex.y() + north) +
         normal.y() * (s * vertex.x() + c * vertex.y() + east) - offset;
}

struct SpatialDerivatives {
  double heading;         // dg/dpsi
  double heading_second;  // d2g/dpsi2
};

inline SpatialDerivatives spatial_derivatives(const Eigen::Vector2d& normal, const Eigen::Vector2d& vertex,
                                              double heading) {
  const double c = std::cos(heading), s = std::sin(heading);
  const double rotated_x = c * vertex.x() - s * vertex.y(), rotated_y = s * vertex.x() + c * vertex.y();
  return {normal.x() * -rotated_y + normal.y() * rotated_x, -(normal.x() * rotated_x + normal.y() * rotated_y)};
}

}  // namespace dockmpc::internal
