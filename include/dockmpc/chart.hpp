// Harbours from charts: land read from GeoJSON (RFC 7946) and projected to a scenario's local
// north-east frame.
//
// read_geojson_land() takes a FeatureCollection (or one Feature, or a bare geometry) whose
// Polygon and MultiPolygon geometries are land, in WGS84 longitude and latitude (degrees), as
// OpenStreetMap exports and GDAL's ogr2ogr (from an S-57 ENC, say) write them. Each polygon's
// exterior ring becomes one LandPolygon (holes, water inside land, are dropped: a vessel never
// reaches them); other geometries (points, lines) and null geometries are skipped. The names are
// the features' "name" property where there is one, else "feature i". Coordinates are projected
// with PROJ by the azimuthal equidistant projection about `origin` on the WGS84 ellipsoid: the
// distance and bearing of every point from the origin are the geodesic ones, and x is north, y
// east (PROBLEM.md's NED), in metres.
//
// Throws ChartError naming the file, the feature and the coordinate (its index and value) for a
// file that is not GeoJSON, a ring of fewer than four positions or not closed, a longitude outside
// [-180, 180] or a latitude outside [-90, 90], a point more than 100 km from the origin, or a
// file with no land at all. Nothing is returned half-read.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "dockmpc/land.hpp"

namespace dockmpc {

struct GeoOrigin {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
};

class ChartError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `source` names the text in errors (its file's path).
std::vector<LandPolygon> parse_geojson_land(const std::string& text, const std::string& source, const GeoOrigin& origin);
std::vector<LandPolygon> read_geojson_land(const std::string& path, const GeoOrigin& origin);

// The projection alone: [longitude, latitude] in degrees to [north, east] in metres about `origin`.
class LocalProjection {
 public:
  explicit LocalProjection(const GeoOrigin& origin);
  ~LocalProjection();
  LocalProjection(const LocalProjection&) = delete;
  LocalProjection& operator=(const LocalProjection&) = delete;
  // [north, east] [m]; throws ChartError when PROJ cannot project the point.
  std::pair<double, double> to_north_east(double longitude_deg, double latitude_deg) const;

 private:
  struct Implementation;
  Implementation* implementation_;
};

}  // namespace dockmpc
