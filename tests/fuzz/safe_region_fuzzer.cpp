// safe_region() on arbitrary land (one or two polygons of any doubles: NaN, infinities, huge,
// self-intersecting) around Northern Clipper's S_b at an arbitrary pose, towards an arbitrary
// target: it returns a region that holds the seed, keeps clear of the land and has at most
// max_faces faces, or throws NoSafeRegion or std::invalid_argument; nothing else.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "dockmpc/land.hpp"
#include "dockmpc/vessel.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using dockmpc::fuzz::expect;
  std::vector<double> numbers;
  for (std::size_t offset = 0; offset + sizeof(double) <= size && numbers.size() < 5 + 2 * 64; offset += sizeof(double)) {
    double value;
    std::memcpy(&value, data + offset, sizeof value);
    numbers.push_back(value);
  }
  if (numbers.size() < 5 + 6) return 0;
  static const std::vector<Eigen::Vector2d> boundary = dockmpc::VesselModel(dockmpc::northern_clipper()).safety_boundary();
  const Eigen::Vector3d pose(numbers[0], numbers[1], numbers[2]);
  const Eigen::Vector2d towards(numbers[3], numbers[4]);
  // The rest: vertices, split into two polygons at the middle when there are enough.
  std::vector<Eigen::Vector2d> points;
  for (std::size_t i = 5; i + 1 < numbers.size(); i += 2) points.emplace_back(numbers[i], numbers[i + 1]);
  std::vector<dockmpc::LandPolygon> land;
  if (points.size() >= 6) {
    land.push_back({"first", {points.begin(), points.begin() + points.size() / 2}});
    land.push_back({"second", {points.begin() + points.size() / 2, points.end()}});
  } else {
    land.push_back({"only", points});
  }
  const dockmpc::SafeRegionOptions options;
  try {
    const std::vector<Eigen::Vector2d> seed = dockmpc::placed(boundary, pose);
    const dockmpc::ConvexRegion region = dockmpc::safe_region(land, seed, towards, options);
    expect(region.face_count() <= options.max_faces, "a region with more faces than allowed");
    double scale = 1.0;
    for (const Eigen::Vector2d& v : region.vertices()) scale = std::max(scale, v.cwiseAbs().maxCoeff());
    for (const Eigen::Vector2d& v : seed) expect(region.margin(v) <= 1e-9 * scale, "the region does not hold its seed");
    expect(!dockmpc::touches_land(land, region.vertices()), "the region touches land");
  } catch (const dockmpc::NoSafeRegion& e) {
    expect(std::string(e.what()).find("no ") == 0, std::string("a NoSafeRegion that does not say so: ") + e.what());
  } catch (const std::invalid_argument& e) {
    expect(std::string(e.what()).size() > 10, std::string("a terse rejection: ") + e.what());
  } catch (const std::exception& e) {
    dockmpc::fuzz::defect(std::string("unexpected exception type: ") + e.what());
  }
  return 0;
}
