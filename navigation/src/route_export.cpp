#include "sleipnir/navigation/route_export.hpp"

// Boost.Geometry's rescale policy trips GCC 12's -Wmaybe-uninitialized when inlined into this file.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <fmt/format.h>

#include <functional>
#include <ostream>
#include <sstream>

#include "sleipnir/core/units.hpp"

namespace sleipnir::navigation {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint>;  // clockwise outer ring, closed
using BMulti = bg::model::multi_polygon<BPolygon>;

namespace {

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

// "lon,lat,0 " for each point, straight into the stream.
void kml_coordinates(std::ostream& out, const Corridor& c, const std::vector<Eigen::Vector2d>& pts) {
  for (const auto& p : pts) {
    const auto g = c.to_geodetic(p);
    out << fmt::format("{:.8f},{:.8f},0 ", g.longitude_deg, g.latitude_deg);
  }
}

// A GeoJSON position ring "[[lon,lat],...]"; fmt's "{}" is the shortest text that reads back the same double.
void geojson_ring(std::ostream& out, const Corridor& c, const std::vector<Eigen::Vector2d>& pts) {
  out << '[';
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto g = c.to_geodetic(pts[i]);
    out << fmt::format("{}[{},{}]", i ? "," : "", g.longitude_deg, g.latitude_deg);
  }
  out << ']';
}

}  // namespace

std::vector<CorridorPolygon> corridor_union(const Corridor& corridor, int points_per_semicircle) {
  if (corridor.segment_count() == 0) return {};
  // Each leaf is built from its segment's outline when the recursion reaches it, so that no more
  // than one branch of part-unions is held at a time (a million-waypoint route's outlines alone
  // would be hundreds of MB).
  const auto leaf = [&](std::size_t i) {
    BPolygon poly;
    for (const auto& p : corridor.segment_outline(i, points_per_semicircle)) poly.outer().emplace_back(p.x(), p.y());
    bg::correct(poly);  // orientation and closure as Boost expects
    return BMulti{poly};
  };
  const std::function<BMulti(std::size_t, std::size_t)> unite = [&](std::size_t lo, std::size_t hi) {
    if (hi - lo == 1) return leaf(lo);
    const std::size_t mid = (lo + hi) / 2;
    BMulti out;
    bg::union_(unite(lo, mid), unite(mid, hi), out);
    return out;
  };
  const BMulti all = unite(0, corridor.segment_count());
  std::vector<CorridorPolygon> out;
  for (const auto& poly : all) {
    CorridorPolygon cp;
    cp.outer = ring_to_enu(poly.outer(), true);  // Boost's clockwise -> counter-clockwise
    for (const auto& inner : poly.inners()) cp.holes.push_back(ring_to_enu(inner, true));
    out.push_back(std::move(cp));
  }
  return out;
}

void write_kml(std::ostream& out, const Corridor& corridor, const std::vector<CorridorPolygon>& outline,
               const std::vector<TrackLine>& tracks) {
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n";
  out << fmt::format("<name>{}</name>\n", xml_escape(corridor.route().source));
  out << "<Style id=\"corridor\"><LineStyle><color>ff00a5ff</color><width>1</width></LineStyle>"
         "<PolyStyle><color>4000a5ff</color></PolyStyle></Style>\n";
  out << "<Style id=\"centerline\"><LineStyle><color>ffffffff</color><width>2</width></LineStyle></Style>\n";
  for (const auto& poly : outline) {
    out << "<Placemark><name>corridor</name><styleUrl>#corridor</styleUrl><Polygon><tessellate>1</tessellate>";
    out << "<outerBoundaryIs><LinearRing><coordinates>";
    kml_coordinates(out, corridor, poly.outer);
    out << "</coordinates></LinearRing></outerBoundaryIs>";
    for (const auto& h : poly.holes) {
      out << "<innerBoundaryIs><LinearRing><coordinates>";
      kml_coordinates(out, corridor, h);
      out << "</coordinates></LinearRing></innerBoundaryIs>";
    }
    out << "</Polygon></Placemark>\n";
  }
  out << "<Placemark><name>centerline</name><styleUrl>#centerline</styleUrl><LineString><tessellate>1</tessellate>"
         "<coordinates>";
  for (const auto& w : corridor.route().waypoints) out << fmt::format("{:.8f},{:.8f},0 ", w.longitude_deg, w.latitude_deg);
  out << "</coordinates></LineString></Placemark>\n";
  for (const auto& t : tracks) {
    // KML colours are aabbggrr.
    const std::string rgb = t.colour_rgb.size() == 6 ? t.colour_rgb : "ff0000";
    const std::string abgr = "ff" + rgb.substr(4, 2) + rgb.substr(2, 2) + rgb.substr(0, 2);
    out << fmt::format("<Placemark><name>{}</name><Style><LineStyle><color>{}</color><width>3</width></LineStyle></Style>"
                       "<LineString><tessellate>1</tessellate><coordinates>",
                       xml_escape(t.name), abgr);
    kml_coordinates(out, corridor, t.points_enu);
    out << "</coordinates></LineString></Placemark>\n";
  }
  out << "<Folder><name>waypoints</name>\n";
  for (const auto& w : corridor.route().waypoints) {
    out << fmt::format("<Placemark><name>{}</name><description>offset {:.2f} m, limit {:.2f} m/s</description>"
                       "<ExtendedData><Data name=\"lateral_boundary_offset_m\"><value>{:.3f}</value></Data>"
                       "<Data name=\"speed_limit_mps\"><value>{:.3f}</value></Data></ExtendedData>"
                       "<Point><coordinates>{:.8f},{:.8f},0</coordinates></Point></Placemark>\n",
                       w.number, w.lateral_boundary_offset_m, w.speed_limit_mps, w.lateral_boundary_offset_m,
                       w.speed_limit_mps, w.longitude_deg, w.latitude_deg);
  }
  out << "</Folder>\n</Document>\n</kml>\n";
}

void write_geojson(std::ostream& out, const Corridor& corridor, const std::vector<CorridorPolygon>& outline) {
  // One feature a line, written as it goes (a million waypoints are a million features).
  out << "{\"type\":\"FeatureCollection\",\"features\":[\n";
  out << "{\"type\":\"Feature\",\"properties\":{\"name\":\"corridor\"},"
         "\"geometry\":{\"type\":\"MultiPolygon\",\"coordinates\":[";
  for (std::size_t p = 0; p < outline.size(); ++p) {
    out << (p ? ",[" : "[");
    geojson_ring(out, corridor, outline[p].outer);
    for (const auto& h : outline[p].holes) {
      out << ',';
      geojson_ring(out, corridor, h);
    }
    out << ']';
  }
  out << "]}},\n";
  out << "{\"type\":\"Feature\",\"properties\":{\"name\":\"centerline\"},"
         "\"geometry\":{\"type\":\"LineString\",\"coordinates\":[";
  const auto& wps = corridor.route().waypoints;
  for (std::size_t i = 0; i < wps.size(); ++i) {
    out << fmt::format("{}[{},{}]", i ? "," : "", wps[i].longitude_deg, wps[i].latitude_deg);
  }
  out << "]}}";
  for (const auto& w : wps) {
    out << fmt::format(",\n{{\"type\":\"Feature\",\"properties\":{{\"name\":\"waypoint\",\"number\":{},"
                       "\"lateral_boundary_offset_m\":{},\"speed_limit_mps\":{}}},"
                       "\"geometry\":{{\"type\":\"Point\",\"coordinates\":[{},{}]}}}}",
                       w.number, w.lateral_boundary_offset_m, w.speed_limit_mps, w.longitude_deg, w.latitude_deg);
  }
  out << "\n]}\n";
}

void write_gpx(std::ostream& out, const Corridor& corridor) {
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<gpx version=\"1.1\" creator=\"sleipnir\" xmlns=\"http://www.topografix.com/GPX/1/1\" "
         "xmlns:sleipnir=\"urn:sleipnir:route\">\n";
  for (const auto& w : corridor.route().waypoints) {
    out << fmt::format("<wpt lat=\"{:.8f}\" lon=\"{:.8f}\"><name>{}</name><desc>offset {:.2f} m, limit {:.2f} m/s</desc></wpt>\n",
                       w.latitude_deg, w.longitude_deg, w.number, w.lateral_boundary_offset_m, w.speed_limit_mps);
  }
  out << fmt::format("<rte><name>{}</name>\n", xml_escape(corridor.route().source));
  for (const auto& w : corridor.route().waypoints) {
    // The segment's offset and speed in sleipnir's extensions (route import reads them back).
    out << fmt::format("<rtept lat=\"{:.8f}\" lon=\"{:.8f}\"><name>{}</name><extensions><sleipnir:lateral_boundary_offset_m>{:.3f}"
                       "</sleipnir:lateral_boundary_offset_m><sleipnir:speed_limit_mps>{:.3f}</sleipnir:speed_limit_mps></extensions>"
                       "</rtept>\n",
                       w.latitude_deg, w.longitude_deg, w.number, w.lateral_boundary_offset_m, w.speed_limit_mps);
  }
  out << "</rte>\n</gpx>\n";
}

std::string to_kml(const Corridor& corridor, const std::vector<TrackLine>& tracks) {
  std::ostringstream out;
  write_kml(out, corridor, corridor_union(corridor), tracks);
  return std::move(out).str();
}

std::string to_geojson(const Corridor& corridor) {
  std::ostringstream out;
  write_geojson(out, corridor, corridor_union(corridor));
  return std::move(out).str();
}

std::string to_gpx(const Corridor& corridor) {
  std::ostringstream out;
  write_gpx(out, corridor);
  return std::move(out).str();
}

}  // namespace sleipnir::navigation
