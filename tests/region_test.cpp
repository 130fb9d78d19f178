#include "dockmpc/region.hpp"

#include <gtest/gtest.h>

namespace dockmpc {
namespace {

std::vector<Eigen::Vector2d> reference_region() {
  return {{-50, -250}, {400, -250}, {450, 50}, {300, 150}, {-50, 150}};
}

TEST(ConvexRegion, HalfPlanesOfTheReferenceRegion) {
  const ConvexRegion region = ConvexRegion::from_vertices(reference_region());
  ASSERT_EQ(region.face_count(), 5);
  for (int f = 0; f < 5; ++f) EXPECT_NEAR(region.normals().row(f).norm(), 1.0, 1e-15);
  EXPECT_LT(region.margin({0, 0}), 0.0);
  EXPECT_NEAR(region.margin({0, 0}), -50.0, 1e-12);       // nearest face x = -50
  EXPECT_NEAR(region.margin({100, -260}), 10.0, 1e-12);   // 10 m beyond y = -250
  EXPECT_NEAR(region.margin({-50, 0}), 0.0, 1e-12);
  for (const Eigen::Vector2d& v : reference_region()) EXPECT_NEAR(region.margin(v), 0.0, 1e-12);
}

TEST(ConvexRegion, EitherOrientationGivesTheSameRegion) {
  std::vector<Eigen::Vector2d> clockwise = reference_region();
  std::reverse(clockwise.begin(), clockwise.end());
  const ConvexRegion a = ConvexRegion::from_vertices(reference_region());
  const ConvexRegion b = ConvexRegion::from_vertices(clockwise);
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(430, 60), Eigen::Vector2d(200, -300)})
    EXPECT_NEAR(a.margin(p), b.margin(p), 1e-12);
}

void expect_rejected(const std::vector<Eigen::Vector2d>& vertices, const std::string& fragment) {
  try {
    ConvexRegion::from_vertices(vertices, "region");
    ADD_FAILURE() << "accepted a region that should fail with '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("region"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(ConvexRegion, RejectsBadPolygonsWithAClearMessage) {
  expect_rejected({{0, 0}, {1, 0}}, "at least 3 vertices, got 2");
  expect_rejected({{0, 0}, {1, 0}, {2, 0}}, "collinear");
  expect_rejected({{0, 0}, {1, 0}, {1, 0}, {0, 1}}, "repeated vertex");
  expect_rejected({{0, 0}, {4, 0}, {1, 1}, {0, 4}}, "not convex at vertex (1, 1)");
  expect_rejected({{0, 0}, {NAN, 0}, {0, 1}}, "must be finite");
  // A pentagram turns the same way at every vertex but winds twice.
  expect_rejected({{0, 10}, {6, -8}, {-9.5, 3}, {9.5, 3}, {-6, -8}}, "edges cross");
}

}  // namespace
}  // namespace dockmpc
