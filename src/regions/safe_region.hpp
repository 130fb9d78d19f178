// The core of safe_region(): a convex region around a seed, clear of a set of obstacle segments
// (land edges, or the edges of what a range sensor sees). Shared by the land and scan variants.
#pragma once

#include <string>
#include <vector>

#include "dockmpc/land.hpp"
#include "regions/geometry.hpp"

namespace dockmpc::internal {

// `seed` convex, counter-clockwise; `what` names the obstacles in errors ("land", "the scan").
ConvexRegion region_clear_of(const std::vector<Segment>& obstacles, const Polygon& seed, const Point& towards,
                             const SafeRegionOptions& options, const std::string& what);

std::vector<Polygon> land_polygons(const std::vector<LandPolygon>& land);

// The convex polygon cut down to at most max_faces by chords (each time the vertex whose chord,
// between its neighbours, cuts the least area and keeps `seed` inside): it only shrinks. Empty
// when no such cut is left.
Polygon with_at_most(Polygon region, const Polygon& seed, int max_faces);

// Every point of `polygon` in the region (to rounding).
bool holds(const ConvexRegion& region, const Polygon& polygon);

}  // namespace dockmpc::internal
