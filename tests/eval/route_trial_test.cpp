#include "sleipnir/eval/route_trial.hpp"

#include <gtest/gtest.h>

#include "sleipnir/core/paths.hpp"
#include "sleipnir/navigation/route_section.hpp"
#include "test_data.hpp"

namespace sleipnir::eval {
namespace {

using namespace sleipnir::sim;

RouteTrialResult drive(const navigation::Corridor& c, RouteTrialOptions t = {}) {
  navigation::SpeedProfileOptions sp;
  const navigation::SpeedProfile profile(c, sp);
  return run_route_trial(c, profile, control::RouteFollowerOptions{}, VehicleModelOptions{}, t);
}

navigation::Corridor site_visit() {
  return navigation::Corridor(navigation::load_rddf((sleipnir::testing::project_root() / "routes/site_visit.rddf").string()));
}

TEST(RouteTrial, SiteVisitCourseCompletesInsideTheCorridor) {
  const auto c = site_visit();
  const auto r = drive(c);
  EXPECT_TRUE(r.summary.completed) << r.summary.stop_reason;
  EXPECT_EQ(r.summary.corridor_exits, 0);
  EXPECT_LT(r.summary.max_abs_lateral_offset_m, 0.5);
  EXPECT_GT(r.summary.min_boundary_distance_m, 2.0);
  EXPECT_GT(r.summary.mean_speed_mps, 3.0);
  EXPECT_NEAR(r.summary.distance_m, c.length_m(), 5.0);
  // The finish: stopped within the tolerance of the last waypoint.
  const auto& end = r.track.back();
  EXPECT_LT((Eigen::Vector2d(end.east_m, end.north_m) - c.waypoint_enu(c.route().waypoints.size() - 1)).norm(), 3.0);
}

TEST(RouteTrial, RecoversFromAnOffsetStart) {
  const auto c = site_visit();
  RouteTrialOptions t;
  t.start_lateral_offset_m = 2.0;
  t.start_heading_error_rad = 0.4;
  const auto r = drive(c, t);
  EXPECT_TRUE(r.summary.completed);
  EXPECT_EQ(r.summary.corridor_exits, 0);
  // Back on the line after the first 30 m.
  double worst_after = 0;
  for (const auto& s : r.track) {
    if (s.station_m > 30) worst_after = std::max(worst_after, std::abs(s.lateral_offset_m));
  }
  EXPECT_LT(worst_after, 0.5);
}

TEST(RouteTrial, SameInputSameResult) {
  const auto c = site_visit();
  const auto a = drive(c), b = drive(c);
  EXPECT_EQ(a.summary.to_json(), b.summary.to_json());
  ASSERT_EQ(a.track.size(), b.track.size());
  EXPECT_EQ(a.track.back().east_m, b.track.back().east_m);
}

TEST(RouteTrial, First5kmOfRace2004StayInsideTheCorridor) {
  SLEIPNIR_REQUIRE_SHARED_DATA(path, "routes/dgc2004/RDDF.txt");
  const navigation::Corridor full(navigation::load_rddf(path.string()));
  const navigation::Corridor c(navigation::route_section(full, 0.0, 5000.0));
  EXPECT_NEAR(c.length_m(), 5000.0, 1e-3);
  const auto r = drive(c);
  EXPECT_TRUE(r.summary.completed) << r.summary.stop_reason;
  EXPECT_EQ(r.summary.corridor_exits, 0);
  // Checked against the full route's corridor too, not only the section's.
  for (std::size_t i = 0; i < r.track.size(); i += 10) {
    const auto& s = r.track[i];
    const Eigen::Vector2d p = full.to_enu(c.to_geodetic({s.east_m, s.north_m}).latitude_deg,
                                          c.to_geodetic({s.east_m, s.north_m}).longitude_deg);
    ASSERT_TRUE(full.query_near_station(p, 0.0, 5100.0).inside) << "at t = " << s.t_s;
  }
}

}  // namespace
}  // namespace sleipnir::eval
