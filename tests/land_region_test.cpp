// Regions computed from the land: safe_region around random poses in each harbour, the regions
// built from simulated range scans, and corridors through the pier harbour. Every region is
// judged against the land by an exact polygon intersection written apart from the library's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "dockmpc/corridor.hpp"
#include "dockmpc/range_sensor.hpp"
#include "dockmpc/scenario.hpp"
#include "dockmpc/vessel.hpp"
#include "polygon_check.hpp"
#include "regions/geometry.hpp"

namespace dockmpc {
namespace {

using testing::Polygon;
using testing::polygons_overlap;

Scenario harbour(const std::string& name) { return load_scenario(std::string(DOCKMPC_SOURCE_DIR "/data/") + name + ".json"); }

bool overlaps_land(const std::vector<LandPolygon>& land, const Polygon& polygon) {
  for (const LandPolygon& piece : land)
    if (polygons_overlap(piece.vertices, polygon)) return true;
  return false;
}

bool holds(const ConvexRegion& region, const Polygon& polygon, double tolerance = 1e-9) {
  for (const Eigen::Vector2d& p : polygon)
    if (region.margin(p) > tolerance) return false;
  return true;
}

// Random poses whose S_b keeps `clearance` from the land, in the harbour's water near start and berth.
std::vector<Eigen::Vector3d> random_poses(const Scenario& s, const Polygon& boundary, double clearance, int count,
                                          unsigned seed) {
  const Eigen::Vector2d a = s.initial_state.head<2>(), b = s.problem.dock_pose.head<2>();
  const Eigen::Vector2d low = a.cwiseMin(b).array() - 150.0, high = a.cwiseMax(b).array() + 150.0;
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector3d> poses;
  for (int tries = 0; static_cast<int>(poses.size()) < count && tries < 100 * count; ++tries) {
    const Eigen::Vector3d pose(low.x() + unit(random) * (high.x() - low.x()), low.y() + unit(random) * (high.y() - low.y()),
                               (2.0 * unit(random) - 1.0) * std::numbers::pi);
    const Polygon placed_boundary = placed(boundary, pose);
    bool on_land = false;
    for (const LandPolygon& piece : s.problem.land) on_land = on_land || internal::contains(piece.vertices, pose.head<2>());
    if (!on_land && !overlaps_land(s.problem.land, placed_boundary) && land_distance(s.problem.land, placed_boundary) > clearance)
      poses.push_back(pose);
  }
  return poses;
}

class LandHarbour : public ::testing::TestWithParam<const char*> {};

TEST_P(LandHarbour, SafeRegionHoldsTheBoundaryAndExcludesAllLand) {
  const Scenario s = harbour(GetParam());
  const Polygon boundary = VesselModel(s.problem.vessel).safety_boundary();
  const SafeRegionOptions options;  // clearance 1 m, at most 8 faces
  const std::vector<Eigen::Vector3d> poses = random_poses(s, boundary, options.clearance, 60, 7);
  ASSERT_EQ(poses.size(), 60u);
  for (const Eigen::Vector3d& pose : poses) {
    const Polygon seed = placed(boundary, pose);
    const ConvexRegion region = safe_region(s.problem.land, seed, s.problem.dock_pose.head<2>(), options);
    EXPECT_TRUE(holds(region, seed)) << "pose " << pose.transpose();
    EXPECT_FALSE(overlaps_land(s.problem.land, region.vertices())) << "pose " << pose.transpose();
    EXPECT_GE(land_distance(s.problem.land, region.vertices()), options.clearance - 1e-6) << "pose " << pose.transpose();
    EXPECT_LE(region.face_count(), options.max_faces);
    // Deterministic: the same input gives the same region.
    EXPECT_EQ(safe_region(s.problem.land, seed, s.problem.dock_pose.head<2>(), options).vertices(), region.vertices());
  }
}

TEST_P(LandHarbour, ScannedRegionNeverIntersectsLand) {
  const Scenario s = harbour(GetParam());
  const Polygon boundary = VesselModel(s.problem.vessel).safety_boundary();
  SafeRegionOptions options;
  options.clearance = 2.0;  // the harbours' sensed clearance: land between rays 1 deg apart
  const RangeSensorOptions sensor;
  const std::vector<Eigen::Vector3d> poses = random_poses(s, boundary, options.clearance, 40, 11);
  ASSERT_EQ(poses.size(), 40u);
  int found = 0;
  for (const Eigen::Vector3d& pose : poses) {
    const RangeScan scan = scan_land(s.problem.land, pose.head<2>(), sensor);
    const Polygon seed = placed(boundary, pose);
    try {
      const ConvexRegion region = safe_region_from_scan(scan, seed, s.problem.dock_pose.head<2>(), options);
      ++found;
      EXPECT_TRUE(holds(region, seed)) << "pose " << pose.transpose();
      EXPECT_FALSE(overlaps_land(s.problem.land, region.vertices())) << "pose " << pose.transpose();
      // Within what the sensor saw.
      for (const Eigen::Vector2d& v : region.vertices()) EXPECT_LE((v - pose.head<2>()).norm(), sensor.max_range + 1e-6);
    } catch (const NoSafeRegion& e) {
      // Only where the seed comes within the clearance of what was seen (S_b beyond max_range).
      EXPECT_NE(std::string(e.what()).find("scanned boundary"), std::string::npos) << e.what();
    }
  }
  EXPECT_GE(found, 36) << "regions found for " << found << " of 40 poses";
}

INSTANTIATE_TEST_SUITE_P(Harbours, LandHarbour,
                         ::testing::Values("trondheim", "lundevagen", "pier", "breakwater", "channel", "marina", "basin"),
                         [](const auto& info) { return std::string(info.param); });

TEST(SafeRegion, FailsCleanlyWhereNothingFits) {
  const Scenario s = harbour("pier");
  const Polygon boundary = VesselModel(s.problem.vessel).safety_boundary();
  try {  // across the pier
    safe_region(s.problem.land, placed(boundary, {120, 0, std::numbers::pi / 2}), {300, 0});
    ADD_FAILURE() << "a region around a seed across the pier";
  } catch (const NoSafeRegion& e) {
    EXPECT_NE(std::string(e.what()).find("no safe region: the seed around ("), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("comes within 1 m of land"), std::string::npos) << e.what();
  }
  try {
    safe_region(s.problem.land, placed(boundary, {-100, 0, 0}), {300, 0});
    ADD_FAILURE() << "a region on land";
  } catch (const NoSafeRegion& e) {
    EXPECT_NE(std::string(e.what()).find("lies on land 'south shore'"), std::string::npos) << e.what();
  }
  std::vector<LandPolygon> broken = s.problem.land;
  broken[1].vertices[2].x() = std::numeric_limits<double>::quiet_NaN();
  try {
    safe_region(broken, placed(boundary, s.initial_state.head<3>()), {300, 0});
    ADD_FAILURE() << "land with a NaN vertex accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("land[1] 'pier': vertices must be finite"), std::string::npos) << e.what();
  }
  broken = s.problem.land;
  broken[0].vertices.resize(2);
  EXPECT_THROW(plan_corridor(broken, boundary, s.initial_state.head<3>(), s.problem.dock_pose), std::invalid_argument);
  SafeRegionOptions bad;
  bad.max_faces = 2;
  EXPECT_THROW(safe_region(s.problem.land, placed(boundary, s.initial_state.head<3>()), {300, 0}, bad), std::invalid_argument);
}

// The largest disc in a convex region, against known figures: a slip's band (half its width), a
// 3-4-5 triangle (inradius 1) and a regular hexagon of unit side (its apothem).
TEST(SafeRegion, InscribedRadiusIsTheLargestDiscInside) {
  using internal::inscribed_radius;
  EXPECT_NEAR(inscribed_radius(ConvexRegion::from_vertices({{0, 20}, {600, 20}, {600, 68}, {0, 68}})), 24.0, 1e-9);
  EXPECT_NEAR(inscribed_radius(ConvexRegion::from_vertices({{0, 0}, {4, 0}, {0, 3}})), 1.0, 1e-9);
  std::vector<Eigen::Vector2d> hexagon;
  for (int k = 0; k < 6; ++k) hexagon.emplace_back(5.0 + std::cos(k * std::numbers::pi / 3), -2.0 + std::sin(k * std::numbers::pi / 3));
  EXPECT_NEAR(inscribed_radius(ConvexRegion::from_vertices(hexagon)), std::sqrt(3.0) / 2.0, 1e-9);
}

TEST(SafeRegion, ReachesTowardsAVisibleTarget) {
  const Scenario s = harbour("pier");
  const Polygon boundary = VesselModel(s.problem.vessel).safety_boundary();
  const Eigen::Vector3d start = s.initial_state.head<3>();
  const Eigen::Vector2d target(400, -150);  // in sight across the west basin
  const ConvexRegion towards = safe_region(s.problem.land, placed(boundary, start), target);
  // The seed swept to the target lies in the region: its centre reaches the target.
  EXPECT_LE(towards.margin(target + (placed(boundary, start)[0] - start.head<2>())), 1e-9);
  EXPECT_LE(towards.margin(target), 0.0);
}

TEST(RangeSensor, RaysReturnTheDistanceToTheWalls) {
  const std::vector<LandPolygon> room{{"north", {{10, -50}, {20, -50}, {20, 50}, {10, 50}}},
                                      {"south", {{-30, -50}, {-20, -50}, {-20, 50}, {-30, 50}}}};
  RangeSensorOptions sensor;
  sensor.beams = 8;
  sensor.max_range = 30.0;
  const RangeScan scan = scan_land(room, {0, 0}, sensor);
  ASSERT_EQ(scan.ranges.size(), 8u);
  EXPECT_NEAR(scan.ranges[0], 10.0, 1e-12);                 // north
  EXPECT_NEAR(scan.ranges[1], 10.0 * std::sqrt(2.0), 1e-9); // north-east
  EXPECT_NEAR(scan.ranges[2], 30.0, 1e-12);                 // east: nothing within range
  EXPECT_NEAR(scan.ranges[4], 20.0, 1e-9);                  // south
  RangeSensorOptions bad;
  bad.beams = 2;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("beams"), std::string::npos);
}

TEST(Corridor, ThroughThePierHarbourEachRegionClearAndOverlappingTheNext) {
  const Scenario s = harbour("pier");
  const Polygon boundary = VesselModel(s.problem.vessel).safety_boundary();
  const Eigen::Vector3d start = s.initial_state.head<3>(), berth = s.problem.dock_pose;
  // No convex region holds both: the straight line from start to berth crosses the pier.
  EXPECT_TRUE(overlaps_land(s.problem.land, {start.head<2>(), berth.head<2>(), 0.5 * (start + berth).head<2>() + Eigen::Vector2d(0.01, 0)}));
  const CorridorOptions options;
  const Corridor corridor = plan_corridor(s.problem.land, boundary, start, berth, options);
  ASSERT_GE(corridor.regions.size(), 2u);
  ASSERT_EQ(corridor.overlaps.size(), corridor.regions.size() - 1);
  ASSERT_EQ(corridor.links.size(), corridor.regions.size() - 1);
  EXPECT_TRUE(holds(corridor.regions.front(), placed(boundary, start)));
  EXPECT_TRUE(holds(corridor.regions.back(), placed(boundary, berth)));
  for (const ConvexRegion& region : corridor.regions) {
    EXPECT_FALSE(overlaps_land(s.problem.land, region.vertices()));
    EXPECT_LE(region.face_count(), options.region.max_faces);
  }
  for (std::size_t i = 0; i + 1 < corridor.regions.size(); ++i) {
    const Polygon link = placed(boundary, corridor.links[i]);
    // Consecutive regions overlap by at least the safety boundary: S_b at the link is in both.
    EXPECT_TRUE(holds(corridor.regions[i], link)) << "link " << i;
    EXPECT_TRUE(holds(corridor.regions[i + 1], link)) << "link " << i;
    EXPECT_TRUE(holds(corridor.overlaps[i], link)) << "link " << i;
    for (const Eigen::Vector2d& v : corridor.overlaps[i].vertices()) {
      EXPECT_LE(corridor.regions[i].margin(v), 1e-6);
      EXPECT_LE(corridor.regions[i + 1].margin(v), 1e-6);
    }
    if (i > 0) EXPECT_GT(corridor.link_arc[i], corridor.link_arc[i - 1]);
  }
  ASSERT_EQ(corridor.link_course.size(), corridor.links.size());
  ASSERT_EQ(corridor.room_to_turn.size(), corridor.regions.size());
  if (!corridor.links.empty()) EXPECT_EQ(corridor.link_course.back(), s.problem.dock_pose(2)) << "into the berth's region";
  for (std::size_t i = 0; i + 1 < corridor.links.size(); ++i) {
    // Elsewhere the path's course at the link: from the link towards the berth.
    const Eigen::Vector2d ahead = corridor.links[i].head<2>() + Eigen::Vector2d(std::cos(corridor.link_course[i]), std::sin(corridor.link_course[i]));
    EXPECT_LE(corridor.arc_of(corridor.links[i].head<2>()), corridor.arc_of(ahead) + 1e-9) << "link " << i;
  }
  EXPECT_LE(corridor.max_faces(), options.region.max_faces);
  // Stages along the path never go back, and every stage's region holds the path's start and end where they belong.
  int previous = 0;
  for (double arc = 0.0; arc < 1000.0; arc += 5.0) {
    const int stage = corridor.stage_at_arc(arc);
    EXPECT_GE(stage, previous);
    EXPECT_EQ(stage % 2, 0);
    EXPECT_LT(stage, corridor.stage_count());
    previous = stage;
  }
  EXPECT_EQ(previous, corridor.stage_count() - 1);
}

// A harbour, its vessel's S_b and the corridor options as the Controller plans with them (the
// berth kept its spatial back-off inside).
struct CorridorCase {
  Scenario s;
  Polygon boundary;
  CorridorOptions options;
};
CorridorCase corridor_case(const char* name) {
  CorridorCase c{harbour(name), {}, {}};
  c.boundary = VesselModel(c.s.problem.vessel).safety_boundary();
  c.options = c.s.controller.regions.corridor;
  c.options.berth_margin = c.s.controller.spatial_backoff;
  return c;
}

// The corridor's first region holds S_b at the start, its last at the berth, none touches land,
// and S_b at each link lies in both regions it links.
void expect_chain_from_start_to_berth(const Corridor& corridor, const Scenario& s, const Polygon& boundary,
                                      const Eigen::Vector3d& start) {
  EXPECT_TRUE(holds(corridor.regions.front(), placed(boundary, start)));
  EXPECT_TRUE(holds(corridor.regions.back(), placed(boundary, s.problem.dock_pose)));
  for (const ConvexRegion& region : corridor.regions) EXPECT_FALSE(overlaps_land(s.problem.land, region.vertices()));
  for (std::size_t i = 0; i + 1 < corridor.regions.size(); ++i) {
    const Polygon link = placed(boundary, corridor.links[i]);
    EXPECT_TRUE(holds(corridor.regions[i], link) && holds(corridor.regions[i + 1], link)) << "link " << i;
  }
}

// The channel water campaign's run 452 (docs/benchmarks.md, session 23): from the channel's first
// leg the chain's third region, grown from a link at the inner corner, held the berth's S_b only
// 0.24 m inside its diagonal face, and the chain ended there; the plan, which keeps the spatial
// back-off (1.5 m) inside, stopped the vessel 2.5 m short of the berth for 1200 s. The last region
// holds the berth's S_b with the berth margin, as the goal grown from the berth does.
TEST(Corridor, TheLastRegionHoldsTheBerthWithTheBerthMargin) {
  const auto [s, boundary, options] = corridor_case("channel");
  const Eigen::Vector3d start(426.6112259305838, 143.4751635970904, 91.50326112527273 * std::numbers::pi / 180.0);
  ASSERT_GT(options.berth_margin, 1.0);
  const Corridor corridor = plan_corridor(s.problem.land, boundary, start, s.problem.dock_pose, options);
  expect_chain_from_start_to_berth(corridor, s, boundary, start);
  for (const Eigen::Vector2d& v : placed(boundary, s.problem.dock_pose))
    EXPECT_LE(corridor.regions.back().margin(v), -options.berth_margin + 1e-9) << v.transpose();
}

// The breakwater water campaign's run 21 (docs/benchmarks.md): the path turns back round the mole's
// head so tightly that no pose along it with the path's heading seeds a region that gets further;
// links at other headings do (measured: without them the chain stalled 604 m along the path of
// 696 m; with them, 4 regions).
TEST(Corridor, LinksTurnThroughATightCorner) {
  const auto [s, boundary, options] = corridor_case("breakwater");
  const Eigen::Vector3d start(287.09214934340184, 711.9122125678748, 53.73494834736837 * std::numbers::pi / 180.0);
  const Corridor corridor = plan_corridor(s.problem.land, boundary, start, s.problem.dock_pose, options);
  ASSERT_GE(corridor.regions.size(), 3u);
  expect_chain_from_start_to_berth(corridor, s, boundary, start);
}

// The marina water campaign's starts across the slips' mouths (runs 7, 14, 25: from beyond the
// next finger, from the north-east, from the next slip's mouth): with a last leg of one vessel
// length the leg begins with the bow already in the slip, and no path pose lies in both the
// region outside and the slip's own, so no corridor could be had at any step (measured: the
// chain stalled at (141-145, 33) m, the leg's start, in each). With a leg of two lengths where
// that fails, each has one, its last region the slip's.
TEST(Corridor, IntoASlipFromAcrossItsMouth) {
  const auto [s, boundary, options] = corridor_case("marina");
  constexpr double kDegree = std::numbers::pi / 180.0;
  for (const Eigen::Vector3d start : {Eigen::Vector3d(128.697, 208.616, 36.465 * kDegree),
                                      Eigen::Vector3d(486.756, 446.194, -128.270 * kDegree),
                                      Eigen::Vector3d(180.968, 89.099, -39.180 * kDegree)}) {
    CorridorOptions one_length = options;  // the default's first try: S_b's length
    one_length.final_leg = 0.0;
    for (const Eigen::Vector2d& a : boundary)
      for (const Eigen::Vector2d& b : boundary) one_length.final_leg = std::max(one_length.final_leg, a.x() - b.x());
    EXPECT_THROW(plan_corridor(s.problem.land, boundary, start, s.problem.dock_pose, one_length), NoSafeRegion);
    const Corridor corridor = plan_corridor(s.problem.land, boundary, start, s.problem.dock_pose, options);
    ASSERT_GE(corridor.regions.size(), 2u) << start.transpose();
    expect_chain_from_start_to_berth(corridor, s, boundary, start);
  }
}

// The marina water campaign's starts in the slip's band beyond the fingers' heads, bow away from
// the berth (runs 35 and 43, 276 m and 317 m north): the slip's region holds S_b there but is too
// narrow to turn it, so one region for the whole way would leave only backing in (measured: both
// jammed 14 m short). The chain starts with a region of its own.
TEST(Corridor, FromTheSlipsBandBowAwayStartsWhereTheTurnFits) {
  const auto [s, boundary, options] = corridor_case("marina");
  constexpr double kDegree = std::numbers::pi / 180.0;
  for (const Eigen::Vector3d start : {Eigen::Vector3d(275.906, 50.406, 13.870 * kDegree),
                                      Eigen::Vector3d(317.158, 36.778, 7.629 * kDegree)}) {
    const Corridor corridor = plan_corridor(s.problem.land, boundary, start, s.problem.dock_pose, options);
    ASSERT_GE(corridor.regions.size(), 2u) << start.transpose();
    EXPECT_TRUE(holds(corridor.regions.back(), placed(boundary, start))) << "the slip's region holds the start";
    const Eigen::Vector3d across(start(0), start(1), start(2) + 90.0 * kDegree);
    EXPECT_FALSE(holds(corridor.regions.back(), placed(boundary, across))) << "but not the vessel turned across it";
    EXPECT_FALSE(corridor.room_to_turn.back());
    EXPECT_TRUE(corridor.room_to_turn.front());
    // Into the slip's region (and the overlap before it) only bow first, at the berth's heading.
    for (int stage = 1; stage < corridor.stage_count(); ++stage) {
      EXPECT_FALSE(corridor.may_enter(stage, start(2))) << "stage " << stage;
      EXPECT_TRUE(corridor.may_enter(stage, s.problem.dock_pose(2) + 80.0 * kDegree)) << "stage " << stage;
      EXPECT_FALSE(corridor.may_enter(stage, s.problem.dock_pose(2) + 100.0 * kDegree)) << "stage " << stage;
    }
    expect_chain_from_start_to_berth(corridor, s, boundary, start);
  }
}

TEST(Corridor, NoPathIsAClearError) {
  const Scenario s = harbour("pier");
  const Polygon boundary = VesselModel(s.problem.vessel).safety_boundary();
  std::vector<LandPolygon> land = s.problem.land;
  land.push_back({"dam across the basin", {{250, -320}, {270, -320}, {270, 320}, {250, 320}}});  // closes the way round
  try {
    plan_corridor(land, boundary, s.initial_state.head<3>(), s.problem.dock_pose);
    ADD_FAILURE() << "a corridor through a dam";
  } catch (const NoSafeRegion& e) {
    EXPECT_NE(std::string(e.what()).find("no corridor: no path"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dockmpc
