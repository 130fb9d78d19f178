// ConvexRegion::from_vertices on arbitrary vertices (any doubles, NaN and infinities too): it
// builds a region that keeps its promises, or throws std::invalid_argument naming the field.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "dockmpc/region.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using dockmpc::fuzz::expect;
  std::vector<Eigen::Vector2d> vertices;
  for (std::size_t offset = 0; offset + 2 * sizeof(double) <= size && vertices.size() < 64; offset += 2 * sizeof(double)) {
    double xy[2];
    std::memcpy(xy, data + offset, sizeof xy);
    vertices.emplace_back(xy[0], xy[1]);
  }
  try {
    const dockmpc::ConvexRegion region = dockmpc::ConvexRegion::from_vertices(vertices, "fuzz.region");
    expect(region.face_count() >= 3, "a region with fewer than 3 faces");
    double scale = 0.0;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& v : region.vertices()) {
      scale = std::max(scale, v.cwiseAbs().maxCoeff());
      centroid += v / static_cast<double>(region.vertices().size());
    }
    for (int i = 0; i < region.face_count(); ++i)
      expect(std::abs(region.normals().row(i).norm() - 1.0) < 1e-9, "a face normal is not of unit length");
    for (const Eigen::Vector2d& v : region.vertices())
      expect(region.margin(v) <= 1e-9 * std::max(1.0, scale), "a vertex lies outside its own region");
    expect(region.margin(centroid) <= 0.0, "the vertices' centroid lies outside the region");
  } catch (const std::invalid_argument& e) {
    expect(std::string(e.what()).rfind("fuzz.region", 0) == 0, std::string("a rejection does not name the field: ") + e.what());
  } catch (const std::exception& e) {
    dockmpc::fuzz::defect(std::string("unexpected exception type: ") + e.what());
  }
  return 0;
}
