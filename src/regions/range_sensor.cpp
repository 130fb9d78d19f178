#include "dockmpc/range_sensor.hpp"

#include <cmath>
#include <numbers>

#include "dockmpc/model/field_error.hpp"
#include "regions/safe_region.hpp"

namespace dockmpc {

bool RangeSensorOptions::IsValid(std::string* error) const {
  if (!(max_range > 0.0) || !std::isfinite(max_range)) {
    if (error) *error = "max_range_m: must be finite and > 0, got " + format_number(max_range);
    return false;
  }
  if (beams < 8 || beams > 100000) {
    if (error) *error = "beams: must be in [8, 100000], got " + std::to_string(beams);
    return false;
  }
  return true;
}

void scan_land(const std::vector<LandPolygon>& land, const Eigen::Vector2d& origin, const RangeSensorOptions& options,
               RangeScan& scan) {
  std::string error;
  if (!options.IsValid(&error)) throw_field_error("range sensor", error);
  if (!origin.allFinite()) throw_field_error("range sensor", "the origin must be finite");
  scan.origin = origin;
  scan.max_range = options.max_range;
  scan.bearings.resize(options.beams);
  scan.ranges.resize(options.beams);
  for (int i = 0; i < options.beams; ++i) {
    const double bearing = 2.0 * std::numbers::pi * i / options.beams;
    const Eigen::Vector2d direction(std::cos(bearing), std::sin(bearing));
    double range = options.max_range;
    for (const LandPolygon& piece : land) {
      const int n = static_cast<int>(piece.vertices.size());
      for (int e = 0; e < n; ++e) {
        // origin + t direction = a + s (b - a), t in [0, range], s in [0, 1]
        const Eigen::Vector2d a = piece.vertices[e], edge = piece.vertices[(e + 1) % n] - a;
        const double denominator = internal::cross(direction, edge);
        if (denominator == 0.0) continue;
        const Eigen::Vector2d w = a - origin;
        const double t = internal::cross(w, edge) / denominator, s = internal::cross(w, direction) / denominator;
        if (t >= 0.0 && t < range && s >= 0.0 && s <= 1.0) range = t;
      }
    }
    scan.bearings[i] = bearing;
    scan.ranges[i] = range;
  }
}

RangeScan scan_land(const std::vector<LandPolygon>& land, const Eigen::Vector2d& origin,
                    const RangeSensorOptions& options) {
  RangeScan scan;
  scan_land(land, origin, options, scan);
  return scan;
}

ConvexRegion safe_region_from_scan(const RangeScan& scan, const std::vector<Eigen::Vector2d>& seed,
                                   const Eigen::Vector2d& towards, const SafeRegionOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw_field_error("safe region options", error);
  if (scan.bearings.size() != scan.ranges.size() || scan.bearings.size() < 3)
    throw_field_error("range scan", "needs as many bearings as ranges, at least 3");
  const internal::Polygon ordered = ConvexRegion::from_vertices(seed, "safe region seed").vertices();
  std::vector<internal::Segment> seen;
  const int n = static_cast<int>(scan.ranges.size());
  seen.reserve(n);
  auto point = [&](int i) {
    return Eigen::Vector2d(scan.origin + scan.ranges[i] * Eigen::Vector2d(std::cos(scan.bearings[i]), std::sin(scan.bearings[i])));
  };
  for (int i = 0; i < n; ++i) seen.push_back({point(i), point((i + 1) % n)});
  return internal::region_clear_of(seen, ordered, towards, options, "the scanned boundary");
}

}  // namespace dockmpc
