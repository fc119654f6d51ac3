#pragma once
// Routes from the tools people plan in, as an RDDF route (`sleipnir route import FILE --to
// route.rddf`), and the mission file of Mission Planner and QGroundControl out (`route export --qgc`):
//
//   GPX      a track (<trk><trkseg><trkpt>) or a route (<rte><rtept>), else the waypoints (<wpt>);
//            a point's speed from GPX 1.0's <speed> (m/s) or sleipnir's extensions
//            (<sleipnir:lateral_boundary_offset_m>, <sleipnir:speed_limit_mps>, as `route export --gpx` writes)
//   KML      sleipnir's waypoint placemarks (ExtendedData lateral_boundary_offset_m, speed_limit_mps),
//            else the first LineString (Google Earth's path), else the Point placemarks in order
//   GeoJSON  Point features with lateral_boundary_offset_m / speed_limit_mps (sleipnir's export),
//            else the first LineString (feature properties offset_m / speed_mps apply to it), else
//            the Point features in order
//   QGC WPL  "QGC WPL 110": NAV_WAYPOINT (16) and SPLINE_WAYPOINT (82) items in order, line 0 (the
//            home position) the first waypoint; DO_CHANGE_SPEED (178, param 2 in m/s) sets the speed of
//            the segments after it; an item's param 2 (acceptance radius) is not an offset
//
// What a file does not say (offsets, speeds) comes from the options. Bad files are refused with
// the file, the line and the reason (core::InputError): a GPX with no points, a KML with only a
// polygon (an area, not a route), a mission item that cannot be driven (RTL, a local frame, 0,0).
// A mission item that is not a navigation command is skipped, with file:line in `notes`.
// GeoJSON positions are JSON paths (features[2].geometry), its syntax errors line:column.

#include <string>
#include <vector>

#include "sleipnir/navigation/rddf.hpp"

namespace sleipnir::navigation {

enum class RouteFormat { kGpx, kKml, kGeoJson, kQgcWpl };
const char* to_string(RouteFormat f);

struct RouteImportOptions {
  double offset_m = 3.0;     // lateral boundary offset where the file gives none (m)
  double speed_mps = 4.47;   // speed limit where the file gives none (m/s; 10 mph)
  double min_spacing_m = 0.5;  // consecutive points closer than this are merged (a GPS track's jitter)
};

struct ImportedRoute {
  Route route;
  RouteFormat format = RouteFormat::kGpx;
  bool offsets_from_file = false, speeds_from_file = false;
  std::vector<std::string> notes;  // "file:line: what was skipped or assumed"
};

/// The format of `text`: by its content (an XML root <gpx> or <kml>, JSON, the QGC WPL header),
/// else refused naming `source`.
RouteFormat detect_route_format(const std::string& text, const std::string& source);

ImportedRoute import_route(const std::string& text, const std::string& source, const RouteImportOptions& options = {});
/// Reads and imports a file.
ImportedRoute import_route_file(const std::string& path, const RouteImportOptions& options = {});

/// A QGroundControl / Mission Planner mission: the first waypoint as home (line 0), a
/// DO_CHANGE_SPEED wherever the speed limit changes, a NAV_WAYPOINT for each waypoint.
std::string to_qgc_wpl(const Route& route);

}  // namespace sleipnir::navigation
