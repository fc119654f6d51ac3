#include "sleipnir/control/pure_pursuit.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace sleipnir::control {
namespace {

TEST(PurePursuit, CurvatureOfTheArcThroughTheGoal) {
  EXPECT_DOUBLE_EQ(pursuit_curvature_1pm({5, 0}), 0.0);
  // A goal on a circle of radius R through the origin tangent to x: (R sin a, R (1 - cos a)).
  const double R = 7.0, a = 0.6;
  EXPECT_NEAR(pursuit_curvature_1pm({R * std::sin(a), R * (1 - std::cos(a))}), 1.0 / R, 1e-12);
  EXPECT_NEAR(pursuit_curvature_1pm({R * std::sin(a), -R * (1 - std::cos(a))}), -1.0 / R, 1e-12);
}

TEST(PurePursuit, SteersTowardsTheGoalAndClamps) {
  PursuitOptions o;
  navigation::Pose2D pose{0, 10, 20, M_PI / 2, 3, 0};  // heading north
  // A goal ahead and to the west is to the left.
  EXPECT_GT(pursue(o, pose, {9, 25}), 0.0);
  EXPECT_LT(pursue(o, pose, {11, 25}), 0.0);
  EXPECT_NEAR(pursue(o, pose, {10, 25}), 0.0, 1e-12);
  // Sharply to the side: the angle limit.
  EXPECT_DOUBLE_EQ(pursue(o, pose, {8, 20.5}), o.max_steering_angle_rad);
  // Behind: full lock towards its side.
  EXPECT_DOUBLE_EQ(pursue(o, pose, {12, 15}), -o.max_steering_angle_rad);
}

TEST(PurePursuit, LookaheadGrowsWithSpeedWithinBounds) {
  PursuitOptions o;
  EXPECT_DOUBLE_EQ(lookahead_m(o, 0.0), o.lookahead_min_m);
  EXPECT_GT(lookahead_m(o, 5.0), lookahead_m(o, 2.0));
  EXPECT_DOUBLE_EQ(lookahead_m(o, 100.0), o.lookahead_max_m);
  EXPECT_NEAR(steering_angle_for_curvature_rad(1.0 / 5.0, 1.3), std::atan(1.3 / 5.0), 1e-12);
}

}  // namespace
}  // namespace sleipnir::control
