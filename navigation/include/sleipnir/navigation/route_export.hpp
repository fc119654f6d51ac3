#pragma once
// Exports a person can open in other tools: KML (Google Earth), GeoJSON (QGIS, geojson.io), GPX.

#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sleipnir/navigation/corridor.hpp"

namespace sleipnir::navigation {

/// The corridor's outline as polygons in ENU: the union of every segment's band and discs
/// (Boost.Geometry), outer rings counter-clockwise, holes clockwise.
struct CorridorPolygon {
  std::vector<Eigen::Vector2d> outer;
  std::vector<std::vector<Eigen::Vector2d>> holes;
};
std::vector<CorridorPolygon> corridor_union(const Corridor& corridor, int points_per_semicircle = 8);

/// An extra line to draw with the route (a driven track), ENU metres.
struct TrackLine {
  std::string name;
  std::vector<Eigen::Vector2d> points_enu;
  std::string colour_rgb = "ff0000";  // hex
};

/// The exports written as they are made, for routes too long to hold as text (a million waypoints
/// are hundreds of MB of KML or GeoJSON); `outline` is corridor_union(corridor), so that one union
/// serves both formats.
void write_kml(std::ostream& out, const Corridor& corridor, const std::vector<CorridorPolygon>& outline,
               const std::vector<TrackLine>& tracks = {});
void write_geojson(std::ostream& out, const Corridor& corridor, const std::vector<CorridorPolygon>& outline);
void write_gpx(std::ostream& out, const Corridor& corridor);

/// The same as whole strings, for small routes (trial reports, the live view).
std::string to_kml(const Corridor& corridor, const std::vector<TrackLine>& tracks = {});
std::string to_geojson(const Corridor& corridor);
std::string to_gpx(const Corridor& corridor);

}  // namespace sleipnir::navigation
