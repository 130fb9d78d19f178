// Where the regions a controller's plan keeps S_b in come from, and how they are made
// (docs/formulation.md, "Regions from land", "Route guidance").
#pragma once

#include "dockmpc/corridor.hpp"
#include "dockmpc/route.hpp"
#include "dockmpc/land.hpp"

namespace dockmpc {

// Where the regions the plan keeps S_b in come from (docs/formulation.md, "Regions from land").
enum class RegionSource {
  kGiven,     // the problem's region, for every node
  kCorridor,  // a corridor through the problem's land, planned at the first step from the state
              // then to the berth; each node gets a region by its time along the horizon
  kSensed,    // at every step, the region built from the latest range scan (set_range_scan)
};

const char* to_string(RegionSource source);  // "given", "corridor", "sensed"

struct RegionOptions {
  RegionSource source = RegionSource::kGiven;
  CorridorOptions corridor;   // kCorridor; corridor.region shapes its regions
  SafeRegionOptions sensed;   // kSensed
  // kCorridor whose first region does not hold the berth's S_b: the route through the corridor,
  // whose poses ahead of the vessel the plan's cost nodes are drawn to (docs/formulation.md,
  // "Route guidance"), at corridor.nominal_speed. Where it does (the berth in plain sight) none.
  RouteOptions route;
};

}  // namespace dockmpc
