// Land, and convex safe regions computed from it (docs/formulation.md, "Regions from land").
//
// safe_region() finds, deterministically, a convex polygon that contains a seed (the safety
// boundary S_b at a pose), keeps a clearance from every piece of land, and reaches from the seed
// towards a target point: the seed is first swept straight towards the target as far as it stays
// clear, then separating half-planes are placed at the land points nearest the seed, nearest first
// (the greedy step of IRIS, Deits and Tedrake 2014, with the seed polygon in place of its
// ellipse), and the seed grows into the region found for a few passes. The result passes
// ConvexRegion's checks and has at most max_faces faces (more are cut off, so it only shrinks).
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

#include "dockmpc/geometry.hpp"
#include "dockmpc/region.hpp"

namespace dockmpc {

// A piece of land or quay: a simple polygon (need not be convex), NED [m].
struct LandPolygon {
  std::string name;
  std::vector<Eigen::Vector2d> vertices;
};

struct SafeRegionOptions {
  double reach = 300.0;        // [m] the region stays inside the seed's bounding box grown by this
  double clearance = 1.0;      // [m] kept between the region and all land
  int max_faces = 8;           // at most this many faces (>= 3)
  int growth_passes = 3;       // IRIS-like passes of growing the seed into the last region
  bool IsValid(std::string* error) const;
};

// No convex region fits: the seed overlaps land or lies inside it. The message says where.
class NoSafeRegion : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `seed`: a convex polygon (either orientation), NED [m]. Throws NoSafeRegion when no region
// fits, std::invalid_argument for bad options or a seed that is not a polygon.
ConvexRegion safe_region(const std::vector<LandPolygon>& land, const std::vector<Eigen::Vector2d>& seed,
                         const Eigen::Vector2d& towards, const SafeRegionOptions& options = {});

// placed(): dockmpc/geometry.hpp.

// True when the polygon (any simple one, NED) shares a point with a piece of land; exact
// segment-crossing and point-in-polygon tests.
bool touches_land(const std::vector<LandPolygon>& land, const std::vector<Eigen::Vector2d>& polygon);
// The smallest distance from the polygon to any land [m]; 0 when it touches land.
double land_distance(const std::vector<LandPolygon>& land, const std::vector<Eigen::Vector2d>& polygon);

}  // namespace dockmpc
