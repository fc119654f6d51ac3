// Routes from GPX, KML, GeoJSON and QGC WPL 110 missions: each format's forms, what a file says
// about offsets and speeds and what the options fill in, round trips through every export, and
// bad files refused with the file, the line (or JSON path) and the reason.

#include "sleipnir/navigation/route_import.hpp"

#include <cmath>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/route_export.hpp"
#include "test_data.hpp"

namespace sleipnir::navigation {
namespace {

/// The message of the InputError `f` throws ("" when it throws none).
template <class F>
std::string refusal(F f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

const RouteImportOptions kOptions{2.5, 3.0, 0.5};

// A track as a GPS tool draws it (gpx.studio, BaseCamp): GPX 1.1, metadata, elevations, times.
std::string gps_tool_gpx() {
  std::string g = R"(<?xml version="1.0" encoding="UTF-8" standalone="no" ?>
<gpx xmlns="http://www.topografix.com/GPX/1/1" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" version="1.1"
     creator="https://gpx.studio" xsi:schemaLocation="http://www.topografix.com/GPX/1/1 http://www.topografix.com/GPX/1/1/gpx.xsd">
  <metadata><name>Barstow test loop</name><time>2026-11-20T10:00:00Z</time></metadata>
  <trk>
    <name>Barstow test loop</name>
    <type>driving</type>
    <trkseg>
)";
  for (int i = 0; i < 12; ++i) {
    const double lat = 34.8712345 + 1.5e-5 * std::sin(i / 3.0);
    const double lon = -116.9523456 + i * 5.48e-5;
    g += fmt::format("      <trkpt lat=\"{:.7f}\" lon=\"{:.7f}\"><ele>{:.1f}</ele><time>2026-11-20T10:00:{:02d}Z</time></trkpt>\n", lat, lon,
                     560.0 + 0.1 * i, i * 2);
  }
  g += "    </trkseg>\n  </trk>\n</gpx>\n";
  return g;
}

TEST(RouteImport, AGpxTrackFromAGpsToolTakesTheOptionsForWhatItDoesNotSay) {
  const auto r = import_route(gps_tool_gpx(), "loop.gpx", kOptions);
  EXPECT_EQ(r.format, RouteFormat::kGpx);
  ASSERT_EQ(r.route.waypoints.size(), 12u);
  EXPECT_NEAR(r.route.waypoints[0].latitude_deg, 34.8712345, 1e-9);
  EXPECT_NEAR(r.route.waypoints[11].longitude_deg, -116.9523456 + 11 * 5.48e-5, 1e-9);
  EXPECT_EQ(r.route.waypoints[11].number, 12);
  EXPECT_FALSE(r.offsets_from_file);
  EXPECT_FALSE(r.speeds_from_file);
  for (const auto& w : r.route.waypoints) {
    EXPECT_EQ(w.lateral_boundary_offset_m, 2.5);
    EXPECT_EQ(w.speed_limit_mps, 3.0);
  }
  const Corridor c(r.route);
  EXPECT_NEAR(c.length_m(), 55.3, 1.0);  // 11 steps of 5.0 m east, gently curving
}

TEST(RouteImport, EachFormsWaypointsAndWhatTheFileSaysAboutSpeedAndOffset) {
  struct Case {
    const char* name;
    std::string text;
    std::size_t waypoints;
    RouteFormat format;
    double offset0_m, speed0_mps;  // of the first segment
  };
  const std::vector<Case> cases = {
      {"GPX 1.0 track with speeds",
       R"(<gpx version="1.0"><trk><trkseg><trkpt lat="35" lon="-117"><speed>2.5</speed></trkpt>
          <trkpt lat="35.0001" lon="-117"><speed>3.5</speed></trkpt><trkpt lat="35.0002" lon="-117"/></trkseg></trk></gpx>)",
       3, RouteFormat::kGpx, 2.5, 2.5},
      {"GPX route", R"(<gpx version="1.1" xmlns="http://www.topografix.com/GPX/1/1"><rte><rtept lat="35" lon="-117"/>
          <rtept lat="35" lon="-116.9999"/></rte></gpx>)",
       2, RouteFormat::kGpx, 2.5, 3.0},
      {"GPX waypoints only", R"(<gpx version="1.1"><wpt lat="35" lon="-117"/><wpt lat="35" lon="-116.9999"/></gpx>)", 2,
       RouteFormat::kGpx, 2.5, 3.0},
      {"KML path (Google Earth)",
       R"(<?xml version="1.0" encoding="UTF-8"?><kml xmlns="http://www.opengis.net/kml/2.2"><Document><Placemark>
          <name>Path</name><LineString><tessellate>1</tessellate><coordinates>
          -117,35,0 -116.9999,35,0 -116.9998,35.0001,0
          </coordinates></LineString></Placemark></Document></kml>)",
       3, RouteFormat::kKml, 2.5, 3.0},
      {"KML placemarks", R"(<kml><Folder><Placemark><Point><coordinates>-117,35</coordinates></Point></Placemark>
          <Placemark><Point><coordinates>-116.9999,35</coordinates></Point></Placemark></Folder></kml>)",
       2, RouteFormat::kKml, 2.5, 3.0},
      {"GeoJSON LineString feature with properties",
       R"({"type":"Feature","properties":{"offset_m":4,"speed_mps":5},
           "geometry":{"type":"LineString","coordinates":[[-117,35],[-116.9999,35],[-116.9998,35]]}})",
       3, RouteFormat::kGeoJson, 4.0, 5.0},
      {"GeoJSON bare LineString", R"({"type":"LineString","coordinates":[[-117,35],[-116.9999,35]]})", 2, RouteFormat::kGeoJson,
       2.5, 3.0},
      {"QGC WPL mission (Mission Planner)",
       "QGC WPL 110\n"
       "0\t1\t0\t16\t0\t0\t0\t0\t35.000000\t-117.000000\t560.0\t1\n"
       "1\t0\t3\t178\t1\t2.2\t-1\t0\t0\t0\t0\t1\n"
       "2\t0\t3\t16\t0\t2\t0\t0\t35.000000\t-116.999900\t10\t1\n"
       "3\t0\t3\t183\t9\t1500\t0\t0\t0\t0\t0\t1\n"
       "4\t0\t3\t16\t0\t2\t0\t0\t35.000100\t-116.999900\t10\t1\n",
       3, RouteFormat::kQgcWpl, 2.5, 2.2},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const auto r = import_route(c.text, "f", kOptions);
    EXPECT_EQ(r.format, c.format);
    ASSERT_EQ(r.route.waypoints.size(), c.waypoints);
    EXPECT_DOUBLE_EQ(r.route.waypoints[0].lateral_boundary_offset_m, c.offset0_m);
    EXPECT_DOUBLE_EQ(r.route.waypoints[0].speed_limit_mps, c.speed0_mps);
  }
}

TEST(RouteImport, AMissionsSpeedChangeGovernsTheSegmentsAfterItAndOtherCommandsAreSkippedWithTheirLine) {
  const std::string m =
      "QGC WPL 110\n"
      "0\t1\t0\t16\t0\t0\t0\t0\t35.0\t-117.0\t0\t1\n"
      "1\t0\t3\t16\t0\t0\t0\t0\t35.0\t-116.9999\t0\t1\n"
      "2\t0\t3\t178\t1\t1.5\t-1\t0\t0\t0\t0\t1\n"
      "3\t0\t3\t206\t5\t0\t0\t0\t0\t0\t0\t1\n"
      "4\t0\t3\t16\t0\t0\t0\t0\t35.0001\t-116.9999\t0\t1\n"
      "5\t0\t3\t16\t0\t0\t0\t0\t35.0002\t-116.9999\t0\t1\n";
  const auto r = import_route(m, "m.waypoints", kOptions);
  ASSERT_EQ(r.route.waypoints.size(), 4u);
  EXPECT_EQ(r.route.waypoints[0].speed_limit_mps, 3.0);  // before any speed change: the option
  EXPECT_EQ(r.route.waypoints[1].speed_limit_mps, 1.5);  // the change came while driving from waypoint 2
  EXPECT_EQ(r.route.waypoints[2].speed_limit_mps, 1.5);
  bool skipped = false;
  for (const auto& n : r.notes) skipped = skipped || n.find("m.waypoints:5: DO_SET_CAM_TRIGG_DIST is not a navigation command; skipped") != std::string::npos;
  EXPECT_TRUE(skipped) << ::testing::PrintToString(r.notes);
}

TEST(RouteImport, BadFilesAreRefusedWithTheFileTheLineAndTheReason) {
  struct Case {
    const char* name;
    std::string text;
    std::string expected;  // in the message
  };
  const std::vector<Case> cases = {
      {"GPX with no points", "<?xml version=\"1.0\"?>\n<gpx version=\"1.1\">\n  <metadata><name>empty</name></metadata>\n</gpx>\n",
       "bad:2: no track, route or waypoint points"},
      {"GPX with an empty track", "<gpx>\n<trk><trkseg>\n</trkseg></trk>\n</gpx>\n", "bad:2: no points in its track: a route needs two"},
      {"GPX not well formed", "<gpx>\n<trk><trkseg>\n<trkpt lat=\"35\" lon=\"-117\">\n</trk></gpx>\n", "bad:3: not well-formed XML"},
      {"GPX point without lon", "<gpx>\n<rte>\n<rtept lat=\"35\"/>\n</rte></gpx>\n", "bad:3: <rtept> without lat and lon"},
      {"GPX latitude out of range", "<gpx><rte>\n<rtept lat=\"95\" lon=\"-117\"/>\n<rtept lat=\"35\" lon=\"-117\"/></rte></gpx>",
       "bad:2: latitude 95 out of range [-90, 90]"},
      {"KML with a polygon only",
       "<kml>\n<Placemark>\n<name>field</name>\n<Polygon><outerBoundaryIs><LinearRing><coordinates>-117,35 -116.9,35 -116.9,35.1 -117,35"
       "</coordinates></LinearRing></outerBoundaryIs></Polygon>\n</Placemark>\n</kml>\n",
       "bad:4: a Polygon is an area, not a route"},
      {"KML bad coordinates", "<kml><Placemark>\n<LineString><coordinates>-117,35 north,east</coordinates></LineString></Placemark></kml>",
       "bad:2: coordinates 'north,east' are not lon,lat[,alt]"},
      {"GeoJSON syntax", "{\"type\": \"LineString\",\n \"coordinates\": [[-117, 35],, ]}\n", "bad:2:"},
      {"GeoJSON polygon only", R"({"type":"FeatureCollection","features":[{"type":"Feature","properties":{},
          "geometry":{"type":"Polygon","coordinates":[[[-117,35],[-116.9,35],[-116.9,35.1],[-117,35]]]}}]})",
       "bad:features[0].geometry: a Polygon is an area, not a route"},
      {"GeoJSON bad position", R"({"type":"LineString","coordinates":[[-117,35],["x",35]]})",
       "bad:geometry.coordinates[1]: a position must be [longitude, latitude(, altitude)]"},
      {"GeoJSON offset past what RDDF holds",
       R"({"type":"FeatureCollection","features":[
          {"type":"Feature","properties":{"lateral_boundary_offset_m":3},"geometry":{"type":"Point","coordinates":[-117,35]}},
          {"type":"Feature","properties":{"lateral_boundary_offset_m":5000},"geometry":{"type":"Point","coordinates":[-117,35.001]}}]})",
       "bad:features[1].geometry.coordinates: offset 5000 m is outside (0, 1000]"},
      {"GeoJSON speed no ATV drives",
       R"({"type":"Feature","properties":{"speed_mps":150},"geometry":{"type":"LineString","coordinates":[[-117,35],[-117,35.001]]}})",
       "speed 150 m/s is above 100"},
      {"mission with RTL", "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t35\t-117\t0\t1\n1\t0\t3\t20\t0\t0\t0\t0\t0\t0\t0\t1\n",
       "bad:3: NAV_RETURN_TO_LAUNCH is a navigation command a route cannot hold"},
      {"mission in a local frame", "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t35\t-117\t0\t1\n1\t0\t1\t16\t0\t0\t0\t0\t5\t5\t0\t1\n",
       "bad:3: frame 1 is not a global (latitude, longitude) frame"},
      {"mission with a short line", "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t35\t-117\n", "bad:2: expected 12 fields"},
      {"mission header", "QGC WPL 100\n", "bad:1: expected the header 'QGC WPL 110'"},
      {"mission with one waypoint", "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t35\t-117\t0\t1\n", "bad:2: only one distinct point"},
      {"not a route file", "lat,lon\n35,-117\n", "bad:1: not a GPX, KML, GeoJSON or QGC WPL 110 file"},
  };
  for (const auto& c : cases) {
    const auto msg = refusal([&] { import_route(c.text, "bad", kOptions); });
    EXPECT_NE(msg.find(c.expected), std::string::npos) << c.name << ": " << (msg.empty() ? "accepted" : msg);
  }
}

TEST(RouteImport, JitterInATrackIsMergedNotTurnedIntoSegments) {
  std::string g = "<gpx><trk><trkseg>";
  for (int i = 0; i < 10; ++i) g += fmt::format("<trkpt lat=\"{:.7f}\" lon=\"-117\"/>", 35.0 + 1e-6 * (i % 2));  // 0.1 m apart
  g += "<trkpt lat=\"35.0002\" lon=\"-117\"/></trkseg></trk></gpx>";
  const auto r = import_route(g, "j", kOptions);
  EXPECT_EQ(r.route.waypoints.size(), 2u);
}

TEST(RouteImport, EveryExportImportsToTheSameWaypoints) {
  const auto shipped = load_rddf((testing::project_root() / "routes/site_visit.rddf").string());
  const Corridor corridor(shipped);
  struct Case {
    const char* name;
    std::string text;
    bool offsets;  // the format carries the offsets
  };
  const std::vector<Case> cases = {
      {"QGC WPL", to_qgc_wpl(shipped), false},
      {"GPX", to_gpx(corridor), true},
      {"KML", to_kml(corridor), true},
      {"GeoJSON", to_geojson(corridor), true},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const auto r = import_route(c.text, c.name, kOptions);
    ASSERT_EQ(r.route.waypoints.size(), shipped.waypoints.size());
    EXPECT_TRUE(r.speeds_from_file);
    EXPECT_EQ(r.offsets_from_file, c.offsets);
    for (std::size_t i = 0; i < shipped.waypoints.size(); ++i) {
      const auto& a = shipped.waypoints[i];
      const auto& b = r.route.waypoints[i];
      EXPECT_NEAR(b.latitude_deg, a.latitude_deg, 1e-7) << i;
      EXPECT_NEAR(b.longitude_deg, a.longitude_deg, 1e-7) << i;
      if (i + 1 < shipped.waypoints.size()) {  // the last line governs no segment
        EXPECT_NEAR(b.speed_limit_mps, a.speed_limit_mps, 1e-3) << i;
        if (c.offsets) {
          EXPECT_NEAR(b.lateral_boundary_offset_m, a.lateral_boundary_offset_m, 1e-3) << i;
        }
      }
    }
    // And the RDDF it becomes reads back as the same route.
    const auto again = parse_rddf(format_rddf(r.route), "again");
    EXPECT_NEAR(again.waypoints.back().latitude_deg, shipped.waypoints.back().latitude_deg, 1e-7);
  }
}

}  // namespace
}  // namespace sleipnir::navigation
