// A lidar-like range sensor in the plane, and the safe region built from what it sees (the
// on-line regions of Martinsen, Bitar, Lekkas and Gros, IEEE Access 2020).
//
// scan_land() casts `beams` rays evenly over a full turn from the sensor (at the vessel's origin)
// against the land polygons; a ray that hits nothing within max_range returns max_range.
// safe_region_from_scan() knows only the returned points: the polygon they make (each point
// joined to the next, so beyond max_range counts as unknown, hence as land) bounds the free water,
// and the region keeps `clearance` from it; land that pokes in between two rays is what the
// clearance is for (at range r the rays are r * 2 pi / beams apart).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "dockmpc/land.hpp"

namespace dockmpc {

struct RangeSensorOptions {
  double max_range = 200.0;  // [m]
  int beams = 360;           // over a full turn (1 deg resolution)
  bool IsValid(std::string* error) const;
};

struct RangeScan {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // NED [m]
  std::vector<double> bearings;                      // [rad] NED, from north towards east
  std::vector<double> ranges;                        // [m], max_range where nothing was hit
  double max_range = 0.0;
};

RangeScan scan_land(const std::vector<LandPolygon>& land, const Eigen::Vector2d& origin,
                    const RangeSensorOptions& options);
// Fills `scan` in place (its vectors keep their storage after the first call).
void scan_land(const std::vector<LandPolygon>& land, const Eigen::Vector2d& origin, const RangeSensorOptions& options,
               RangeScan& scan);

// Throws NoSafeRegion when the seed comes within the clearance of the seen boundary.
ConvexRegion safe_region_from_scan(const RangeScan& scan, const std::vector<Eigen::Vector2d>& seed,
                                   const Eigen::Vector2d& towards, const SafeRegionOptions& options);

}  // namespace dockmpc
