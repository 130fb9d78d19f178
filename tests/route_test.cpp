// The route through a corridor (include/dockmpc/route.hpp): it runs from the start to the berth
// without gaps, keeps its clearance from land (judged by a point-to-edge distance written here,
// apart from the library's geometry), rounds the corners, has a continuous heading, and its
// reference pose turns to the berth's and ends on the berth.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "dockmpc/corridor.hpp"
#include "dockmpc/route.hpp"
#include "dockmpc/scenario.hpp"
#include "dockmpc/vessel.hpp"
#include "polygon_check.hpp"

namespace dockmpc {
namespace {

constexpr double kPi = std::numbers::pi;

Scenario harbour(const std::string& name) { return load_scenario(std::string(DOCKMPC_SOURCE_DIR "/data/") + name + ".json"); }

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double t = d.squaredNorm() > 0.0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

// Distance of a point to the land; 0 on land.
double to_land(const std::vector<LandPolygon>& land, const Eigen::Vector2d& p) {
  double nearest = std::numeric_limits<double>::infinity();
  for (const LandPolygon& piece : land) {
    if (testing::inside(piece.vertices, p)) return 0.0;
    const auto& v = piece.vertices;
    for (std::size_t i = 0; i < v.size(); ++i) nearest = std::min(nearest, point_segment_distance(p, v[i], v[(i + 1) % v.size()]));
  }
  return nearest;
}

// Distance of a segment clear of land to the land: the nearest of its ends to the land's edges
// and of the land's vertices to it (segments that do not cross are nearest at an end of one).
double segment_to_land(const std::vector<LandPolygon>& land, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  double nearest = std::min(to_land(land, a), to_land(land, b));
  for (const LandPolygon& piece : land)
    for (const auto& v : piece.vertices) nearest = std::min(nearest, point_segment_distance(v, a, b));
  return nearest;
}

struct Planned {
  Scenario scenario;
  Corridor corridor;
  double clearance;  // the corridor path's: S_b's circumradius
};

Planned planned(const std::string& name) {
  Scenario s = harbour(name);
  const std::vector<Eigen::Vector2d> boundary = VesselModel(s.problem.vessel).safety_boundary();
  double radius = 0.0;
  for (const auto& v : boundary) radius = std::max(radius, v.norm());
  Corridor corridor = plan_corridor(s.problem.land, boundary, s.initial_state.head<3>(), s.problem.dock_pose,
                                    s.controller.regions.corridor);
  return {std::move(s), std::move(corridor), radius};
}

class HarbourRoute : public ::testing::TestWithParam<const char*> {};

TEST_P(HarbourRoute, RunsStartToBerthClearOfLandWithRoundedCorners) {
  const Planned p = planned(GetParam());
  const Route route(p.corridor.path, p.scenario.problem.dock_pose(2), p.scenario.problem.land, p.clearance);
  const auto& points = route.points();
  EXPECT_NEAR((points.front() - p.corridor.path.front()).norm(), 0.0, 1e-9);
  EXPECT_NEAR((points.back() - p.corridor.path.back()).norm(), 0.0, 1e-9);
  // No leg longer than the spacing (1 m), to rounding.
  for (std::size_t i = 0; i + 1 < points.size(); ++i) ASSERT_LE((points[i + 1] - points[i]).norm(), 1.0 + 1e-9) << i;
  // Each route point keeps at least what the coarse path keeps there (the path's own
  // clearance, less where its legs come nearer the land, e.g. at the berth), judged per sample
  // against the nearest of the path's legs' clearances.
  double path_clearance = p.clearance;
  for (std::size_t i = 0; i + 1 < p.corridor.path.size(); ++i)
    path_clearance = std::min(path_clearance, segment_to_land(p.scenario.problem.land, p.corridor.path[i], p.corridor.path[i + 1]));
  for (const auto& point : points) EXPECT_GE(to_land(p.scenario.problem.land, point), path_clearance - 1e-6);
  // The corners with room for an arc got one; the route is shorter than the path it rounds.
  int rounded = 0;
  for (double r : route.corner_radii()) rounded += r > 0.0;
  EXPECT_GE(rounded, 1);
  double path_length = 0.0;
  for (std::size_t i = 0; i + 1 < p.corridor.path.size(); ++i) path_length += (p.corridor.path[i + 1] - p.corridor.path[i]).norm();
  EXPECT_LT(route.length(), path_length);
  EXPECT_GT(route.length(), (points.back() - points.front()).norm());
  // The heading is continuous: over 0.5 m it turns by 0.5 m / the arc's radius. Measured: 0.029 rad
  // (pier, its tightest arc 17 m) and 0.020 (breakwater); 0.1 would still allow arcs of 5 m.
  double largest_turn = 0.0;
  for (double s = 0.0; s + 0.5 <= route.length(); s += 0.5)
    largest_turn = std::max(largest_turn, std::abs(route.tangent_heading(s + 0.5) - route.tangent_heading(s)));
  EXPECT_LT(largest_turn, 0.1);
  // The reference pose: the route's point, heading turned to the berth's at the end, the berth beyond.
  const Eigen::Vector3d& berth = p.scenario.problem.dock_pose;
  const Eigen::Vector3d end = route.reference(route.length());
  EXPECT_NEAR((end.head<2>() - berth.head<2>()).norm(), 0.0, 1e-9);
  EXPECT_NEAR(std::remainder(end(2) - berth(2), 2 * kPi), 0.0, 1e-12);
  EXPECT_EQ(route.reference(route.length() + 100.0), end);
  EXPECT_LT((route.reference(route.length() - 1e-6) - end).norm(), 1e-5);  // no jump at the hand-over
  for (double s = 0.0; s + 1.0 <= route.length(); s += 1.0)
    ASSERT_LT((route.reference(s + 1.0) - route.reference(s)).cwiseAbs().maxCoeff(), 1.0 + 1e-9) << s;
  // Astern: the same points, the heading the tangent's reverse until the approach, the berth's at
  // the end, continuous in between.
  for (double s = 0.0; s + 1.0 <= route.length(); s += 1.0) {
    const Eigen::Vector3d astern = route.reference(s, true), ahead = route.reference(s);
    ASSERT_EQ(astern.head<2>(), ahead.head<2>()) << s;
    if (s < route.length() - RouteOptions{}.approach)
      ASSERT_NEAR(astern(2), route.tangent_heading(s) + kPi, 1e-12) << s;
    ASSERT_LT((route.reference(s + 1.0, true) - astern).cwiseAbs().maxCoeff(), 1.0 + 1e-9) << s;
  }
  const Eigen::Vector3d astern_end = route.reference(route.length(), true);
  EXPECT_NEAR(std::remainder(astern_end(2) - berth(2), 2 * kPi), 0.0, 1e-12);
  EXPECT_LT((route.reference(route.length() - 1e-6, true) - astern_end).norm(), 1e-5);
  // Progress: a route point projects back onto its own arc.
  for (double s = 0.0; s <= route.length(); s += route.length() / 17.0)
    EXPECT_NEAR(route.arc_of(route.point(s), s - 30.0, s + 30.0), s, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Harbours, HarbourRoute, ::testing::Values("pier", "breakwater", "channel", "marina", "basin"),
                         [](const auto& info) { return std::string(info.param); });

TEST(Route, BadInputIsAClearError) {
  const std::vector<LandPolygon> land;
  RouteOptions options;
  options.spacing = 0.0;
  try {
    Route({{0, 0}, {10, 0}}, 0.0, land, 10.0, options);
    FAIL() << "spacing 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("spacing_m"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Route({{0, 0}, {0, 0}}, 0.0, land, 10.0), std::invalid_argument);
  EXPECT_THROW(Route({{0, 0}, {NAN, 0}}, 0.0, land, 10.0), std::invalid_argument);
  EXPECT_THROW(Route({{0, 0}, {10, 0}}, INFINITY, land, 10.0), std::invalid_argument);
}

// A right-angle corner in open water gets the full radius; the arc is tangent to both legs and
// the heading turns by exactly the corner's angle.
TEST(Route, OpenWaterCornerGetsTheFullRadius) {
  RouteOptions options;
  options.corner_radius = 40.0;
  const Route route({{0, 0}, {200, 0}, {200, 200}}, kPi / 2, {}, 10.0, options);
  ASSERT_EQ(route.corner_radii().size(), 1u);
  EXPECT_EQ(route.corner_radii()[0], 40.0);
  EXPECT_NEAR(route.length(), 400.0 - 2 * 40.0 + kPi / 2 * 40.0, 0.05);  // the chords of a 1 m-sampled arc
  EXPECT_NEAR(route.tangent_heading(0.0), 0.0, 1e-12);
  EXPECT_NEAR(route.tangent_heading(route.length()), kPi / 2, 1e-12);
  // The arc's middle lies R (sqrt 2 - 1) inside the corner.
  const Eigen::Vector2d middle = route.point(route.arc_of({200, 0}));
  EXPECT_NEAR((middle - Eigen::Vector2d(200, 0)).norm(), 40.0 * (std::sqrt(2.0) - 1.0), 0.05);
}

// Where the vessel does not fit along the full arc (here: only within 5 m of the legs, as a
// corridor's regions might allow), the radius is halved until it does: the middle of an arc of
// radius R lies R (1 - 1/sqrt 2) from both legs, so 40 and 20 m do not fit and 10 m does. The
// predicate sees each sample with the arc's heading there; where nothing fits, the corner stays sharp.
TEST(Route, ACornerIsRoundedOnlyAsWidelyAsTheVesselFits) {
  RouteOptions options;
  options.corner_radius = 40.0;
  double lowest = INFINITY, highest = -INFINITY;
  auto near_the_legs = [&](const Eigen::Vector3d& pose) {
    lowest = std::min(lowest, pose(2)), highest = std::max(highest, pose(2));
    return std::min(std::abs(pose(1)), std::abs(pose(0) - 200.0)) <= 5.0;
  };
  const Route fitted({{0, 0}, {200, 0}, {200, 200}}, kPi / 2, {}, 10.0, options, near_the_legs);
  ASSERT_EQ(fitted.corner_radii().size(), 1u);
  EXPECT_EQ(fitted.corner_radii()[0], 10.0);
  EXPECT_GE(lowest, -1e-12);
  EXPECT_LE(highest, kPi / 2 + 1e-12);
  EXPECT_GT(highest - lowest, 1.4);  // the arcs' headings, not the legs'
  const Route sharp({{0, 0}, {200, 0}, {200, 200}}, kPi / 2, {}, 10.0, options,
                    [](const Eigen::Vector3d&) { return false; });
  EXPECT_EQ(sharp.corner_radii()[0], 0.0);
  EXPECT_NEAR(sharp.length(), 400.0, 1e-9);
}

}  // namespace
}  // namespace dockmpc
