#include "sleipnir/navigation/route_export.hpp"

#include <boost/geometry.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>

#include "route_fixtures.hpp"

namespace sleipnir::navigation {
namespace {

using testing::route_from_enu;

double ring_area(const std::vector<Eigen::Vector2d>& r) {
  double a = 0;
  for (std::size_t i = 0; i + 1 < r.size(); ++i) a += r[i].x() * r[i + 1].y() - r[i + 1].x() * r[i].y();
  return a / 2;
}

TEST(RouteExport, UnionOfStraightCorridorIsOneCapsule) {
  const Corridor c(route_from_enu({{0, 0, 5, 3}, {50, 0, 5, 3}, {100, 0, 5, 0}}));
  const auto polys = corridor_union(c, 32);
  ASSERT_EQ(polys.size(), 1u);
  EXPECT_TRUE(polys[0].holes.empty());
  // 100 x 10 band plus a disc of radius 5 (the polygonal disc is a little smaller).
  EXPECT_NEAR(ring_area(polys[0].outer), 1000 + M_PI * 25, 2.0);
  EXPECT_GT(ring_area(polys[0].outer), 0.0);  // counter-clockwise
}

TEST(RouteExport, GeojsonHasCorridorCenterlineAndWaypoints) {
  const Corridor c(route_from_enu({{0, 0, 5, 3}, {100, 0, 5, 3}, {100, 100, 5, 0}}));
  const auto j = nlohmann::json::parse(to_geojson(c));
  ASSERT_EQ(j["type"], "FeatureCollection");
  ASSERT_EQ(j["features"].size(), 2u + 3u);
  EXPECT_EQ(j["features"][0]["geometry"]["type"], "MultiPolygon");
  EXPECT_EQ(j["features"][1]["geometry"]["coordinates"].size(), 3u);
  const double lon = j["features"][2]["geometry"]["coordinates"][0];
  EXPECT_NEAR(lon, -117.0, 1e-9);
}

TEST(RouteExport, KmlAndGpxNameEveryWaypoint) {
  const Corridor c(route_from_enu({{0, 0, 5, 3}, {100, 0, 5, 3}, {100, 100, 5, 0}}));
  const std::string kml = to_kml(c, {{"track", {{0, 0}, {50, 1}}, "00ff00"}});
  EXPECT_NE(kml.find("<name>centerline</name>"), std::string::npos);
  EXPECT_NE(kml.find("<name>track</name>"), std::string::npos);
  EXPECT_NE(kml.find("ff00ff00"), std::string::npos);  // aabbggrr
  EXPECT_NE(kml.find("<name>3</name>"), std::string::npos);
  const std::string gpx = to_gpx(c);
  EXPECT_EQ(std::count(gpx.begin(), gpx.end(), '\n'), 2 + 3 + 1 + 3 + 2);  // header, wpt, rte, rtept, closing
  EXPECT_NE(gpx.find("<rtept lat=\"35.00000000\" lon=\"-117.00000000\"><name>1</name><extensions>"), std::string::npos);
}

TEST(RouteExport, StreamedExportsAreTheWholeOnes) {
  const Corridor c(route_from_enu({{0, 0, 5, 3}, {100, 0, 5, 3}, {100, 100, 5, 3}, {0, 100, 5, 0}}));
  const auto outline = corridor_union(c);
  std::ostringstream kml, geojson, gpx;
  write_kml(kml, c, outline);
  write_geojson(geojson, c, outline);
  write_gpx(gpx, c);
  EXPECT_EQ(kml.str(), to_kml(c));
  EXPECT_EQ(geojson.str(), to_geojson(c));
  EXPECT_EQ(gpx.str(), to_gpx(c));
  // The streamed GeoJSON's numbers read back as the route's own doubles.
  const auto j = nlohmann::json::parse(geojson.str());
  ASSERT_EQ(j["features"].size(), 2u + 4u);
  const auto& last = j["features"][5];
  EXPECT_EQ(last["properties"]["number"], 4);
  EXPECT_EQ(last["geometry"]["coordinates"][0].get<double>(), c.route().waypoints[3].longitude_deg);
  EXPECT_EQ(last["geometry"]["coordinates"][1].get<double>(), c.route().waypoints[3].latitude_deg);
  EXPECT_EQ(last["properties"]["lateral_boundary_offset_m"].get<double>(), c.route().waypoints[3].lateral_boundary_offset_m);
}

TEST(RouteExport, SegmentOutlineIsTheOneInTheList) {
  const Corridor c(route_from_enu({{0, 0, 5, 3}, {100, 0, 4, 3}, {100, 100, 5, 0}}));
  const auto all = c.segment_outlines(6);
  ASSERT_EQ(all.size(), 2u);
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(c.segment_outline(i, 6), all[i]);
}

}  // namespace
}  // namespace sleipnir::navigation
