#include "sleipnir/eval/site_visit.hpp"

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/eval/trial_report.hpp"
#include "test_data.hpp"

namespace sleipnir::eval {
namespace {

using namespace sleipnir::sim;

navigation::Corridor site_visit_course() {
  return navigation::Corridor(navigation::load_rddf((sleipnir::testing::project_root() / "routes/site_visit.rddf").string()));
}

TEST(SiteVisit, CansAreInsideTheCorridorApartAndPassable) {
  const auto c = site_visit_course();
  ObstaclePlacementOptions o;
  o.cans = 2;
  for (std::uint32_t seed = 1; seed <= 50; ++seed) {
    const auto cans = place_cans(c, o, seed);
    ASSERT_EQ(cans.size(), 2u);
    double stations[2];
    for (int i = 0; i < 2; ++i) {
      const auto q = c.query({cans[i].east_m, cans[i].north_m});
      EXPECT_GE(q.boundary_distance_m, cans[i].radius_m + o.edge_margin_m - 1e-9) << "seed " << seed;
      // The wider side leaves room for the vehicle.
      EXPECT_GE(c.half_width_m(q.segment) + std::abs(q.lateral_offset_m) - cans[i].radius_m, o.min_gap_m);
      EXPECT_GE(q.station_m, o.first_station_m - 1e-6);
      EXPECT_LE(q.station_m, c.length_m() - o.last_margin_m + 1e-6);
      stations[i] = q.station_m;
    }
    EXPECT_GE(std::abs(stations[1] - stations[0]), o.min_separation_m - 1e-6);
  }
  // Deterministic for a seed, different across seeds.
  EXPECT_EQ(place_cans(c, o, 7)[0].east_m, place_cans(c, o, 7)[0].east_m);
  EXPECT_NE(place_cans(c, o, 7)[0].east_m, place_cans(c, o, 8)[0].east_m);
}

TEST(SiteVisit, TooManyCansForTheRouteIsRefused) {
  const auto c = site_visit_course();
  ObstaclePlacementOptions o;
  o.cans = 10;
  EXPECT_THROW(place_cans(c, o, 1), core::InputError);
}

TEST(SiteVisit, FootprintClearance) {
  FootprintOptions f;  // rear 0.35, front 1.65, half width 0.6
  const Obstacle can = trash_can(5.0, 0.0);
  // Heading east from the origin: the front is at x = 1.65, the can's edge at 4.7.
  EXPECT_NEAR(footprint_clearance_m(f, 0, 0, 0, can), 5.0 - 1.65 - can.radius_m, 1e-12);
  // Beside the vehicle.
  EXPECT_NEAR(footprint_clearance_m(f, 5.0, -2.0, 0, can), 2.0 - 0.6 - can.radius_m, 1e-12);
  // Overlap.
  EXPECT_LT(footprint_clearance_m(f, 4.0, 0.0, 0, can), 0.0);
  // Heading north: the can to the east is beside.
  EXPECT_NEAR(footprint_clearance_m(f, 0, 0, M_PI / 2, trash_can(2.0, 1.0)), 2.0 - 0.6 - can.radius_m, 1e-9);
}

// The whole stack in the loop on a small camera: GPS bytes, CAN frames, rendered frames.
SiteVisitOptions small_camera() {
  SiteVisitOptions o;
  o.camera_scale = 0.25;  // 320 x 256
  o.raw_frame.enabled = false;  // the ideal views: no chessboard is found at 320 x 256 (raw_frame_test.cpp, at 640 x 512)
  o.camera_rate_hz = 5.0;
  return o;
}

TEST(SiteVisit, NoObstaclesCompletesThroughGpsAndCan) {
  const auto c = site_visit_course();
  const navigation::SpeedProfile profile(c, {});
  auto o = small_camera();
  o.autopilot.perception = control::Perception::kNone;
  const auto r = run_site_visit(c, profile, {}, o, 3);
  EXPECT_TRUE(r.summary.route.completed) << r.summary.route.stop_reason;
  EXPECT_EQ(r.summary.route.corridor_exits, 0);
  EXPECT_LT(r.summary.route.max_abs_lateral_offset_m, 0.8);
  EXPECT_LT(r.summary.max_position_error_m, 1.0);
  EXPECT_GT(r.summary.route.mean_speed_mps, 2.5);
}

TEST(SiteVisit, SameSeedSameTrial) {
  const auto c = site_visit_course();
  const navigation::SpeedProfile profile(c, {});
  auto o = small_camera();
  o.autopilot.perception = control::Perception::kNone;
  o.gps.position_noise_m = 0.3;
  const auto a = run_site_visit(c, profile, {}, o, 5), b = run_site_visit(c, profile, {}, o, 5);
  EXPECT_TRUE(a.summary.route.completed);
  EXPECT_EQ(a.summary.route.time_s, b.summary.route.time_s);
  ASSERT_EQ(a.track.size(), b.track.size());
  EXPECT_EQ(a.track.back().truth.east_m, b.track.back().truth.east_m);
  const auto other = run_site_visit(c, profile, {}, o, 6);
  EXPECT_NE(other.track.back().est_east_m, a.track.back().est_east_m);  // another seed, other noise
}

// The whole stack with the camera: a can on the centreline ahead is seen, avoided and passed.
TEST(SiteVisit, DenseStereoSeesAndAvoidsACanOnTheCentreline) {
  const auto c = site_visit_course();
  const navigation::SpeedProfile profile(c, {});
  auto o = small_camera();
  o.camera_rate_hz = 10.0;
  o.autopilot.perception = control::Perception::kDense;
  const Eigen::Vector2d at = c.point_at_station(40.0);
  const std::vector<Obstacle> cans{trash_can(at.x(), at.y())};
  o.time_limit_s = 20.0;  // far enough past the can (station 40 m) at about 3.5 m/s
  const auto r = run_site_visit(c, profile, cans, o, 1);
  EXPECT_EQ(r.summary.collisions, 0);
  EXPECT_GT(r.summary.min_clearance_m, 0.3);
  EXPECT_EQ(r.summary.route.corridor_exits, 0);
  EXPECT_GT(r.track.back().truth.station_m, 50.0) << "did not get past the can";
  // It swerved: somewhere near the can the vehicle was well off the centreline.
  double max_offset = 0.0;
  for (const auto& t : r.track)
    if (std::abs(t.truth.station_m - 40.0) < 3.0) max_offset = std::max(max_offset, std::abs(t.truth.lateral_offset_m));
  EXPECT_GT(max_offset, 0.8);
  EXPECT_GT(r.summary.frames, 100);
  // The closest approach was kept for the report, with the stack's own disparity image.
  EXPECT_GE(r.closest.t_s, 0.0);
  EXPECT_FALSE(r.closest.disparity.disparity.empty());
}

TEST(SiteVisit, SameSeedSameTrialWithPerception) {
  const auto c = site_visit_course();
  const navigation::SpeedProfile profile(c, {});
  auto o = small_camera();
  o.autopilot.perception = control::Perception::kDense;
  o.time_limit_s = 12.0;
  const auto cans = place_cans(c, o.obstacles, 4);
  const auto a = run_site_visit(c, profile, cans, o, 4), b = run_site_visit(c, profile, cans, o, 4);
  EXPECT_GT(a.summary.frames, 0);
  // Everything but the one wall-clock figure (perception time per frame) is the same.
  auto ja = a.summary.to_json(), jb = b.summary.to_json();
  ja.erase("perception_ms_mean");
  jb.erase("perception_ms_mean");
  EXPECT_EQ(ja.dump(), jb.dump());
  ASSERT_EQ(a.track.size(), b.track.size());
  for (std::size_t i = 0; i < a.track.size(); ++i) {
    ASSERT_EQ(a.track[i].truth.east_m, b.track[i].truth.east_m) << i;
    ASSERT_EQ(a.track[i].reason, b.track[i].reason) << i;
  }
}

}  // namespace
}  // namespace sleipnir::eval
