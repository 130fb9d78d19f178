// The CSV files of `dockmpc solve --trajectory` and `dockmpc dock --log`: one row per node or
// sample, every field written whole (a field that would not fit its buffer is an error, never
// cut short).
#pragma once

#include <string>

#include "dockmpc/closed_loop.hpp"
#include "dockmpc/solver.hpp"
#include "dockmpc/model/vessel_model.hpp"

namespace dockmpc::cli {

// Header names generalise the Northern Clipper's: one alpha per azimuth, one f per thruster.
std::string trajectory_header(const VesselModel& model);
std::string trajectory_csv(const VesselModel& model, const Trajectory& trajectory);
std::string closed_loop_csv(const VesselModel& model, const ClosedLoopRun& run);

}  // namespace dockmpc::cli
