// Harbours from charts (include/dockmpc/chart.hpp): the local projection against geodesic figures
// computed here without PROJ (Vincenty's inverse formula on WGS84), the GeoJSON reader against
// known coordinates, malformed files named by file, feature and coordinate, and a scenario that
// names a chart for its land.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "dockmpc/chart.hpp"
#include "dockmpc/scenario.hpp"

namespace dockmpc {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
const GeoOrigin kTrondheim{63.4390, 10.3990};  // near the Hurtigruten terminal at Brattora

struct Geodesic {
  double distance;  // [m]
  double azimuth;   // [rad] from north towards east, at the first point
};

// Vincenty (1975), inverse problem on the WGS84 ellipsoid; converges to 1e-12 rad here.
Geodesic vincenty(double lat1_deg, double lon1_deg, double lat2_deg, double lon2_deg) {
  const double a = 6378137.0, f = 1.0 / 298.257223563, b = (1.0 - f) * a;
  const double L = (lon2_deg - lon1_deg) * kDegree;
  const double U1 = std::atan((1.0 - f) * std::tan(lat1_deg * kDegree));
  const double U2 = std::atan((1.0 - f) * std::tan(lat2_deg * kDegree));
  const double sinU1 = std::sin(U1), cosU1 = std::cos(U1), sinU2 = std::sin(U2), cosU2 = std::cos(U2);
  double lambda = L, sin_sigma = 0, cos_sigma = 0, sigma = 0, cos2_alpha = 0, cos_2sigma_m = 0;
  for (int i = 0; i < 200; ++i) {
    const double sin_lambda = std::sin(lambda), cos_lambda = std::cos(lambda);
    sin_sigma = std::hypot(cosU2 * sin_lambda, cosU1 * sinU2 - sinU1 * cosU2 * cos_lambda);
    cos_sigma = sinU1 * sinU2 + cosU1 * cosU2 * cos_lambda;
    sigma = std::atan2(sin_sigma, cos_sigma);
    const double sin_alpha = cosU1 * cosU2 * sin_lambda / sin_sigma;
    cos2_alpha = 1.0 - sin_alpha * sin_alpha;
    cos_2sigma_m = cos_sigma - 2.0 * sinU1 * sinU2 / cos2_alpha;
    const double C = f / 16.0 * cos2_alpha * (4.0 + f * (4.0 - 3.0 * cos2_alpha));
    const double next = L + (1.0 - C) * f * sin_alpha *
                                (sigma + C * sin_sigma * (cos_2sigma_m + C * cos_sigma * (-1.0 + 2.0 * cos_2sigma_m * cos_2sigma_m)));
    const bool done = std::abs(next - lambda) < 1e-13;
    lambda = next;
    if (done) break;
  }
  const double u2 = cos2_alpha * (a * a - b * b) / (b * b);
  const double A = 1.0 + u2 / 16384.0 * (4096.0 + u2 * (-768.0 + u2 * (320.0 - 175.0 * u2)));
  const double B = u2 / 1024.0 * (256.0 + u2 * (-128.0 + u2 * (74.0 - 47.0 * u2)));
  const double delta_sigma =
      B * sin_sigma *
      (cos_2sigma_m + B / 4.0 * (cos_sigma * (-1.0 + 2.0 * cos_2sigma_m * cos_2sigma_m) -
                                 B / 6.0 * cos_2sigma_m * (-3.0 + 4.0 * sin_sigma * sin_sigma) *
                                     (-3.0 + 4.0 * cos_2sigma_m * cos_2sigma_m)));
  const double sin_lambda = std::sin(lambda), cos_lambda = std::cos(lambda);
  return {b * A * (sigma - delta_sigma), std::atan2(cosU2 * sin_lambda, cosU1 * sinU2 - sinU1 * cosU2 * cos_lambda)};
}

// Points about 1 km from the origin in eight directions (and one 5 km off): the projected
// distance and bearing from the origin are the geodesic's to 1 cm (the azimuthal equidistant
// projection keeps both exactly; measured: below 1e-6 m).
TEST(LocalProjection, DistanceAndBearingFromTheOriginAreTheGeodesics) {
  const LocalProjection projection(kTrondheim);
  const auto origin = projection.to_north_east(kTrondheim.longitude_deg, kTrondheim.latitude_deg);
  EXPECT_NEAR(origin.first, 0.0, 1e-9);
  EXPECT_NEAR(origin.second, 0.0, 1e-9);
  // 0.009 deg of latitude is about 1 km; 0.02 deg of longitude at 63.4 N about 1 km.
  const double offsets[][2] = {{0.009, 0.0},   {0.0064, 0.0143}, {0.0, 0.02},    {-0.0064, 0.0143},
                               {-0.009, 0.0},  {-0.0064, -0.0143}, {0.0, -0.02}, {0.0064, -0.0143}, {0.03, 0.07}};
  for (const auto& d : offsets) {
    const double lat = kTrondheim.latitude_deg + d[0], lon = kTrondheim.longitude_deg + d[1];
    const Geodesic g = vincenty(kTrondheim.latitude_deg, kTrondheim.longitude_deg, lat, lon);
    const auto [north, east] = projection.to_north_east(lon, lat);
    EXPECT_NEAR(std::hypot(north, east), g.distance, 0.01) << lat << ", " << lon;
    // 1 cm across at the point's distance.
    EXPECT_NEAR(std::remainder(std::atan2(east, north) - g.azimuth, 2 * std::numbers::pi), 0.0, 0.01 / g.distance)
        << lat << ", " << lon;
  }
}

TEST(LocalProjection, BadOriginIsRefused) {
  EXPECT_THROW(LocalProjection(GeoOrigin{91.0, 0.0}), ChartError);
  EXPECT_THROW(LocalProjection(GeoOrigin{0.0, NAN}), ChartError);
}

// A chart as OpenStreetMap or ogr2ogr writes one: a named Polygon with a hole, an unnamed
// MultiPolygon of two, a LineString and a null geometry (skipped).
const char* kChart = R"({
  "type": "FeatureCollection",
  "features": [
    {"type": "Feature", "properties": {"name": "Pir II"},
     "geometry": {"type": "Polygon", "coordinates": [
       [[10.4000, 63.4400], [10.4020, 63.4400], [10.4020, 63.4410], [10.4000, 63.4410], [10.4000, 63.4400]],
       [[10.4005, 63.4402], [10.4010, 63.4402], [10.4010, 63.4404], [10.4005, 63.4402]]]}},
    {"type": "Feature", "properties": {},
     "geometry": {"type": "MultiPolygon", "coordinates": [
       [[[10.39, 63.43], [10.391, 63.43], [10.391, 63.431], [10.39, 63.43]]],
       [[[10.38, 63.43], [10.381, 63.43], [10.381, 63.431], [10.38, 63.43]]]]}},
    {"type": "Feature", "properties": {"name": "a buoy line"},
     "geometry": {"type": "LineString", "coordinates": [[10.40, 63.44], [10.41, 63.44]]}},
    {"type": "Feature", "properties": null, "geometry": null}
  ]})";

TEST(GeoJson, PolygonsAndMultiPolygonsBecomeLandInTheLocalFrame) {
  const std::vector<LandPolygon> land = parse_geojson_land(kChart, "chart.geojson", kTrondheim);
  ASSERT_EQ(land.size(), 3u);
  EXPECT_EQ(land[0].name, "Pir II");
  EXPECT_EQ(land[1].name, "feature 1 1");
  EXPECT_EQ(land[2].name, "feature 1 2");
  ASSERT_EQ(land[0].vertices.size(), 4u) << "the closing position is dropped, the hole too";
  ASSERT_EQ(land[1].vertices.size(), 3u);
  const LocalProjection projection(kTrondheim);
  const auto [north, east] = projection.to_north_east(10.4020, 63.4410);
  EXPECT_EQ(land[0].vertices[2], Eigen::Vector2d(north, east));
  // North of the origin by 0.001 deg of latitude (about 111.6 m), east by 0.001 deg of
  // longitude (about 49.9 m at 63.44 N): the frame is north-east.
  const Geodesic g = vincenty(kTrondheim.latitude_deg, kTrondheim.longitude_deg, 63.4400, 10.4000);
  EXPECT_NEAR(land[0].vertices[0].norm(), g.distance, 0.01);
  EXPECT_GT(land[0].vertices[0].x(), 100.0);
  EXPECT_GT(land[0].vertices[0].y(), 0.0);
}

std::string error_of(const std::string& text) {
  try {
    parse_geojson_land(text, "bad.geojson", kTrondheim);
  } catch (const ChartError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const std::string& text, std::initializer_list<const char*> parts) {
  const std::string message = error_of(text);
  ASSERT_FALSE(message.empty()) << "accepted: " << text;
  for (const char* part : parts) EXPECT_NE(message.find(part), std::string::npos) << message << " lacks " << part;
}

TEST(GeoJson, MalformedFilesNameTheFileTheFeatureAndTheCoordinate) {
  const std::string head = R"({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"name": "quay"}, "geometry": )";
  const std::string tail = "}]}";
  expect_error(head + R"({"type": "Polygon", "coordinates": [[[10.40, 63.44], [10.41, 63.44], [10.41, 95.0], [10.40, 63.44]]]})" + tail,
               {"bad.geojson", "features[0] (quay)", "coordinates[2]", "latitude", "95"});
  expect_error(head + R"({"type": "Polygon", "coordinates": [[[10.40, 63.44], [190.0, 63.44], [10.41, 63.45], [10.40, 63.44]]]})" + tail,
               {"bad.geojson", "features[0] (quay)", "coordinates[1]", "longitude", "190"});
  expect_error(head + R"({"type": "Polygon", "coordinates": [[[10.40, 63.44], [10.41, 63.44], [10.41, 63.45], [10.42, 63.44]]]})" + tail,
               {"bad.geojson", "features[0] (quay)", "must end where it starts"});
  expect_error(head + R"({"type": "Polygon", "coordinates": [[[10.40, 63.44], [10.41, 63.44], [10.40, 63.44]]]})" + tail,
               {"bad.geojson", "features[0] (quay)", "at least 4 positions", "got 3"});
  expect_error(head + R"({"type": "Polygon", "coordinates": [[[10.40, 63.44], ["x", 63.44], [10.41, 63.45], [10.40, 63.44]]]})" + tail,
               {"bad.geojson", "coordinates[1]", "[longitude, latitude]"});
  expect_error(head + R"({"type": "Polygon", "coordinates": [[[10.40, 63.44], [13.0, 63.44], [13.0, 63.45], [10.40, 63.44]]]})" + tail,
               {"bad.geojson", "coordinates[1]", "from the origin"});
  expect_error(R"({"type": "FeatureCollection", "features": []})", {"bad.geojson", "no land"});
  expect_error("{not json", {"bad.geojson", "not valid JSON"});
  expect_error(R"({"features": []})", {"bad.geojson", "not GeoJSON"});
}

// A scenario names the chart, relative to its own folder, and the origin it is projected about.
TEST(GeoJson, AScenarioTakesItsLandFromAChart) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path() / "dockmpc_chart_test";
  std::filesystem::create_directories(folder);
  std::ofstream(folder / "harbour.geojson") << kChart;
  std::ifstream base(DOCKMPC_SOURCE_DIR "/data/trondheim.json");
  std::string text((std::istreambuf_iterator<char>(base)), std::istreambuf_iterator<char>());
  const std::string key = "\"land\":";
  const std::size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  text.insert(at, R"("land_file": {"path": "harbour.geojson", "origin": {"latitude_deg": 63.439, "longitude_deg": 10.399}}, )");
  std::ofstream(folder / "scenario.json") << text;
  const Scenario s = load_scenario((folder / "scenario.json").string());
  const Scenario plain = load_scenario(DOCKMPC_SOURCE_DIR "/data/trondheim.json");
  ASSERT_EQ(s.problem.land.size(), plain.problem.land.size() + 3);
  EXPECT_EQ(s.problem.land.back().name, "feature 1 2");
  // A missing chart is named.
  std::string missing = text;
  missing.replace(missing.find("harbour.geojson"), 15, "nowhere.geojson");
  std::ofstream(folder / "missing.json") << missing;
  try {
    load_scenario((folder / "missing.json").string());
    FAIL() << "a missing chart accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("land_file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nowhere.geojson"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_geojson_land("/dev/zero", kTrondheim), ChartError);
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace dockmpc
