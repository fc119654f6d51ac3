#include "sleipnir/navigation/vfh.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/units.hpp"
#include "sleipnir/navigation/vfh_speed.hpp"

namespace sleipnir::navigation {
namespace {

using core::deg_to_rad;

TEST(PolarHistogram, SectorsWrapAndEnlargementFollowsAsin) {
  PolarHistogram h(72);
  EXPECT_EQ(h.sector_of(0.0), 0);
  EXPECT_EQ(h.sector_of(deg_to_rad(-2.4)), 0);
  EXPECT_EQ(h.sector_of(deg_to_rad(-2.6)), 71);
  EXPECT_EQ(h.sector_of(deg_to_rad(357.6)), 0);
  EXPECT_EQ(h.sector_distance(1, 70), 3);
  // An obstacle at 2.4 m enlarged by 1.2 m spans asin(0.5) = 30 deg either side: 6 sectors.
  h.add_enlarged({0.0, 2.4, 1.0}, 1.2);
  for (int k = -6; k <= 6; ++k) EXPECT_EQ(h.value((k + 72) % 72), 1.0) << k;
  EXPECT_EQ(h.value(7), 0.0);
  EXPECT_EQ(h.value(64), 0.0);
  // Inside the enlarged disc: half the circle is blocked.
  h.clear();
  h.add_enlarged({std::numbers::pi, 1.0, 1.0}, 1.2);
  EXPECT_EQ(h.value(36 + 18), 1.0);
  EXPECT_EQ(h.value(0), 0.0);
}

// Hysteresis: a sector whose value wanders between the thresholds keeps its state; one threshold
// would flip it on every crossing.
TEST(BinaryHistogram, HysteresisDoesNotFlipFlopOnNoise) {
  PolarHistogram h(8);
  std::vector<unsigned char> hyst, single;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.8);
  int flips_hyst = 0, flips_single = 0;
  unsigned char last_h = 0, last_s = 0;
  // Start blocked: one strong reading.
  for (int k = 0; k < 8; ++k) h.set_known(k, true);
  auto set = [&](double v) {
    h.clear();
    h.add_enlarged({0.0, 100.0, v}, 0.1);
  };
  set(8.0);
  binary_histogram(h, 2.0, 5.0, hyst);
  binary_histogram(h, 3.5, 3.5, single);
  last_h = hyst[0];
  last_s = single[0];
  ASSERT_EQ(last_h, 1);
  for (int i = 0; i < 500; ++i) {
    set(std::clamp(3.5 + noise(rng), 2.05, 4.95));  // noisy, always between the thresholds
    binary_histogram(h, 2.0, 5.0, hyst);
    binary_histogram(h, 3.5, 3.5, single);
    flips_hyst += hyst[0] != last_h;
    flips_single += single[0] != last_s;
    last_h = hyst[0];
    last_s = single[0];
  }
  EXPECT_EQ(flips_hyst, 0);
  EXPECT_GT(flips_single, 100);
  set(1.0);  // clearly free: it does become free
  binary_histogram(h, 2.0, 5.0, hyst);
  EXPECT_EQ(hyst[0], 0);
}

TEST(BinaryHistogram, UnknownSectorsAreBlocked) {
  PolarHistogram h(8);
  h.set_known(3, false);
  std::vector<unsigned char> b;
  binary_histogram(h, 1.0, 2.0, b);
  EXPECT_EQ(b[3], 1);
  EXPECT_EQ(b[2], 0);
}

TEST(MaskedHistogram, ObstacleBesideTheTurningCircleBlocksThatSide) {
  PolarHistogram h(72);
  // Heading east; an obstacle 2 m to the left and 1 m ahead sits in the left turning circle (r = 3 m).
  const std::vector<PolarObstacle> obs = {{std::atan2(2.0, 1.0), std::hypot(2.0, 1.0), 10.0}};
  const auto lim = turning_limits(obs, 0.0, 3.0, 1.0);
  EXPECT_NEAR(lim.left_rad, std::atan2(2.0, 1.0), 1e-9);
  EXPECT_NEAR(lim.right_rad, -std::numbers::pi, 1e-9);
  std::vector<unsigned char> binary(72, 0);
  const auto m = masked_histogram(h, binary, 0.0, lim);
  EXPECT_EQ(m[h.sector_of(deg_to_rad(90))], 1);   // left turn impossible
  EXPECT_EQ(m[h.sector_of(deg_to_rad(-90))], 0);  // right turn free
  EXPECT_EQ(m[0], 0);
  // Far away on the left, the circle is free.
  const auto far = turning_limits({{deg_to_rad(60), 15.0, 10.0}}, 0.0, 3.0, 1.0);
  EXPECT_NEAR(far.left_rad, std::numbers::pi, 1e-9);
}

TEST(Valleys, RunsWrapAroundAndCandidatesFollowUlrich) {
  std::vector<unsigned char> m(72, 1);
  for (int k = 60; k < 72; ++k) m[std::size_t(k)] = 0;  // 12 sectors wrapping into ...
  for (int k = 0; k < 4; ++k) m[std::size_t(k)] = 0;    // ... 4 more: one valley of 16
  for (int k = 20; k < 25; ++k) m[std::size_t(k)] = 0;  // a narrow valley of 5
  const auto v = find_valleys(m);
  ASSERT_EQ(v.size(), 2u);
  const Valley* wide = v[0].width == 16 ? &v[0] : &v[1];
  const Valley* narrow = v[0].width == 16 ? &v[1] : &v[0];
  EXPECT_EQ(wide->start, 60);
  EXPECT_EQ(wide->end(72), 3);
  EXPECT_TRUE(wide->contains(0, 72));
  EXPECT_EQ(narrow->start, 20);
  const auto c = candidate_sectors(v, 72, 1, 8);  // s_max 8: the 16-wide valley is wide
  // Wide: 60 + 4 = 64, 3 - 4 = 71, and the target 1; narrow: its centre 22.
  EXPECT_NE(std::find(c.begin(), c.end(), 64), c.end());
  EXPECT_NE(std::find(c.begin(), c.end(), 71), c.end());
  EXPECT_NE(std::find(c.begin(), c.end(), 1), c.end());
  EXPECT_NE(std::find(c.begin(), c.end(), 22), c.end());
  EXPECT_TRUE(find_valleys(std::vector<unsigned char>(72, 1)).empty());
  ASSERT_EQ(find_valleys(std::vector<unsigned char>(72, 0)).size(), 1u);
}

TEST(VfhCost, TargetDominatesAndWeightsAreValidated) {
  VfhOptions o;
  // Equal sector distances: the target term weighs mu1, the others mu2 and mu3.
  EXPECT_DOUBLE_EQ(vfh_cost(10, 12, 10, 10, 72, o), 5.0 * 2);
  EXPECT_DOUBLE_EQ(vfh_cost(10, 10, 12, 14, 72, o), 2.0 * 2 + 2.0 * 4);
  EXPECT_DOUBLE_EQ(vfh_cost(1, 71, 1, 1, 72, o), 5.0 * 2);  // the short way round
  o.mu_target = 3.0;
  EXPECT_THROW(o.validate(), core::InputError);
}

TEST(VfhPlus, FreeSpaceGoesToTargetAndObstacleIsAvoided) {
  VfhPlus vfh;
  PolarHistogram h(72);
  auto r = vfh.step({}, h, deg_to_rad(20), 0.0, 2.0);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.direction_rad, deg_to_rad(20), 1e-9);
  EXPECT_TRUE(std::isinf(r.obstacle_distance_m));
  // A wall of obstacles straight ahead at 4 m, y from -1 to 1: the target (0 deg) is blocked.
  std::vector<PolarObstacle> wall;
  for (double y = -1.0; y <= 1.0; y += 0.25) wall.push_back({std::atan2(y, 4.0), std::hypot(4.0, y), 8.0});
  vfh.reset();
  r = vfh.step(wall, h, 0.0, 0.0, 2.0);
  ASSERT_TRUE(r.found);
  const double enlarged = std::atan2(1.0, 4.0) + std::asin(1.2 / std::hypot(4.0, 1.0));
  // A wide valley's candidate lies s_max / 2 inside its border.
  const double half_smax = 0.5 * vfh.options().wide_valley_rad;
  EXPECT_GT(std::abs(r.direction_rad), enlarged);
  EXPECT_LT(std::abs(r.direction_rad), enlarged + half_smax + deg_to_rad(5));
}

TEST(VfhSpeed, LawsAreMonotoneAndStopAtStandoff) {
  VfhSpeedOptions o;
  EXPECT_DOUBLE_EQ(speed_for_obstacle_distance(o.standoff_m, o), 0.0);
  EXPECT_NEAR(speed_for_obstacle_distance(o.standoff_m + 3.0, o), std::sqrt(2 * o.brake_decel_mps2 * 3.0), 1e-12);
  EXPECT_TRUE(std::isinf(speed_for_turn(0.0, o)));
  EXPECT_GT(speed_for_turn(0.1, o), speed_for_turn(0.5, o));
  // 90 degrees over 6 m: curvature 1/3 per m, sqrt(2 * 3).
  EXPECT_NEAR(speed_for_turn(std::numbers::pi / 2, o), std::sqrt(6.0), 1e-9);
  EXPECT_DOUBLE_EQ(speed_for_valley(10.0, 0.35, o), o.max_speed_mps);
  EXPECT_DOUBLE_EQ(speed_for_valley(0.0, 0.35, o), o.max_speed_mps * o.narrow_valley_fraction);
}

}  // namespace
}  // namespace sleipnir::navigation
