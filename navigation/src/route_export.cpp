#include "sleipnir/navigation/route_export.hpp"

// Boost.Geometry's rescale policy trips GCC 12's -Wmaybe-uninitialized when inlined into this file.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sleipnir/core/units.hpp"

namespace sleipnir::navigation {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint>;  // clockwise outer ring, closed
using BMulti = bg::model::multi_polygon<BPolygon>;

namespace {

BMulti unite(const std::vector<BMulti>& parts, std::size_t lo, std::size_t hi) {
  if (hi - lo == 1) return parts[lo];
  const std::size_t mid = (lo + hi) / 2;
  BMulti out;
  bg::union_(unite(parts, lo, mid), unite(parts, mid, hi), out);
  return out;
}

std::vector<Eigen::Vector2d> ring_to_enu(const bg::model::ring<BPoint>& ring, bool reverse) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : ring) out.emplace_back(p.x(), p.y());
  if (reverse) std::reverse(out.begin(), out.end());
  return out;
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string kml_coordinates(const Corridor& c, const std::vector<Eigen::Vector2d>& pts) {
  std::string s;
  for (const auto& p : pts) {
    const auto g = c.to_geodetic(p);
    s += fmt::format("{:.8f},{:.8f},0 ", g.longitude_deg, g.latitude_deg);
  }
  return s;
}

nlohmann::json geojson_ring(const Corridor& c, const std::vector<Eigen::Vector2d>& pts) {
  nlohmann::json ring = nlohmann::json::array();
  for (const auto& p : pts) {
    const auto g = c.to_geodetic(p);
    ring.push_back({g.longitude_deg, g.latitude_deg});
  }
  return ring;
}

}  // namespace

std::vector<CorridorPolygon> corridor_union(const Corridor& corridor, int points_per_semicircle) {
  std::vector<BMulti> parts;
  for (const auto& outline : corridor.segment_outlines(points_per_semicircle)) {
    BPolygon poly;
    for (const auto& p : outline) poly.outer().emplace_back(p.x(), p.y());
    bg::correct(poly);  // orientation and closure as Boost expects
    parts.push_back(BMulti{poly});
  }
  const BMulti all = unite(parts, 0, parts.size());
  std::vector<CorridorPolygon> out;
  for (const auto& poly : all) {
    CorridorPolygon cp;
    cp.outer = ring_to_enu(poly.outer(), true);  // Boost's clockwise -> counter-clockwise
    for (const auto& inner : poly.inners()) cp.holes.push_back(ring_to_enu(inner, true));
    out.push_back(std::move(cp));
  }
  return out;
}

std::string to_kml(const Corridor& corridor, const std::vector<TrackLine>& tracks) {
  std::string k;
  k += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n";
  k += fmt::format("<name>{}</name>\n", xml_escape(corridor.route().source));
  k += "<Style id=\"corridor\"><LineStyle><color>ff00a5ff</color><width>1</width></LineStyle>"
       "<PolyStyle><color>4000a5ff</color></PolyStyle></Style>\n";
  k += "<Style id=\"centerline\"><LineStyle><color>ffffffff</color><width>2</width></LineStyle></Style>\n";
  for (const auto& poly : corridor_union(corridor)) {
    k += "<Placemark><name>corridor</name><styleUrl>#corridor</styleUrl><Polygon><tessellate>1</tessellate>";
    k += "<outerBoundaryIs><LinearRing><coordinates>" + kml_coordinates(corridor, poly.outer) +
         "</coordinates></LinearRing></outerBoundaryIs>";
    for (const auto& h : poly.holes) {
      k += "<innerBoundaryIs><LinearRing><coordinates>" + kml_coordinates(corridor, h) +
           "</coordinates></LinearRing></innerBoundaryIs>";
    }
    k += "</Polygon></Placemark>\n";
  }
  std::vector<Eigen::Vector2d> centre;
  for (std::size_t i = 0; i < corridor.route().waypoints.size(); ++i) centre.push_back(corridor.waypoint_enu(i));
  k += "<Placemark><name>centerline</name><styleUrl>#centerline</styleUrl><LineString><tessellate>1</tessellate><coordinates>" +
       kml_coordinates(corridor, centre) + "</coordinates></LineString></Placemark>\n";
  for (const auto& t : tracks) {
    // KML colours are aabbggrr.
    const std::string rgb = t.colour_rgb.size() == 6 ? t.colour_rgb : "ff0000";
    const std::string abgr = "ff" + rgb.substr(4, 2) + rgb.substr(2, 2) + rgb.substr(0, 2);
    k += fmt::format("<Placemark><name>{}</name><Style><LineStyle><color>{}</color><width>3</width></LineStyle></Style>"
                     "<LineString><tessellate>1</tessellate><coordinates>{}</coordinates></LineString></Placemark>\n",
                     xml_escape(t.name), abgr, kml_coordinates(corridor, t.points_enu));
  }
  k += "<Folder><name>waypoints</name>\n";
  for (const auto& w : corridor.route().waypoints) {
    k += fmt::format("<Placemark><name>{}</name><description>offset {:.2f} m, limit {:.2f} m/s</description>"
                     "<ExtendedData><Data name=\"lateral_boundary_offset_m\"><value>{:.3f}</value></Data>"
                     "<Data name=\"speed_limit_mps\"><value>{:.3f}</value></Data></ExtendedData>"
                     "<Point><coordinates>{:.8f},{:.8f},0</coordinates></Point></Placemark>\n",
                     w.number, w.lateral_boundary_offset_m, w.speed_limit_mps, w.lateral_boundary_offset_m, w.speed_limit_mps,
                     w.longitude_deg, w.latitude_deg);
  }
  k += "</Folder>\n</Document>\n</kml>\n";
  return k;
}

std::string to_geojson(const Corridor& corridor) {
  nlohmann::json features = nlohmann::json::array();
  nlohmann::json polys = nlohmann::json::array();
  for (const auto& poly : corridor_union(corridor)) {
    nlohmann::json rings = nlohmann::json::array({geojson_ring(corridor, poly.outer)});
    for (const auto& h : poly.holes) rings.push_back(geojson_ring(corridor, h));
    polys.push_back(rings);
  }
  features.push_back({{"type", "Feature"},
                      {"properties", {{"name", "corridor"}}},
                      {"geometry", {{"type", "MultiPolygon"}, {"coordinates", polys}}}});
  nlohmann::json line = nlohmann::json::array();
  for (const auto& w : corridor.route().waypoints) line.push_back({w.longitude_deg, w.latitude_deg});
  features.push_back({{"type", "Feature"},
                      {"properties", {{"name", "centerline"}}},
                      {"geometry", {{"type", "LineString"}, {"coordinates", line}}}});
  for (const auto& w : corridor.route().waypoints) {
    features.push_back({{"type", "Feature"},
                        {"properties",
                         {{"name", "waypoint"},
                          {"number", w.number},
                          {"lateral_boundary_offset_m", w.lateral_boundary_offset_m},
                          {"speed_limit_mps", w.speed_limit_mps}}},
                        {"geometry", {{"type", "Point"}, {"coordinates", {w.longitude_deg, w.latitude_deg}}}}});
  }
  return nlohmann::json{{"type", "FeatureCollection"}, {"features", features}}.dump(1) + "\n";
}

std::string to_gpx(const Corridor& corridor) {
  std::string g = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                  "<gpx version=\"1.1\" creator=\"sleipnir\" xmlns=\"http://www.topografix.com/GPX/1/1\" "
                  "xmlns:sleipnir=\"urn:sleipnir:route\">\n";
  for (const auto& w : corridor.route().waypoints) {
    g += fmt::format("<wpt lat=\"{:.8f}\" lon=\"{:.8f}\"><name>{}</name><desc>offset {:.2f} m, limit {:.2f} m/s</desc></wpt>\n",
                     w.latitude_deg, w.longitude_deg, w.number, w.lateral_boundary_offset_m, w.speed_limit_mps);
  }
  g += fmt::format("<rte><name>{}</name>\n", xml_escape(corridor.route().source));
  for (const auto& w : corridor.route().waypoints) {
    // The segment's offset and speed in sleipnir's extensions (route import reads them back).
    g += fmt::format("<rtept lat=\"{:.8f}\" lon=\"{:.8f}\"><name>{}</name><extensions><sleipnir:lateral_boundary_offset_m>{:.3f}"
                     "</sleipnir:lateral_boundary_offset_m><sleipnir:speed_limit_mps>{:.3f}</sleipnir:speed_limit_mps></extensions>"
                     "</rtept>\n",
                     w.latitude_deg, w.longitude_deg, w.number, w.lateral_boundary_offset_m, w.speed_limit_mps);
  }
  g += "</rte>\n</gpx>\n";
  return g;
}

}  // namespace sleipnir::navigation
