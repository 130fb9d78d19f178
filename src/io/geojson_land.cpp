#include <proj.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dockmpc/chart.hpp"
#include "dockmpc/model/field_error.hpp"

namespace dockmpc {

struct LocalProjection::Implementation {
  PJ_CONTEXT* context = nullptr;
  PJ* projection = nullptr;
};

// A pipeline rather than a CRS-to-CRS operation: no look-up in PROJ's database, and the axis
// order (longitude, latitude in, easting, northing out) is the pipeline's own.
LocalProjection::LocalProjection(const GeoOrigin& origin) : implementation_(new Implementation) {
  if (!std::isfinite(origin.latitude_deg) || std::abs(origin.latitude_deg) > 90.0 || !std::isfinite(origin.longitude_deg) ||
      std::abs(origin.longitude_deg) > 180.0) {
    delete implementation_;
    throw ChartError("origin: latitude must be in [-90, 90] and longitude in [-180, 180] degrees, got (" +
                     format_number(origin.latitude_deg) + ", " + format_number(origin.longitude_deg) + ")");
  }
  implementation_->context = proj_context_create();
  std::ostringstream definition;
  definition.precision(17);
  definition << "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad +step +proj=aeqd +lat_0="
             << origin.latitude_deg << " +lon_0=" << origin.longitude_deg << " +x_0=0 +y_0=0 +ellps=WGS84";
  implementation_->projection = proj_create(implementation_->context, definition.str().c_str());
  if (!implementation_->projection) {
    const std::string reason = proj_context_errno_string(implementation_->context, proj_context_errno(implementation_->context));
    proj_context_destroy(implementation_->context);
    delete implementation_;
    throw ChartError("PROJ cannot build the local projection: " + reason);
  }
}

LocalProjection::~LocalProjection() {
  proj_destroy(implementation_->projection);
  proj_context_destroy(implementation_->context);
  delete implementation_;
}

std::pair<double, double> LocalProjection::to_north_east(double longitude_deg, double latitude_deg) const {
  PJ_COORD in = proj_coord(longitude_deg, latitude_deg, 0.0, 0.0);
  const PJ_COORD out = proj_trans(implementation_->projection, PJ_FWD, in);
  if (!std::isfinite(out.xy.x) || !std::isfinite(out.xy.y))
    throw ChartError("PROJ cannot project (" + format_number(longitude_deg) + ", " + format_number(latitude_deg) + ")");
  return {out.xy.y, out.xy.x};
}

namespace {

using nlohmann::json;

constexpr double kMaxDistance = 1e5;  // [m] from the origin: a harbour, not a chart of the ocean

struct Reader {
  const std::string& source;
  const LocalProjection& projection;
  std::vector<LandPolygon> land;

  [[noreturn]] void fail(const std::string& where, const std::string& message) const {
    throw ChartError(source + ": " + where + ": " + message);
  }

  // One linear ring, closed (first == last), at least four positions; the closing one is dropped.
  std::vector<Eigen::Vector2d> ring(const json& positions, const std::string& where) const {
    if (!positions.is_array() || positions.size() < 4)
      fail(where, "a linear ring needs at least 4 positions (RFC 7946 3.1.6), got " +
                      std::to_string(positions.is_array() ? positions.size() : 0));
    std::vector<Eigen::Vector2d> points;
    for (std::size_t i = 0; i < positions.size(); ++i) {
      const json& p = positions[i];
      const std::string at = where + ".coordinates[" + std::to_string(i) + "]";
      if (!p.is_array() || p.size() < 2 || !p[0].is_number() || !p[1].is_number())
        fail(at, "a position is [longitude, latitude], got " + p.dump());
      const double longitude = p[0].get<double>(), latitude = p[1].get<double>();
      if (!std::isfinite(longitude) || std::abs(longitude) > 180.0)
        fail(at, "longitude must be in [-180, 180] degrees, got " + format_number(longitude));
      if (!std::isfinite(latitude) || std::abs(latitude) > 90.0)
        fail(at, "latitude must be in [-90, 90] degrees, got " + format_number(latitude));
      std::pair<double, double> north_east;
      try {
        north_east = projection.to_north_east(longitude, latitude);
      } catch (const ChartError& e) {
        fail(at, e.what());
      }
      const Eigen::Vector2d point(north_east.first, north_east.second);
      if (point.norm() > kMaxDistance)
        fail(at, "(" + format_number(longitude) + ", " + format_number(latitude) + ") lies " + format_number(point.norm()) +
                     " m from the origin, more than " + format_number(kMaxDistance) + " m");
      points.push_back(point);
    }
    if (positions.front() != positions.back())
      fail(where, "a linear ring must end where it starts (RFC 7946 3.1.6), got " + positions.front().dump() + " and " +
                      positions.back().dump());
    points.pop_back();
    return points;
  }

  void polygon(const json& rings, const std::string& where, const std::string& name) {
    if (!rings.is_array() || rings.empty()) fail(where, "a Polygon's coordinates are a list of linear rings, got " + rings.dump());
    land.push_back({name, ring(rings[0], where)});  // the exterior ring; holes are water inside land
  }

  void geometry(const json& g, const std::string& where, const std::string& name) {
    if (g.is_null()) return;
    if (!g.is_object() || !g.contains("type") || !g["type"].is_string()) fail(where, "a geometry needs a \"type\"");
    const std::string type = g["type"].get<std::string>();
    if (type == "GeometryCollection") {
      if (!g.contains("geometries") || !g["geometries"].is_array()) fail(where, "a GeometryCollection needs \"geometries\"");
      for (std::size_t i = 0; i < g["geometries"].size(); ++i)
        geometry(g["geometries"][i], where + ".geometries[" + std::to_string(i) + "]", name);
      return;
    }
    if (type != "Polygon" && type != "MultiPolygon") return;  // points and lines are not land
    if (!g.contains("coordinates")) fail(where, "a " + type + " needs \"coordinates\"");
    const json& c = g["coordinates"];
    if (type == "Polygon") return polygon(c, where, name);
    if (!c.is_array()) fail(where, "a MultiPolygon's coordinates are a list of polygons, got " + c.dump());
    for (std::size_t i = 0; i < c.size(); ++i)
      polygon(c[i], where + ".coordinates[" + std::to_string(i) + "]", c.size() > 1 ? name + " " + std::to_string(i + 1) : name);
  }

  void feature(const json& f, std::size_t index) {
    const std::string where = "features[" + std::to_string(index) + "]";
    if (!f.is_object() || f.value("type", "") != "Feature") fail(where, "must be a Feature");
    std::string name = "feature " + std::to_string(index);
    if (f.contains("properties") && f["properties"].is_object() && f["properties"].contains("name") &&
        f["properties"]["name"].is_string())
      name = f["properties"]["name"].get<std::string>();
    const std::string named = where + " (" + name + ").geometry";
    if (!f.contains("geometry")) fail(where, "a Feature needs a \"geometry\" (null for none)");
    geometry(f["geometry"], named, name);
  }
};

}  // namespace

std::vector<LandPolygon> parse_geojson_land(const std::string& text, const std::string& source, const GeoOrigin& origin) {
  json document;
  try {
    document = json::parse(text);
  } catch (const json::parse_error& e) {
    throw ChartError(source + ": not valid JSON: " + e.what());
  }
  const LocalProjection projection(origin);
  Reader reader{source, projection, {}};
  const std::string type = document.is_object() ? document.value("type", "") : "";
  if (type == "FeatureCollection") {
    if (!document.contains("features") || !document["features"].is_array())
      throw ChartError(source + ": a FeatureCollection needs \"features\"");
    for (std::size_t i = 0; i < document["features"].size(); ++i) reader.feature(document["features"][i], i);
  } else if (type == "Feature") {
    reader.feature(document, 0);
  } else if (!type.empty()) {
    reader.geometry(document, "geometry", "land");
  } else {
    throw ChartError(source + ": not GeoJSON: the document needs a \"type\" (FeatureCollection, Feature or a geometry)");
  }
  if (reader.land.empty()) throw ChartError(source + ": no land: no Polygon or MultiPolygon geometry in it");
  return reader.land;
}

std::vector<LandPolygon> read_geojson_land(const std::string& path, const GeoOrigin& origin) {
  // A device or a pipe (say /dev/zero) would never end; a chart of a harbour is a few MB.
  constexpr std::uintmax_t kMaxBytes = 256u << 20;
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) throw ChartError(path + ": not a regular file");
  if (std::filesystem::file_size(path, error) > kMaxBytes) throw ChartError(path + ": larger than 256 MB");
  std::ifstream file(path);
  if (!file) throw ChartError(path + ": cannot be opened");
  std::stringstream text;
  text << file.rdbuf();
  return parse_geojson_land(text.str(), path, origin);
}

}  // namespace dockmpc
