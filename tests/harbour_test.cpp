// The harbour scenarios: geometry checks (region convex, clear of the land, the hull fits at the
// start and at the berth) and closed-loop regression runs against recorded results.
#include <gtest/gtest.h>

#include <cmath>

#include "dockmpc/closed_loop.hpp"
#include "dockmpc/region.hpp"
#include "dockmpc/scenario.hpp"
#include "nlp_fixtures.hpp"
#include "polygon_check.hpp"

namespace dockmpc {
namespace {

using testing::Polygon;
using testing::polygons_overlap;
using testing::cross;

bool overlaps_land(const Scenario& s, const Polygon& polygon);

Polygon hull_at(const Scenario& s, const Eigen::Vector3d& pose) {
  Polygon hull;
  const double c = std::cos(pose(2)), sn = std::sin(pose(2));
  for (const Eigen::Vector2d& v : s.problem.vessel.hull) {
    const Eigen::Vector2d b = s.problem.vessel.safety_scale * v;
    hull.emplace_back(pose(0) + c * b.x() - sn * b.y(), pose(1) + sn * b.x() + c * b.y());
  }
  return hull;
}

bool overlaps_land(const Scenario& s, const Polygon& polygon) {
  for (const LandPolygon& land : s.problem.land)
    if (polygons_overlap(land.vertices, polygon)) return true;
  return false;
}

class Harbour : public ::testing::TestWithParam<const char*> {
 protected:
  Scenario scenario() const { return load_scenario(std::string(DOCKMPC_SOURCE_DIR "/data/") + GetParam() + ".json"); }
};

TEST_P(Harbour, RegionIsConvexClearOfLandAndHoldsTheHullAtStartAndBerth) {
  const Scenario s = scenario();
  const ConvexRegion region = ConvexRegion::from_vertices(s.problem.region);  // throws unless convex
  ASSERT_GE(s.problem.land.size(), 2u);
  bool some_land_is_non_convex = false;
  for (const LandPolygon& land : s.problem.land) {
    EXPECT_FALSE(polygons_overlap(region.vertices(), land.vertices)) << land.name;
    for (std::size_t i = 0; i < land.vertices.size(); ++i) {
      const auto& a = land.vertices[i];
      const auto& b = land.vertices[(i + 1) % land.vertices.size()];
      const auto& c = land.vertices[(i + 2) % land.vertices.size()];
      if (cross(b - a, c - b) * cross(land.vertices[1] - land.vertices[0], land.vertices[2] - land.vertices[1]) < 0)
        some_land_is_non_convex = true;
    }
  }
  EXPECT_TRUE(some_land_is_non_convex) << "the land is drawn as simple convex blocks";
  const Eigen::Vector3d start = s.initial_state.head<3>();
  for (const auto& pose : {start, s.problem.dock_pose}) {
    for (const Eigen::Vector2d& vertex : hull_at(s, pose)) EXPECT_LT(region.margin(vertex), 0.0) << GetParam();
  }
  // The berth is alongside a quay: the hull (without margin) is a few metres off the land.
  double gap = 1e300;
  const double c = std::cos(s.problem.dock_pose(2)), sn = std::sin(s.problem.dock_pose(2));
  for (const Eigen::Vector2d& v : s.problem.vessel.hull) {
    const Eigen::Vector2d p(s.problem.dock_pose(0) + c * v.x() - sn * v.y(), s.problem.dock_pose(1) + sn * v.x() + c * v.y());
    for (const LandPolygon& land : s.problem.land)
      for (std::size_t i = 0; i < land.vertices.size(); ++i) {
        const Eigen::Vector2d a = land.vertices[i], b = land.vertices[(i + 1) % land.vertices.size()];
        const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        gap = std::min(gap, (a + t * (b - a) - p).norm());
      }
  }
  EXPECT_GT(gap, 1.0);
  EXPECT_LT(gap, 10.0);
  // The start needs a turn of more than 90 degrees.
  EXPECT_GT(std::abs(std::remainder(s.problem.dock_pose(2) - start(2), 2 * 3.14159265358979323846)),
            90.0 * 3.14159265358979323846 / 180.0);
}

struct Recorded {
  const char* harbour;
  SolverBackend backend;
  double time_to_dock_s;  // as first recorded with this backend
};

class HarbourDocking : public ::testing::TestWithParam<Recorded> {};

// A generous CPU budget makes the run depend on Ipopt's iterations, not on the machine's load.
TEST_P(HarbourDocking, DocksAsWellAsRecorded) {
  const Recorded recorded = GetParam();
  Scenario s = load_scenario(std::string(DOCKMPC_SOURCE_DIR "/data/") + recorded.harbour + ".json");
  s.solver.backend = recorded.backend;
  ControllerOptions controller = s.controller;
  controller.max_solve_time = 30.0;
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, controller, s.simulation, s.initial_state);
  const ClosedLoopSummary& summary = run.summary;
  std::printf("%s: docked %d in %.1f s, settled %d, final %.3f m %.3f deg, closest %.2f m, %d fallbacks, median %d it\n",
              recorded.harbour, summary.docked, summary.time_to_dock_s, summary.settled, summary.final_position_error_m,
              summary.final_heading_error_deg, summary.min_boundary_distance_m, summary.fallbacks,
              static_cast<int>(summary.iterations_median));
  EXPECT_TRUE(summary.success);
  EXPECT_TRUE(summary.settled);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
  // Settled far inside the criterion (1 m, 2 deg) at the end of the dwell, in calm water.
  EXPECT_LT(summary.final_position_error_m, 0.2);
  EXPECT_LT(summary.final_heading_error_deg, 0.5);
  ASSERT_FALSE(run.samples.empty());
  EXPECT_NEAR(run.samples.back().time - summary.time_last_entered_s, summary.dwell_s, 1e-9)
      << "the log's last row is the final state, at the end of the dwell";
  EXPECT_LE(summary.time_to_dock_s, 1.1 * recorded.time_to_dock_s) << "docking got slower than recorded";
  // Bow first in transit: while faster than 2 m/s the vessel moves ahead with a drift angle under
  // 37 degrees (u > 0.8 |(u, v)|); a ship turning at speed drifts, and the Lundevagen run slows
  // through 2 m/s with 28 degrees of drift as it starts its turn in the basin.
  for (const Sample& sample : run.samples) {
    const double speed = std::hypot(sample.state(3), sample.state(4));
    if (speed > 2.0) EXPECT_GT(sample.state(3), 0.8 * speed) << "at t = " << sample.time;
    EXPECT_LT(speed, 3.2);  // within the model's validity
  }
}

struct LandOnly {
  const char* harbour;
  RegionSource source;
  SolverBackend backend;
  double time_to_dock_s;  // as first recorded
  int corridor_regions;   // with a corridor
};

class LandOnlyDocking : public ::testing::TestWithParam<LandOnly> {};

// The harbours with their land only: regions from a corridor or from the range sensor. The plant's
// S_b and hull are checked against the land polygons at every plant sub-step (the summary's
// distances, exact polygon intersection) and, independently, at every sample here. (Ipopt flies
// the pier corridor too, docking in 443 s, but takes 5 minutes: the per-node regions' solves by
// both backends are compared in sensitivity_test.)
TEST_P(LandOnlyDocking, DocksWithTheHullClearOfAllLand) {
  const LandOnly c = GetParam();
  Scenario s = load_scenario(std::string(DOCKMPC_SOURCE_DIR "/data/") + c.harbour + ".json");
  use_regions(s, c.source);
  s.solver.backend = c.backend;
  const ClosedLoopRun run =
      run_closed_loop(s.problem, s.solver, testing::generous_budget(s.controller), s.simulation, s.initial_state);
  const ClosedLoopSummary& summary = run.summary;
  std::printf("%s (%s, %s): docked %d in %.1f s, settled %d, final %.3f m %.3f deg, S_b %.2f m and hull %.2f m from land, "
              "%zu corridor regions, %d fallbacks\n",
              c.harbour, to_string(c.source), to_string(c.backend), summary.docked, summary.time_to_dock_s,
              summary.settled, summary.final_position_error_m, summary.final_heading_error_deg,
              summary.min_boundary_distance_m, summary.min_hull_distance_m, run.corridor.regions.size(), summary.fallbacks);
  EXPECT_TRUE(summary.success);
  EXPECT_TRUE(summary.settled);
  EXPECT_GT(summary.min_boundary_distance_m, 0.0);
  EXPECT_GT(summary.min_hull_distance_m, 0.0);
  EXPECT_LE(summary.time_to_dock_s, 1.1 * c.time_to_dock_s) << "docking got slower than recorded";
  EXPECT_EQ(summary.safe_stops, 0);
  // On the berth (0.2 m, 0.5 deg) within 30 s of first meeting the criterion, so within the dwell
  // (measured: 0-1.6 s after docking in every harbour here).
  EXPECT_GE(summary.time_to_berth_s, 0.0) << "not within 0.2 m and 0.5 deg by the end of the dwell";
  EXPECT_LE(summary.time_to_berth_s - summary.time_to_dock_s, 30.0);
  EXPECT_LT(summary.final_position_error_m, 0.2);
  int previous_stage = 0;
  for (const Sample& sample : run.samples) {
    EXPECT_FALSE(overlaps_land(s, hull_at(s, sample.state.head<3>()))) << "at t = " << sample.time;
    if (c.source == RegionSource::kCorridor) {
      EXPECT_GE(sample.region_stage, previous_stage) << "at t = " << sample.time;
      previous_stage = sample.region_stage;
    }
    EXPECT_FALSE(sample.region.empty()) << "at t = " << sample.time;
  }
  if (c.source == RegionSource::kCorridor) {
    EXPECT_EQ(static_cast<int>(run.corridor.regions.size()), c.corridor_regions);
    EXPECT_EQ(previous_stage, run.corridor.stage_count() - 1) << "the berth's region reached";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Harbours, LandOnlyDocking,
    // Recorded with the hand-over by the plan's progress (session 12); at the nominal pace the
    // pier docked at 457.2 s, the channel at 713.0 s.
    ::testing::Values(LandOnly{"pier", RegionSource::kCorridor, SolverBackend::kRiccati, 483.2, 5},
                      // The gallery (docs/scenarios.md). The breakwater's way in leads away from the
                      // berth first: without the route the vessel stalls 150 m from it. Handed from
                      // region to region by the plan's progress (session 12) it docks at 964.2 s
                      // (866.8 s at the nominal pace: the plan reaches each of the 8 overlaps first).
                      LandOnly{"breakwater", RegionSource::kCorridor, SolverBackend::kRiccati, 964.2, 8},
                      // The channel flies the fault-tolerant configuration since session 33
                      // (docked at 752.2 s; the configuration before: 778.7 s).
                      LandOnly{"channel", RegionSource::kCorridor, SolverBackend::kRiccati, 752.2, 4},
                      LandOnly{"marina", RegionSource::kCorridor, SolverBackend::kRiccati, 307.7, 2},
                      LandOnly{"basin", RegionSource::kCorridor, SolverBackend::kRiccati, 455.6, 2},
                      LandOnly{"trondheim", RegionSource::kCorridor, SolverBackend::kRiccati, 190.0, 1},
                      LandOnly{"lundevagen", RegionSource::kSensed, SolverBackend::kRiccati, 236.0, 0}),
    [](const auto& info) {
      return std::string(info.param.harbour) + "_" + to_string(info.param.source) + "_" + to_string(info.param.backend);
    });

INSTANTIATE_TEST_SUITE_P(Scenarios, Harbour, ::testing::Values("trondheim", "lundevagen"),
                         [](const auto& info) { return std::string(info.param); });
INSTANTIATE_TEST_SUITE_P(Recorded, HarbourDocking,
                         ::testing::Values(Recorded{"trondheim", SolverBackend::kIpopt, 190.0},
                                           Recorded{"lundevagen", SolverBackend::kIpopt, 234.0},
                                           Recorded{"trondheim", SolverBackend::kRiccati, 190.0},
                                           Recorded{"lundevagen", SolverBackend::kRiccati, 236.0}),
                         [](const auto& info) {
                           return std::string(info.param.harbour) + "_" + to_string(info.param.backend);
                         });

}  // namespace
}  // namespace dockmpc
