#include "sleipnir/navigation/speed_profile.hpp"

#include <gtest/gtest.h>

#include "route_fixtures.hpp"
#include "test_data.hpp"

namespace sleipnir::navigation {
namespace {

using testing::route_from_enu;

// Property checks that hold for any route: never above a limit, accelerations within bounds.
void expect_drivable(const Corridor& c, const SpeedProfile& p, const SpeedProfileOptions& o) {
  const auto& s = p.samples();
  for (std::size_t i = 0; i < s.size(); ++i) {
    ASSERT_LE(s[i].speed_mps, o.max_speed_mps + 1e-9);
    ASSERT_LE(s[i].speed_mps, s[i].limit_mps + 1e-9);
    ASSERT_LE(s[i].speed_mps, c.speed_limit_at_station_mps(s[i].station_m) + 1e-9) << "at " << s[i].station_m;
    if (s[i].curvature_1pm > 1e-9) {
      ASSERT_LE(s[i].speed_mps * s[i].speed_mps * s[i].curvature_1pm, o.max_lateral_accel_mps2 + 1e-6);
    }
    if (i > 0) {
      const double ds = s[i].station_m - s[i - 1].station_m;
      ASSERT_GT(ds, 0.0);
      const double a = (s[i].speed_mps * s[i].speed_mps - s[i - 1].speed_mps * s[i - 1].speed_mps) / (2 * ds);
      ASSERT_LE(a, o.max_accel_mps2 + 1e-6) << "at " << s[i].station_m;
      ASSERT_GE(a, -o.max_decel_mps2 - 1e-6) << "at " << s[i].station_m;
    }
  }
  // Between samples too: probe every 0.1 m against the RDDF limit.
  for (double st = 0; st < c.length_m(); st += 0.1) {
    ASSERT_LE(p.speed_at(st), c.speed_limit_at_station_mps(st) + 1e-9) << "at " << st;
  }
}

TEST(SpeedProfile, BrakesAheadOfLowerLimitAndStopsAtFinish) {
  const Corridor c(route_from_enu({{0, 0, 5, 6}, {200, 0, 5, 2}, {300, 0, 5, 0}}));
  SpeedProfileOptions o;
  const SpeedProfile p(c, o);
  expect_drivable(c, p, o);
  EXPECT_DOUBLE_EQ(p.speed_at(0), 0.0);
  EXPECT_NEAR(p.speed_at(100), 6.0, 1e-9);   // cruising at the limit
  EXPECT_LE(p.speed_at(200), 2.0 + 1e-9);    // at the lower limit by the waypoint
  // Braking starts where v^2 = 2^2 + 2 * decel * distance reaches the cruise speed.
  const double brake_start = 200 - (36.0 - 4.0) / (2 * o.max_decel_mps2);
  EXPECT_NEAR(p.speed_at(brake_start - 1.0), 6.0, 1e-9);
  EXPECT_LT(p.speed_at(brake_start + 1.0), 6.0);
  EXPECT_DOUBLE_EQ(p.speed_at(c.length_m()), 0.0);
  EXPECT_GT(p.time_s(), 200 / 6.0 + 100 / 2.0);
}

TEST(SpeedProfile, SlowsForCurvature) {
  const Corridor c(route_from_enu({{0, 0, 5, 10}, {100, 0, 5, 10}, {100, 100, 5, 0}}));
  SpeedProfileOptions o;
  o.max_speed_mps = 10;
  const SpeedProfile p(c, o);
  expect_drivable(c, p, o);
  EXPECT_LT(p.speed_at(100), 3.0);  // a right-angle corner
  EXPECT_NEAR(p.speed_at(50), 7.0, 3.0);
}

TEST(SpeedProfile, Race2004FirstLegsAreDrivable) {
  SLEIPNIR_REQUIRE_SHARED_DATA(path, "routes/dgc2004/RDDF.txt");
  auto route = load_rddf(path.string());
  route.waypoints.resize(400);  // ~17 km keeps the probe loop short
  const Corridor c(route);
  SpeedProfileOptions o;
  o.max_speed_mps = 15;
  const SpeedProfile p(c, o);
  expect_drivable(c, p, o);
}

TEST(SpeedProfile, ThreePointCurvature) {
  EXPECT_NEAR(three_point_curvature({1, 0}, {0, 1}, {-1, 0}), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(three_point_curvature({0, 0}, {1, 0}, {2, 0}), 0.0);
  EXPECT_DOUBLE_EQ(three_point_curvature({0, 0}, {0, 0}, {0, 0}), 0.0);
}

}  // namespace
}  // namespace sleipnir::navigation
