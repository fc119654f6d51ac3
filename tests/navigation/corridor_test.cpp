#include "sleipnir/navigation/corridor.hpp"

#include <random>

#include <gtest/gtest.h>

#include "route_fixtures.hpp"
#include "test_data.hpp"

namespace sleipnir::navigation {
namespace {

using testing::route_from_enu;

// ENU -> geodetic -> ENU is exact to well under a millimetre over a few hundred metres, so the
// expected values below are the plane-geometry answers.
constexpr double kTol = 1e-3;

TEST(Corridor, StraightSegment) {
  const Corridor c(route_from_enu({{0, 0, 5, 3}, {100, 0, 5, 0}}));
  EXPECT_NEAR(c.length_m(), 100.0, kTol);
  auto q = c.query({50, 3});
  EXPECT_TRUE(q.inside);
  EXPECT_NEAR(q.station_m, 50.0, kTol);
  EXPECT_NEAR(q.lateral_offset_m, 3.0, kTol);  // north of an eastbound line is left of travel
  EXPECT_NEAR(q.boundary_distance_m, 2.0, kTol);
  q = c.query({50, -6});
  EXPECT_FALSE(q.inside);
  EXPECT_NEAR(q.lateral_offset_m, -6.0, kTol);
  EXPECT_NEAR(q.boundary_distance_m, -1.0, kTol);
  // The disc at the end waypoint belongs to the corridor.
  q = c.query({103, 0});
  EXPECT_TRUE(q.inside);
  EXPECT_NEAR(q.station_m, 100.0, kTol);
  EXPECT_NEAR(q.boundary_distance_m, 2.0, kTol);
  EXPECT_FALSE(c.contains({106, 0}));
  EXPECT_NEAR(c.point_at_station(25).x(), 25.0, kTol);
  EXPECT_NEAR(c.heading_at_station_rad(10), 0.0, 1e-6);
}

TEST(Corridor, RightAngleCorner) {
  const Corridor c(route_from_enu({{0, 0, 5, 3}, {100, 0, 5, 3}, {100, 100, 5, 0}}));
  EXPECT_NEAR(c.length_m(), 200.0, kTol);
  // Outside both bands' rectangles but inside the corner disc.
  auto q = c.query({102, -2});
  EXPECT_TRUE(q.inside);
  EXPECT_NEAR(q.boundary_distance_m, 5.0 - std::sqrt(8.0), kTol);
  EXPECT_NEAR(q.station_m, 100.0, kTol);
  // On the northbound leg, west is left.
  q = c.query({97, 50});
  EXPECT_EQ(q.segment, 1u);
  EXPECT_NEAR(q.station_m, 150.0, kTol);
  EXPECT_NEAR(q.lateral_offset_m, 3.0, kTol);
  EXPECT_NEAR(c.heading_at_station_rad(150), M_PI / 2, 1e-6);
  EXPECT_FALSE(c.contains({106, -4}));
}

TEST(Corridor, HairpinKeepsLegsApart) {
  const Corridor c(route_from_enu({{0, 0, 3, 3}, {100, 0, 3, 3}, {100, 10, 3, 3}, {0, 10, 3, 0}}));
  EXPECT_FALSE(c.contains({50, 5}));  // the gap between the legs is not corridor
  auto q = c.query({50, 8});
  EXPECT_TRUE(q.inside);
  EXPECT_EQ(q.segment, 2u);
  EXPECT_NEAR(q.station_m, 160.0, kTol);
  EXPECT_NEAR(q.lateral_offset_m, 2.0, kTol);  // westbound: south is left
  // Knowing roughly where it is along the route picks the right leg even where both are near.
  q = c.query_near_station({50, 4}, 0.0, 80.0);
  EXPECT_EQ(q.segment, 0u);
  EXPECT_NEAR(q.station_m, 50.0, kTol);
}

TEST(Corridor, ZeroLengthSegment) {
  const Corridor c(route_from_enu({{0, 0, 4, 3}, {50, 0, 4, 3}, {50, 0, 4, 3}, {100, 0, 4, 0}}));
  EXPECT_NEAR(c.length_m(), 100.0, kTol);
  const auto q = c.query({75, 1});
  EXPECT_TRUE(q.inside);
  EXPECT_NEAR(q.station_m, 75.0, kTol);
  EXPECT_NEAR(c.heading_at_station_rad(50.0), 0.0, 1e-6);
  EXPECT_NEAR(c.point_at_station(50.0).x(), 50.0, kTol);
}

TEST(Corridor, OffsetChangesAtWaypoint) {
  const Corridor c(route_from_enu({{0, 0, 10, 5}, {100, 0, 2, 3}, {200, 0, 2, 0}}));
  // The wide segment's disc at waypoint 2 reaches past it; the narrow band does not.
  auto q = c.query({105, 6});
  EXPECT_TRUE(q.inside);
  EXPECT_NEAR(q.boundary_distance_m, 10.0 - std::hypot(5.0, 6.0), kTol);
  q = c.query({150, 3});
  EXPECT_FALSE(q.inside);
  EXPECT_NEAR(q.boundary_distance_m, -1.0, kTol);
  EXPECT_DOUBLE_EQ(c.speed_limit_at_station_mps(50), 5.0);
  EXPECT_DOUBLE_EQ(c.speed_limit_at_station_mps(150), 3.0);
}

TEST(Corridor, GeodeticRoundTrip) {
  const Corridor c(route_from_enu({{0, 0, 5, 3}, {300, 400, 5, 0}}));
  const auto g = c.to_geodetic({123.4, -56.7});
  const auto back = c.to_enu(g.latitude_deg, g.longitude_deg);
  EXPECT_NEAR(back.x(), 123.4, 1e-6);
  EXPECT_NEAR(back.y(), -56.7, 1e-6);
}

// The indexed query agrees with a brute-force scan of every segment.
TEST(Corridor, IndexAgreesWithBruteForceOnRace2004) {
  SLEIPNIR_REQUIRE_SHARED_DATA(path, "routes/dgc2004/RDDF.txt");
  const Corridor c(load_rddf(path.string()));
  EXPECT_NEAR(c.length_m(), 228880.0, 228880.0 * 0.005);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> station(0.0, c.length_m());
  std::normal_distribution<double> off(0.0, 60.0);
  for (int k = 0; k < 2000; ++k) {
    const double s = station(rng);
    const double yaw = c.heading_at_station_rad(s);
    const Eigen::Vector2d p = c.point_at_station(s) + off(rng) * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
    const auto q = c.query(p);
    double best = 1e300, depth = -1e300;
    for (std::size_t i = 0; i < c.segment_count(); ++i) {
      const Eigen::Vector2d a = c.waypoint_enu(i), b = c.waypoint_enu(i + 1);
      const Eigen::Vector2d ab = b - a;
      const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      const double d = (p - (a + t * ab)).norm();
      best = std::min(best, d);
      depth = std::max(depth, c.half_width_m(i) - d);
    }
    ASSERT_NEAR(std::abs(q.lateral_offset_m), best, 1e-6) << "point " << k;
    ASSERT_EQ(q.inside, depth >= 0.0) << "point " << k;
    ASSERT_EQ(c.contains(p), depth >= 0.0) << "point " << k;
    ASSERT_NEAR(q.boundary_distance_m, depth, 1e-6) << "point " << k;
  }
}

}  // namespace
}  // namespace sleipnir::navigation
