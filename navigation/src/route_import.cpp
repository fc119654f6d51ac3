#include "sleipnir/navigation/route_import.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <tinyxml2.h>

#include "sleipnir/core/error.hpp"

namespace sleipnir::navigation {

namespace {

// A point as a file gives it, with what it says about the segment that starts there.
struct Point {
  double lat = 0.0, lon = 0.0;
  std::optional<double> offset_m, speed_mps;
  std::string where;  // "line N" or a JSON path, for messages
};

std::string local_name(const char* name) {
  const std::string n = name ? name : "";
  const auto colon = n.find(':');
  return colon == std::string::npos ? n : n.substr(colon + 1);
}

std::optional<double> number(const std::string& text) {
  const char* s = text.c_str();
  while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') ++s;
  if (!*s) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  while (end && (*end == ' ' || *end == '\t' || *end == '\n' || *end == '\r')) ++end;
  if (end == s || (end && *end) || !std::isfinite(v)) return std::nullopt;
  return v;
}

double distance_m(const Point& a, const Point& b) {
  constexpr double kMetresPerDegree = 111'320.0;
  const double dn = (b.lat - a.lat) * kMetresPerDegree;
  const double de = (b.lon - a.lon) * kMetresPerDegree * std::cos(0.5 * (a.lat + b.lat) * M_PI / 180.0);
  return std::hypot(dn, de);
}

// The route: points checked, jitter merged, numbered, offsets and speeds filled in.
ImportedRoute build(std::vector<Point> points, RouteFormat format, const std::string& source, const RouteImportOptions& o,
                    std::vector<std::string> notes, const std::string& what, const std::string& where = "") {
  ImportedRoute r;
  r.format = format;
  r.route.source = source;
  r.notes = std::move(notes);
  for (const auto& p : points) {
    if (p.lat < -90.0 || p.lat > 90.0) throw core::InputError(source, p.where, fmt::format("latitude {} out of range [-90, 90]", p.lat));
    if (p.lon < -180.0 || p.lon > 180.0) throw core::InputError(source, p.where, fmt::format("longitude {} out of range [-180, 180]", p.lon));
    if (p.offset_m && (*p.offset_m <= 0.0 || *p.offset_m > 1000.0)) {
      throw core::InputError(source, p.where, fmt::format("offset {} m is outside (0, 1000]", *p.offset_m));
    }
    if (p.speed_mps && *p.speed_mps > 100.0) throw core::InputError(source, p.where, fmt::format("speed {} m/s is above 100", *p.speed_mps));
  }
  std::vector<Point> kept;
  std::size_t merged = 0;
  for (auto& p : points) {
    if (!kept.empty() && distance_m(kept.back(), p) < o.min_spacing_m) {
      ++merged;
      continue;
    }
    kept.push_back(std::move(p));
  }
  if (merged > 0) r.notes.push_back(fmt::format("{}: {} point(s) within {} m of the one before merged", source, merged, o.min_spacing_m));
  if (kept.size() < 2) {
    throw core::InputError(source, kept.empty() ? where : kept.front().where,
                           kept.empty() ? fmt::format("no points in {}: a route needs two", what)
                                        : fmt::format("only one distinct point in {}: a route needs two", what));
  }
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const auto& p = kept[i];
    Waypoint w;
    w.number = int(i + 1);
    w.latitude_deg = p.lat;
    w.longitude_deg = p.lon;
    r.offsets_from_file = r.offsets_from_file || p.offset_m.has_value();
    r.speeds_from_file = r.speeds_from_file || (p.speed_mps && *p.speed_mps > 0.0);
    w.lateral_boundary_offset_m = p.offset_m.value_or(o.offset_m);
    w.speed_limit_mps = p.speed_mps && *p.speed_mps > 0.0 ? *p.speed_mps : o.speed_mps;
    r.route.waypoints.push_back(w);
  }
  if (!r.offsets_from_file) r.notes.push_back(fmt::format("{}: no offsets in the file; {:.2f} m for every segment (--offset-m)", source, o.offset_m));
  if (!r.speeds_from_file) r.notes.push_back(fmt::format("{}: no speeds in the file; {:.2f} m/s for every segment (--speed-mps)", source, o.speed_mps));
  return r;
}

// ---------------------------------------------------------------- XML (GPX, KML)

void parse_xml(tinyxml2::XMLDocument& doc, const std::string& text, const std::string& source) {
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw core::InputError(source, std::to_string(doc.ErrorLineNum()), fmt::format("not well-formed XML ({})", doc.ErrorName()));
  }
}

std::string line_of(const tinyxml2::XMLElement* e) { return std::to_string(e->GetLineNum()); }

std::vector<const tinyxml2::XMLElement*> children(const tinyxml2::XMLElement* e, const std::string& name) {
  std::vector<const tinyxml2::XMLElement*> out;
  for (auto* c = e ? e->FirstChildElement() : nullptr; c; c = c->NextSiblingElement())
    if (local_name(c->Name()) == name) out.push_back(c);
  return out;
}

const tinyxml2::XMLElement* child(const tinyxml2::XMLElement* e, const std::string& name) {
  const auto c = children(e, name);
  return c.empty() ? nullptr : c.front();
}

std::string text_of(const tinyxml2::XMLElement* e) { return e && e->GetText() ? e->GetText() : ""; }

// Every element below `e` named `name`, in document order.
void descendants(const tinyxml2::XMLElement* e, const std::string& name, std::vector<const tinyxml2::XMLElement*>& out) {
  for (auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    if (local_name(c->Name()) == name) out.push_back(c);
    descendants(c, name, out);
  }
}

std::optional<double> number_element(const tinyxml2::XMLElement* e, const std::string& source, const std::string& what) {
  if (!e) return std::nullopt;
  const auto v = number(text_of(e));
  if (!v) throw core::InputError(source, line_of(e), fmt::format("{} '{}' is not a number", what, text_of(e)));
  return v;
}

Point gpx_point(const tinyxml2::XMLElement* e, const std::string& source) {
  Point p;
  p.where = line_of(e);
  const char* lat = e->Attribute("lat");
  const char* lon = e->Attribute("lon");
  if (!lat || !lon) throw core::InputError(source, p.where, fmt::format("<{}> without lat and lon", e->Name()));
  const auto la = number(lat), lo = number(lon);
  if (!la || !lo) throw core::InputError(source, p.where, fmt::format("lat '{}' or lon '{}' is not a number", lat, lon));
  p.lat = *la;
  p.lon = *lo;
  p.speed_mps = number_element(child(e, "speed"), source, "speed");  // GPX 1.0, m/s
  if (const auto* ext = child(e, "extensions")) {
    for (auto* x = ext->FirstChildElement(); x; x = x->NextSiblingElement()) {
      const auto n = local_name(x->Name());
      if (n == "lateral_boundary_offset_m") p.offset_m = number_element(x, source, n);
      if (n == "speed_limit_mps") p.speed_mps = number_element(x, source, n);
    }
  }
  return p;
}

ImportedRoute import_gpx(const std::string& text, const std::string& source, const RouteImportOptions& o) {
  tinyxml2::XMLDocument doc;
  parse_xml(doc, text, source);
  const auto* root = doc.RootElement();
  if (!root || local_name(root->Name()) != "gpx") throw core::InputError(source, root ? line_of(root) : "1", "not a GPX file (no <gpx>)");
  std::vector<Point> points;
  std::vector<std::string> notes;
  std::string what;
  const auto tracks = children(root, "trk");
  const auto routes = children(root, "rte");
  if (!tracks.empty()) {
    what = "its track";
    int segments = 0;
    for (const auto* trk : tracks)
      for (const auto* seg : children(trk, "trkseg")) {
        ++segments;
        for (const auto* pt : children(seg, "trkpt")) points.push_back(gpx_point(pt, source));
      }
    if (tracks.size() > 1 || segments > 1) {
      notes.push_back(fmt::format("{}:{}: {} tracks with {} segments joined in file order", source, line_of(tracks.front()),
                                  tracks.size(), segments));
    }
    if (!routes.empty()) notes.push_back(fmt::format("{}:{}: the route (<rte>) is not used: the track is", source, line_of(routes.front())));
  } else if (!routes.empty()) {
    what = "its route";
    for (const auto* pt : children(routes.front(), "rtept")) points.push_back(gpx_point(pt, source));
    if (routes.size() > 1) notes.push_back(fmt::format("{}:{}: only the first of {} routes is used", source, line_of(routes[1]), routes.size()));
  } else {
    what = "its waypoints";
    for (const auto* pt : children(root, "wpt")) points.push_back(gpx_point(pt, source));
    if (points.empty()) throw core::InputError(source, line_of(root), "no track, route or waypoint points (<trkpt>, <rtept>, <wpt>)");
    notes.push_back(fmt::format("{}: no track or route; the waypoints (<wpt>) in file order", source));
  }
  // A GPX point's data describes the point; the segment from it takes them.
  return build(std::move(points), RouteFormat::kGpx, source, o, std::move(notes), what,
               line_of(!tracks.empty() ? tracks.front() : !routes.empty() ? routes.front() : root));
}

// KML coordinates: "lon,lat[,alt]" tuples separated by white space.
std::vector<Point> kml_coordinates(const tinyxml2::XMLElement* coords, const std::string& source) {
  std::vector<Point> out;
  if (!coords) return out;
  std::istringstream in(text_of(coords));
  std::string tuple;
  while (in >> tuple) {
    std::vector<std::string> f;
    std::stringstream ts(tuple);
    for (std::string x; std::getline(ts, x, ',');) f.push_back(x);
    const auto lon = f.size() >= 2 ? number(f[0]) : std::nullopt;
    const auto lat = f.size() >= 2 ? number(f[1]) : std::nullopt;
    if (!lon || !lat) throw core::InputError(source, line_of(coords), fmt::format("coordinates '{}' are not lon,lat[,alt]", tuple));
    Point p;
    p.lat = *lat;
    p.lon = *lon;
    p.where = line_of(coords);
    out.push_back(p);
  }
  return out;
}

std::optional<double> kml_data(const tinyxml2::XMLElement* placemark, const std::string& name, const std::string& source) {
  for (const auto* d : children(child(placemark, "ExtendedData"), "Data"))
    if (d->Attribute("name") && name == d->Attribute("name")) return number_element(child(d, "value"), source, name);
  return std::nullopt;
}

ImportedRoute import_kml(const std::string& text, const std::string& source, const RouteImportOptions& o) {
  tinyxml2::XMLDocument doc;
  parse_xml(doc, text, source);
  const auto* root = doc.RootElement();
  if (!root || local_name(root->Name()) != "kml") throw core::InputError(source, root ? line_of(root) : "1", "not a KML file (no <kml>)");
  std::vector<const tinyxml2::XMLElement*> placemarks;
  descendants(root, "Placemark", placemarks);
  std::vector<Point> ours, points;
  std::vector<const tinyxml2::XMLElement*> lines, polygons;
  for (const auto* pm : placemarks) {
    std::vector<const tinyxml2::XMLElement*> found;
    descendants(pm, "LineString", found);
    lines.insert(lines.end(), found.begin(), found.end());
    found.clear();
    descendants(pm, "Polygon", found);
    polygons.insert(polygons.end(), found.begin(), found.end());
    found.clear();
    descendants(pm, "Point", found);
    for (const auto* pt : found) {
      auto c = kml_coordinates(child(pt, "coordinates"), source);
      if (c.size() != 1) throw core::InputError(source, line_of(pt), "a Point needs one lon,lat[,alt]");
      c[0].offset_m = kml_data(pm, "lateral_boundary_offset_m", source);
      c[0].speed_mps = kml_data(pm, "speed_limit_mps", source);
      (c[0].offset_m ? ours : points).push_back(c[0]);
    }
  }
  std::vector<std::string> notes;
  if (ours.size() >= 2) return build(std::move(ours), RouteFormat::kKml, source, o, std::move(notes), "its waypoint placemarks");
  if (!lines.empty()) {
    if (lines.size() > 1) notes.push_back(fmt::format("{}:{}: {} paths (LineString); the first is the route", source, line_of(lines[1]), lines.size()));
    return build(kml_coordinates(child(lines.front(), "coordinates"), source), RouteFormat::kKml, source, o, std::move(notes),
                 "its path");
  }
  points.insert(points.begin(), ours.begin(), ours.end());
  if (points.size() >= 2) return build(std::move(points), RouteFormat::kKml, source, o, std::move(notes), "its placemarks");
  if (!polygons.empty()) {
    throw core::InputError(source, line_of(polygons.front()),
                           "a Polygon is an area, not a route: draw a path (LineString) or place the waypoints (Point placemarks)");
  }
  throw core::InputError(source, line_of(root), "no path (LineString) and fewer than two Point placemarks");
}

// ---------------------------------------------------------------- GeoJSON

std::string line_column(const std::string& text, std::size_t byte) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < std::min(byte, text.size()); ++i) {
    if (text[i] == '\n') ++line, column = 1;
    else ++column;
  }
  return fmt::format("{}:{}", line, column);
}

Point geojson_position(const nlohmann::json& c, const std::string& source, const std::string& where) {
  if (!c.is_array() || c.size() < 2 || !c[0].is_number() || !c[1].is_number()) {
    throw core::InputError(source, where, "a position must be [longitude, latitude(, altitude)]");
  }
  Point p;
  p.lon = c[0].get<double>();
  p.lat = c[1].get<double>();
  p.where = where;
  return p;
}

std::optional<double> geojson_number(const nlohmann::json& props, std::initializer_list<const char*> keys, const std::string& source,
                                     const std::string& where) {
  if (!props.is_object()) return std::nullopt;
  for (const char* k : keys) {
    if (!props.contains(k)) continue;
    if (!props[k].is_number()) throw core::InputError(source, where + ".properties." + k, "is not a number");
    return props[k].get<double>();
  }
  return std::nullopt;
}

ImportedRoute import_geojson(const std::string& text, const std::string& source, const RouteImportOptions& o) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw core::InputError(source, line_column(text, e.byte), "not JSON");
  }
  struct Feature {
    nlohmann::json geometry, properties;
    std::string where;
  };
  std::vector<Feature> features;
  const std::string type = j.is_object() && j.contains("type") && j["type"].is_string() ? j["type"].get<std::string>() : "";
  if (type == "FeatureCollection") {
    if (!j.contains("features") || !j["features"].is_array()) throw core::InputError(source, "features", "a FeatureCollection needs a features array");
    for (std::size_t i = 0; i < j["features"].size(); ++i) {
      const auto& f = j["features"][i];
      const std::string where = fmt::format("features[{}]", i);
      if (!f.is_object() || !f.contains("geometry")) throw core::InputError(source, where, "a Feature needs a geometry");
      features.push_back({f["geometry"], f.value("properties", nlohmann::json::object()), where});
    }
  } else if (type == "Feature") {
    if (!j.contains("geometry")) throw core::InputError(source, "geometry", "a Feature needs a geometry");
    features.push_back({j["geometry"], j.value("properties", nlohmann::json::object()), ""});
  } else if (!type.empty()) {
    features.push_back({j, nlohmann::json::object(), ""});
  } else {
    throw core::InputError(source, "type", "not GeoJSON (no \"type\")");
  }
  std::vector<std::pair<double, Point>> ours;  // by "number" when they have one
  std::vector<Point> points;
  const Feature* line = nullptr;
  std::size_t lines = 0;
  const Feature* polygon = nullptr;
  for (const auto& f : features) {
    const std::string gwhere = f.where.empty() ? "geometry" : f.where + ".geometry";
    if (f.geometry.is_null()) continue;
    const std::string g = f.geometry.is_object() && f.geometry.contains("type") && f.geometry["type"].is_string()
                              ? f.geometry["type"].get<std::string>() : "";
    if (g == "Point") {
      auto p = geojson_position(f.geometry.value("coordinates", nlohmann::json()), source, gwhere + ".coordinates");
      p.offset_m = geojson_number(f.properties, {"lateral_boundary_offset_m", "offset_m"}, source, f.where);
      p.speed_mps = geojson_number(f.properties, {"speed_limit_mps", "speed_mps"}, source, f.where);
      if (p.offset_m) {
        const auto n = geojson_number(f.properties, {"number"}, source, f.where);
        ours.emplace_back(n.value_or(double(ours.size() + 1)), p);
      } else {
        points.push_back(p);
      }
    } else if (g == "LineString" || g == "MultiLineString") {
      if (!line) line = &f;
      ++lines;
    } else if (g == "Polygon" || g == "MultiPolygon") {
      if (!polygon) polygon = &f;
    } else if (g.empty()) {
      throw core::InputError(source, gwhere, "a geometry needs a \"type\"");
    }
  }
  std::vector<std::string> notes;
  if (ours.size() >= 2) {
    std::stable_sort(ours.begin(), ours.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<Point> pts;
    for (auto& [n, p] : ours) pts.push_back(p);
    return build(std::move(pts), RouteFormat::kGeoJson, source, o, std::move(notes), "its waypoint points");
  }
  if (line) {
    const std::string gwhere = line->where.empty() ? "geometry" : line->where + ".geometry";
    if (lines > 1) notes.push_back(fmt::format("{}: {} lines; the first ({}) is the route", source, lines, gwhere));
    nlohmann::json coords = line->geometry.value("coordinates", nlohmann::json());
    if (line->geometry["type"] == "MultiLineString") {
      if (!coords.is_array() || coords.empty()) throw core::InputError(source, gwhere + ".coordinates", "a MultiLineString needs lines");
      if (coords.size() > 1) notes.push_back(fmt::format("{}: {} has {} lines; the first is the route", source, gwhere, coords.size()));
      coords = coords[0];
    }
    if (!coords.is_array()) throw core::InputError(source, gwhere + ".coordinates", "a LineString needs an array of positions");
    const auto offset = geojson_number(line->properties, {"lateral_boundary_offset_m", "offset_m"}, source, line->where);
    const auto speed = geojson_number(line->properties, {"speed_limit_mps", "speed_mps"}, source, line->where);
    std::vector<Point> pts;
    for (std::size_t i = 0; i < coords.size(); ++i) {
      auto p = geojson_position(coords[i], source, fmt::format("{}.coordinates[{}]", gwhere, i));
      p.offset_m = offset;
      p.speed_mps = speed;
      pts.push_back(p);
    }
    return build(std::move(pts), RouteFormat::kGeoJson, source, o, std::move(notes), "its LineString");
  }
  for (auto& [n, p] : ours) points.insert(points.begin(), p);
  if (points.size() >= 2) return build(std::move(points), RouteFormat::kGeoJson, source, o, std::move(notes), "its points");
  if (polygon) {
    throw core::InputError(source, polygon->where.empty() ? "geometry" : polygon->where + ".geometry",
                           "a Polygon is an area, not a route: give a LineString or Point features");
  }
  throw core::InputError(source, "", "no LineString and fewer than two Point features");
}

// ---------------------------------------------------------------- QGC WPL 110

constexpr int kNavWaypoint = 16, kNavSplineWaypoint = 82, kDoChangeSpeed = 178, kNavLast = 95;

std::string command_name(int c) {
  switch (c) {
    case 17: return "NAV_LOITER_UNLIM";
    case 18: return "NAV_LOITER_TURNS";
    case 19: return "NAV_LOITER_TIME";
    case 20: return "NAV_RETURN_TO_LAUNCH";
    case 21: return "NAV_LAND";
    case 22: return "NAV_TAKEOFF";
    case 93: return "NAV_DELAY";
    case 177: return "DO_JUMP";
    case 183: return "DO_SET_SERVO";
    case 206: return "DO_SET_CAM_TRIGG_DIST";
    default: return fmt::format("command {}", c);
  }
}

ImportedRoute import_qgc_wpl(const std::string& text, const std::string& source, const RouteImportOptions& o) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.rfind("QGC WPL 110", 0) != 0) throw core::InputError(source, "1", "expected the header 'QGC WPL 110'");
  std::vector<Point> points;
  std::vector<std::string> notes;
  std::optional<double> speed;
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> f;
    std::istringstream ls(line);
    for (std::string x; ls >> x;) f.push_back(x);
    const std::string where = std::to_string(n);
    if (f.size() != 12) throw core::InputError(source, where, fmt::format("expected 12 fields (index current frame command p1 p2 p3 p4 lat lon alt autocontinue), found {}", f.size()));
    std::vector<double> v;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const auto x = number(f[i]);
      if (!x) throw core::InputError(source, where, fmt::format("field {} '{}' is not a number", i + 1, f[i]));
      v.push_back(*x);
    }
    const int index = int(v[0]), frame = int(v[2]), command = int(v[3]);
    if (command == kDoChangeSpeed) {
      if (v[5] <= 0.0) {
        notes.push_back(fmt::format("{}:{}: DO_CHANGE_SPEED to {} m/s (no change) skipped", source, n, v[5]));
        continue;
      }
      speed = v[5];
      if (!points.empty()) points.back().speed_mps = speed;  // the segment now being driven
      continue;
    }
    if (command != kNavWaypoint && command != kNavSplineWaypoint) {
      if (command <= kNavLast) {
        throw core::InputError(source, where, fmt::format("{} is a navigation command a route cannot hold (only waypoints)", command_name(command)));
      }
      notes.push_back(fmt::format("{}:{}: {} is not a navigation command; skipped", source, n, command_name(command)));
      continue;
    }
    if (frame == 1 || frame == 2 || frame == 4 || frame == 7 || frame == 8 || frame == 9) {
      throw core::InputError(source, where, fmt::format("frame {} is not a global (latitude, longitude) frame", frame));
    }
    if (v[8] == 0.0 && v[9] == 0.0) {
      if (index == 0) {
        notes.push_back(fmt::format("{}:{}: the home position is unset (0, 0); skipped", source, n));
        continue;
      }
      throw core::InputError(source, where, "a waypoint at latitude 0, longitude 0 (unset)");
    }
    Point p;
    p.lat = v[8];
    p.lon = v[9];
    p.speed_mps = speed;
    p.where = where;
    points.push_back(p);
  }
  return build(std::move(points), RouteFormat::kQgcWpl, source, o, std::move(notes), "its mission", "1");
}

}  // namespace

const char* to_string(RouteFormat f) {
  switch (f) {
    case RouteFormat::kGpx: return "gpx";
    case RouteFormat::kKml: return "kml";
    case RouteFormat::kGeoJson: return "geojson";
    case RouteFormat::kQgcWpl: return "qgc-wpl";
  }
  return "?";
}

RouteFormat detect_route_format(const std::string& text, const std::string& source) {
  const auto start = text.find_first_not_of(" \t\r\n\xEF\xBB\xBF");
  if (start == std::string::npos) throw core::InputError(source, "", "empty file");
  if (text.compare(start, 7, "QGC WPL") == 0) return RouteFormat::kQgcWpl;  // its header says which version
  if (text[start] == '{') return RouteFormat::kGeoJson;
  if (text[start] == '<') {
    tinyxml2::XMLDocument doc;
    doc.Parse(text.c_str(), text.size());
    if (const auto* root = doc.RootElement()) {
      if (local_name(root->Name()) == "gpx") return RouteFormat::kGpx;
      if (local_name(root->Name()) == "kml") return RouteFormat::kKml;
    }
    if (doc.Error()) return text.find("<kml") != std::string::npos ? RouteFormat::kKml : RouteFormat::kGpx;  // let its parser say where
  }
  throw core::InputError(source, "1", "not a GPX, KML, GeoJSON or QGC WPL 110 file");
}

ImportedRoute import_route(const std::string& text, const std::string& source, const RouteImportOptions& options) {
  switch (detect_route_format(text, source)) {
    case RouteFormat::kGpx: return import_gpx(text, source, options);
    case RouteFormat::kKml: return import_kml(text, source, options);
    case RouteFormat::kGeoJson: return import_geojson(text, source, options);
    case RouteFormat::kQgcWpl: return import_qgc_wpl(text, source, options);
  }
  throw core::InputError(source, "", "unknown format");
}

ImportedRoute import_route_file(const std::string& path, const RouteImportOptions& options) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw core::InputError(path, "", "cannot open the file");
  std::stringstream ss;
  ss << f.rdbuf();
  return import_route(ss.str(), path, options);
}

std::string to_qgc_wpl(const Route& route) {
  std::string out = "QGC WPL 110\n";
  int index = 0;
  double speed = -1.0;
  for (std::size_t i = 0; i < route.waypoints.size(); ++i) {
    const auto& w = route.waypoints[i];
    // Line 0 is the home position (frame 0, absolute); the mission items after it are relative.
    out += fmt::format("{}\t{}\t{}\t{}\t0\t0\t0\t0\t{:.8f}\t{:.8f}\t0\t1\n", index, i == 0 ? 1 : 0, i == 0 ? 0 : 3, kNavWaypoint,
                       w.latitude_deg, w.longitude_deg);
    ++index;
    if (i + 1 < route.waypoints.size() && w.speed_limit_mps != speed) {
      speed = w.speed_limit_mps;
      out += fmt::format("{}\t0\t3\t{}\t1\t{:.3f}\t-1\t0\t0\t0\t0\t1\n", index, kDoChangeSpeed, speed);  // ground speed, no throttle change
      ++index;
    }
  }
  return out;
}

}  // namespace sleipnir::navigation
