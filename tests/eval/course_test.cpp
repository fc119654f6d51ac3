// Harder site-visit courses (eval/course.hpp): the paper's course unchanged, the harder course's
// placements deterministic for a seed, inside the corridor and passable, its shadows across the
// route, its flat rocks driven over without a collision, and its options checked by name.

#include "sleipnir/eval/course.hpp"

#include <algorithm>
#include <map>
#include <numbers>

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/eval/site_visit.hpp"
#include "sleipnir/sim/faults.hpp"
#include "sleipnir/navigation/route_section.hpp"
#include "test_data.hpp"

namespace sleipnir::eval {
namespace {

navigation::Corridor site_visit_course() {
  return navigation::Corridor(navigation::load_rddf((sleipnir::testing::project_root() / "routes/site_visit.rddf").string()));
}

SiteVisitOptions hard() {
  SiteVisitOptions o;
  apply_course_preset("hard", o, "test");
  return o;
}

bool same(const sim::Obstacle& a, const sim::Obstacle& b) {
  return a.kind == b.kind && a.east_m == b.east_m && a.north_m == b.north_m && a.radius_m == b.radius_m &&
         a.height_m == b.height_m && a.albedo == b.albedo && a.traversable == b.traversable;
}

std::string what(std::uint32_t seed, const sim::Obstacle& o) {
  return "seed " + std::to_string(seed) + " " + sim::to_string(o.kind) + " at (" + std::to_string(o.east_m) + ", " +
         std::to_string(o.north_m) + ")";
}

TEST(Course, ThePapersCourseIsTheCansAloneUnderTheConfiguredWorld) {
  const auto c = site_visit_course();
  const SiteVisitOptions o;
  EXPECT_TRUE(o.course.is_paper());
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const auto scene = site_visit_scene(c, o, seed);
    const auto cans = place_cans(c, o.obstacles, seed);
    ASSERT_EQ(scene.obstacles.size(), cans.size());
    for (std::size_t i = 0; i < cans.size(); ++i) EXPECT_TRUE(same(scene.obstacles[i], cans[i])) << seed;
    EXPECT_EQ(scene.world.sun_azimuth_rad, o.world.sun_azimuth_rad);
    EXPECT_EQ(scene.world.sun_elevation_rad, o.world.sun_elevation_rad);
    EXPECT_EQ(scene.world.terrain.albedo, o.world.terrain.albedo);
    EXPECT_EQ(scene.world.terrain.texture_contrast, o.world.terrain.texture_contrast);
    EXPECT_EQ(scene.world.terrain.undulation_m, o.world.terrain.undulation_m);
  }
  SiteVisitOptions p = hard();
  apply_course_preset("paper", p, "test");
  EXPECT_TRUE(p.course.is_paper());
}

TEST(Course, HarderCourseIsTheSameForASeedAndKeepsTheSeedsCans) {
  const auto c = site_visit_course();
  const auto o = hard();
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const auto a = site_visit_scene(c, o, seed), b = site_visit_scene(c, o, seed);
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
    for (std::size_t i = 0; i < a.obstacles.size(); ++i) EXPECT_TRUE(same(a.obstacles[i], b.obstacles[i])) << seed;
    EXPECT_EQ(a.world.sun_azimuth_rad, b.world.sun_azimuth_rad);
    EXPECT_EQ(a.world.terrain.texture_contrast, b.world.terrain.texture_contrast);
    // Its own stream: the cans stand where the paper's course puts them (only their colour is drawn).
    const auto cans = place_cans(c, o.obstacles, seed);
    for (std::size_t i = 0; i < cans.size(); ++i) {
      EXPECT_EQ(a.obstacles[i].kind, sim::ObstacleKind::kTrashCan);
      EXPECT_EQ(a.obstacles[i].east_m, cans[i].east_m) << seed;
      EXPECT_EQ(a.obstacles[i].north_m, cans[i].north_m) << seed;
      EXPECT_GE(a.obstacles[i].albedo, o.course.can_albedo_min);
      EXPECT_LE(a.obstacles[i].albedo, o.course.can_albedo_max);
    }
    EXPECT_GE(a.world.sun_elevation_rad, o.course.sun_elevation_min_rad);
    EXPECT_LE(a.world.sun_elevation_rad, o.course.sun_elevation_max_rad);
    EXPECT_GE(a.world.terrain.texture_contrast, o.course.ground_contrast_min);
    EXPECT_LE(a.world.terrain.texture_contrast, o.course.ground_contrast_max);
  }
  const auto s7 = site_visit_scene(c, o, 7), s8 = site_visit_scene(c, o, 8);
  EXPECT_NE(s7.world.sun_azimuth_rad, s8.world.sun_azimuth_rad);
  EXPECT_NE(s7.obstacles.back().east_m, s8.obstacles.back().east_m);
}

// Inside the corridor, every station's obstacles leave an opening the vehicle fits: a lone rock,
// post or can the min_gap_m rule, the gate its gap (and its fence nothing the vehicle fits through).
TEST(Course, HarderCoursePlacementsAreInsideSpacedAndPassable) {
  const auto c = site_visit_course();
  const auto o = hard();
  const double vehicle_width = 2.0 * o.footprint.half_width_m;
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    const auto scene = site_visit_scene(c, o, seed);
    int flat = 0, poles = 0;
    std::map<double, std::size_t> segment;  // each solid's segment, by station
    std::map<double, double> inside_by;     // and how far inside the corridor it stands
    std::vector<std::pair<double, std::vector<std::pair<double, double>>>> stations;  // station, (offset, radius)
    for (const auto& ob : scene.obstacles) {
      const auto q = c.query({ob.east_m, ob.north_m});
      if (ob.traversable) {
        ++flat;
        EXPECT_EQ(ob.height_m, o.course.flat_rock_height_m);
        EXPECT_GE(q.boundary_distance_m, ob.radius_m + o.obstacles.edge_margin_m - 1e-6) << what(seed, ob);
        continue;
      }
      if (!q.inside) {  // a shade pole, or the fence's last posts past the corridor's edge
        if (ob.height_m > 2.0) {
          ++poles;
          EXPECT_LT(q.boundary_distance_m, -1.0) << what(seed, ob);
        }
        continue;
      }
      auto it = std::find_if(stations.begin(), stations.end(), [&](const auto& s) { return std::abs(s.first - q.station_m) < 0.3; });
      if (it == stations.end()) {
        stations.push_back({q.station_m, {}});
        it = stations.end() - 1;
      }
      it->second.push_back({q.lateral_offset_m, ob.radius_m});
      segment[q.station_m] = q.segment;
      inside_by[q.station_m] = q.boundary_distance_m - ob.radius_m;
    }
    EXPECT_EQ(flat, o.course.flat_rocks) << seed;
    EXPECT_EQ(poles, o.course.shade_poles) << seed;

    // cans + rocks + posts + the gate, each at its own station, spacing_m apart.
    ASSERT_EQ(int(stations.size()), o.obstacles.cans + o.course.rocks + o.course.posts + 1) << seed;
    std::sort(stations.begin(), stations.end());
    int gates = 0;
    for (std::size_t k = 0; k < stations.size(); ++k) {
      if (k > 0) {
        // Spaced along the centreline; a solid beside a turn projects up to ~0.5 m off its station.
        EXPECT_GE(stations[k].first - stations[k - 1].first, o.course.spacing_m - 0.5) << seed;
      }
      const double half = c.half_width_m(segment.at(stations[k].first));
      auto solids = stations[k].second;
      std::sort(solids.begin(), solids.end());
      // Openings from the right edge (-half) to the left edge (+half) between the solids' surfaces.
      std::vector<double> openings;
      double from = -half;
      for (const auto& [off, r] : solids) {
        openings.push_back(off - r - from);
        from = off + r;
      }
      openings.push_back(half - from);
      const double widest = *std::max_element(openings.begin(), openings.end());
      if (solids.size() == 1) {  // a lone can, rock or post: inside by the edge margin, passable
        EXPECT_GE(inside_by.at(stations[k].first), o.obstacles.edge_margin_m - 1e-6) << "seed " << seed << " station " << stations[k].first;
        EXPECT_GE(widest, o.obstacles.min_gap_m - 1e-6) << "seed " << seed << " station " << stations[k].first;
      } else {
        ++gates;
        EXPECT_NEAR(widest, o.course.gate_gap_m, 1e-6) << seed;
        int fits = 0;
        for (double g : openings) fits += g >= vehicle_width ? 1 : 0;
        EXPECT_EQ(fits, 1) << "seed " << seed << ": the vehicle must pass through the gate";
      }
    }
    EXPECT_EQ(gates, 1) << seed;
  }
}

// The vegetation course: bands of grass across the whole corridor on straight stretches, bushes
// inside it passable as the cans are, everything spaced along the route.
TEST(Course, VegetationCoursePlacementsSpanTheCorridorOrLeaveAWay) {
  const auto c = site_visit_course();
  SiteVisitOptions o;
  apply_course_preset("vegetation", o, "test");
  EXPECT_FALSE(o.course.is_paper());
  EXPECT_EQ(o.world.terrain.undulation_m, SiteVisitOptions{}.world.terrain.undulation_m);  // the paper's ground
  EXPECT_EQ(o.stand_limit_s, 30.0);  // a stand before the grass ends the trial, not the time limit
  for (std::uint32_t seed = 1; seed <= 30; ++seed) {
    const auto scene = site_visit_scene(c, o, seed);
    int grass = 0, bushes = 0;
    std::vector<double> stations;
    for (const auto& ob : scene.obstacles) {
      const auto q = c.query({ob.east_m, ob.north_m});
      stations.push_back(q.station_m);
      if (ob.kind == sim::ObstacleKind::kGrass) {
        // Across the whole corridor on a straight stretch: its length runs across the route and
        // reaches past both edges; the vehicle drives through it.
        ++grass;
        EXPECT_TRUE(ob.traversable);
        EXPECT_NEAR(q.lateral_offset_m, 0.0, 1e-6) << what(seed, ob);
        const double half = c.half_width_m(q.segment);
        EXPECT_GE(ob.length_m, 2.0 * half + 1.0) << what(seed, ob);
        EXPECT_NEAR(std::cos(ob.yaw_rad - c.heading_at_station_rad(q.station_m)), 0.0, 1e-9) << what(seed, ob);
        EXPECT_GE(ob.width_m, o.course.grass_depth_min_m);
        EXPECT_LE(ob.width_m, o.course.grass_depth_max_m);
        EXPECT_GE(ob.height_m, o.course.grass_height_min_m);
        EXPECT_LE(ob.height_m, o.course.grass_height_max_m);
        for (const double side : {-1.0, 1.0}) {  // the band's corners either side are still on this segment
          const auto e = c.query(c.point_at_station(q.station_m + side * 0.5 * ob.width_m));
          EXPECT_EQ(e.segment, q.segment) << what(seed, ob);
        }
        continue;
      }
      if (ob.kind == sim::ObstacleKind::kBush) {
        ++bushes;
        EXPECT_FALSE(ob.traversable);
        EXPECT_GE(ob.radius_m, 0.3);
        EXPECT_LE(ob.radius_m, 0.6);
        EXPECT_GE(ob.height_m, 0.6);
        EXPECT_LE(ob.height_m, 1.2);
        EXPECT_GE(q.boundary_distance_m - ob.radius_m, o.obstacles.edge_margin_m - 1e-6) << what(seed, ob);
        const double half = c.half_width_m(q.segment);
        const double widest = std::max(half - (q.lateral_offset_m + ob.radius_m), (q.lateral_offset_m - ob.radius_m) + half);
        EXPECT_GE(widest, o.obstacles.min_gap_m - 1e-6) << what(seed, ob);
      }
    }
    EXPECT_EQ(grass, o.course.grass_bands) << seed;
    EXPECT_EQ(bushes, o.course.bushes) << seed;
    ASSERT_EQ(int(stations.size()), o.obstacles.cans + o.course.grass_bands + o.course.bushes) << seed;
    std::sort(stations.begin(), stations.end());
    for (std::size_t k = 1; k < stations.size(); ++k) EXPECT_GE(stations[k] - stations[k - 1], o.course.spacing_m - 0.5) << seed;
  }
}

// A shade pole's shadow falls into the corridor (an obstacle that is not one).
TEST(Course, ShadePolesCastTheirShadowsAcrossTheRoute) {
  const auto c = site_visit_course();
  auto o = hard();
  o.course.rocks = o.course.posts = o.course.flat_rocks = 0;
  o.course.gate = false;
  o.obstacles.cans = 0;
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    const auto scene = site_visit_scene(c, o, seed);
    const sim::World world(scene.world, scene.obstacles);
    const Eigen::Vector3d sun = world.sun_direction();
    const Eigen::Vector2d away = -Eigen::Vector2d(sun.x(), sun.y()).normalized();
    ASSERT_EQ(int(scene.obstacles.size()), o.course.shade_poles);
    for (const auto& pole : scene.obstacles) {
      const double across = std::abs(away.dot(Eigen::Vector2d(-std::sin(c.heading_at_station_rad(c.query({pole.east_m, pole.north_m}).station_m)),
                                                              std::cos(c.heading_at_station_rad(c.query({pole.east_m, pole.north_m}).station_m)))));
      if (across < 0.3) continue;  // the sun along the route: the shadow runs beside it
      bool shaded_inside = false;
      for (double t = 0.0; t < 40.0 && !shaded_inside; t += 0.05) {
        const Eigen::Vector2d p = Eigen::Vector2d(pole.east_m, pole.north_m) + t * away;
        shaded_inside = c.query(p).inside && world.ground_sunlight(p.x(), p.y()) < 0.5;
      }
      EXPECT_TRUE(shaded_inside) << what(seed, pole) << " sun elevation " << scene.world.sun_elevation_rad;
    }
  }
}

// Driving over a flat rock is no collision; the same rock as a solid is one.
TEST(Course, ATraversableRockIsNoCollision) {
  const navigation::Corridor c(navigation::route_section(site_visit_course(), 0.0, 25.0));
  const navigation::SpeedProfile profile(c, {});
  SiteVisitOptions o;
  o.camera_scale = 0.25;
  o.autopilot.perception = control::Perception::kNone;  // it drives the centreline over the rock
  const Eigen::Vector2d p = c.point_at_station(12.0);
  auto flat = sim::rock(p.x(), p.y(), 0.4, 0.08);
  flat.traversable = true;
  const auto over = run_site_visit(c, profile, {flat}, o, 3);
  EXPECT_TRUE(over.summary.route.completed) << over.summary.route.stop_reason;
  EXPECT_EQ(over.summary.collisions, 0);
  EXPECT_TRUE(over.summary.succeeded());
  EXPECT_EQ(over.summary.to_json()["obstacles"][0]["traversable"], true);
  flat.traversable = false;
  const auto into = run_site_visit(c, profile, {flat}, o, 3);
  EXPECT_EQ(into.summary.collisions, 1);
  // The paper's course writes the summary's keys it always did.
  EXPECT_FALSE(into.summary.to_json().contains("course"));
  EXPECT_FALSE(into.summary.to_json()["obstacles"][0].contains("traversable"));
}

// Tall grass across the whole corridor is driven through: no collision, no clearance.
TEST(Course, ABandOfTallGrassIsDrivenThroughWithoutACollision) {
  const navigation::Corridor c(navigation::route_section(site_visit_course(), 0.0, 25.0));
  const navigation::SpeedProfile profile(c, {});
  SiteVisitOptions o;
  o.camera_scale = 0.25;
  o.course.grass_bands = 1;  // a harder course's summary (the band is given below)
  o.autopilot.perception = control::Perception::kNone;  // it drives the centreline through the grass
  const Eigen::Vector2d p = c.point_at_station(12.0);
  const double half = c.half_width_m(c.segment_at_station(12.0));
  const auto band = sim::grass(p.x(), p.y(), 2.0 * half + 2.0, 3.0, 0.5, c.heading_at_station_rad(12.0) + std::numbers::pi / 2);
  const auto r = run_site_visit(c, profile, {band}, o, 3);
  EXPECT_TRUE(r.summary.route.completed) << r.summary.route.stop_reason;
  EXPECT_EQ(r.summary.collisions, 0);
  EXPECT_TRUE(r.summary.succeeded());
  const auto j = r.summary.to_json();
  EXPECT_EQ(j["obstacles"][0]["kind"], "grass");
  EXPECT_EQ(j["obstacles"][0]["traversable"], true);
  EXPECT_DOUBLE_EQ(j["obstacles"][0]["width_m"].get<double>(), 3.0);
  EXPECT_FALSE(j["course"].contains("stood_before"));  // it finished
}

// A wall across the whole corridor stops the vehicle for good: the trial ends at the stand limit,
// not the time limit, and its file says before what it stood.
TEST(Course, ATrialThatEndsStandingNamesWhatItStoodBefore) {
  const navigation::Corridor c(navigation::route_section(site_visit_course(), 0.0, 30.0));
  const navigation::SpeedProfile profile(c, {});
  SiteVisitOptions o;
  o.camera_scale = 0.25;
  o.course.grass_bands = 1;
  o.raw_frame.enabled = false;  // the ideal views: no chessboard is found at 320 x 256
  o.time_limit_s = 120.0;
  o.stand_limit_s = 5.0;
  const Eigen::Vector2d p = c.point_at_station(18.0);
  const double half = c.half_width_m(c.segment_at_station(18.0));
  const auto wall = sim::box(p.x(), p.y(), 2.0 * half + 4.0, 0.4, 1.2, c.heading_at_station_rad(18.0) + std::numbers::pi / 2);
  const auto r = run_site_visit(c, profile, {wall}, o, 3);
  EXPECT_FALSE(r.summary.route.completed);
  EXPECT_EQ(r.summary.route.stop_reason, "stood 5 s");
  EXPECT_LT(r.summary.route.time_s, 40.0);  // 30 m at most, and the stand
  EXPECT_GE(r.summary.standing_s, 5.0);
  EXPECT_EQ(r.summary.collisions, 0);
  const auto j = r.summary.to_json();
  ASSERT_TRUE(j["course"].contains("stood_before")) << j["course"].dump();
  const auto& sb = j["course"]["stood_before"];
  EXPECT_EQ(sb["kind"], "box");
  EXPECT_EQ(sb["obstacle"], 0);
  EXPECT_GT(sb["distance_m"].get<double>(), 0.3);
  EXPECT_LT(sb["distance_m"].get<double>(), 12.0);
  EXPECT_DOUBLE_EQ(sb["height_m"].get<double>(), 1.2);
}

// A stand the supervisor holds for an injected fault (an e-stop PAUSE until its RUN) is no stand
// before a wall: the stand limit waits for the fault to end.
TEST(Course, TheStandLimitWaitsOutAnInjectedFault) {
  const navigation::Corridor c(navigation::route_section(site_visit_course(), 0.0, 40.0));
  const navigation::SpeedProfile profile(c, {});
  SiteVisitOptions o;
  o.camera_scale = 0.25;
  o.autopilot.perception = control::Perception::kNone;
  o.stand_limit_s = 3.0;
  o.faults = sim::FaultSchedule::parse("estop_pause@4,estop_run@14", "test");  // 10 s paused
  const auto r = run_site_visit(c, profile, {}, o, 3);
  EXPECT_TRUE(r.summary.route.completed) << r.summary.route.stop_reason;
  EXPECT_GE(r.summary.standing_s, 5.0);  // it did stand, longer than the limit
}

TEST(Course, OptionsTheRangesCannotCheckAreRefusedByName) {
  struct Case {
    const char* says;
    void (*set)(SiteVisitOptions&);
  } cases[] = {
      {"sim.site_visit.course.sun_elevation_min_rad", [](SiteVisitOptions& o) { o.course.sun_elevation_min_rad = 1.3; }},
      {"sim.site_visit.course.ground_contrast_min", [](SiteVisitOptions& o) { o.course.ground_contrast_min = 0.5; }},
      {"sim.site_visit.course.can_albedo_min", [](SiteVisitOptions& o) { o.course.can_albedo_min = 0.7; }},
      {"sim.site_visit.course.gate_gap_m", [](SiteVisitOptions& o) { o.course.gate_gap_m = 1.5; }},
      {"sim.site_visit.course.rocks", [](SiteVisitOptions& o) { o.course.rocks = 21; }},
      {"sim.site_visit.course.grass_height_min_m", [](SiteVisitOptions& o) { o.course.grass_height_min_m = 0.9; }},
      {"sim.site_visit.course.grass_depth_min_m", [](SiteVisitOptions& o) { o.course.grass_depth_min_m = 5.0; }},
      {"sim.site_visit.course.grass_bands", [](SiteVisitOptions& o) { o.course.grass_bands = 11; }},
      {"sim.site_visit.course.bushes", [](SiteVisitOptions& o) { o.course.bushes = 21; }},
      {"sim.site_visit.course", [](SiteVisitOptions& o) { o.course.rocks = 20; }},  // no room on 214 m
  };
  const auto c = site_visit_course();
  for (const auto& k : cases) {
    auto o = hard();
    k.set(o);
    try {
      (void)site_visit_scene(c, o, 1);
      ADD_FAILURE() << k.says << ": accepted";
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(k.says), std::string::npos) << e.what();
    }
  }
  SiteVisitOptions o;
  EXPECT_THROW(apply_course_preset("harder", o, "--course"), core::InputError);
}

}  // namespace
}  // namespace sleipnir::eval
