// The route follower steering by the heading selector's guidance.
#include "sleipnir/control/route_follower.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "../navigation/route_fixtures.hpp"

namespace sleipnir::control {
namespace {

// A kinematic bicycle on an OMPL-like path: a left-hand circle of radius 4 m (the planner's
// turning radius) through the origin, centre (0, 4), driven at 2.4 m/s (the selector's speed on a
// path) with the guidance the heading selector gives on a path: the heading towards the carrot
// 1.5 m along the path from its nearest point, and (when `with_distance`) the carrot's distance.
// Returns the largest distance from the circle over 2.5 s, about a third of the way round.
double follow_circle(bool with_distance) {
  using navigation::testing::route_from_enu;
  const navigation::Corridor corridor(route_from_enu({{-50.0, 0.0, 20.0, 5.0}, {50.0, 0.0, 20.0, 5.0}}));
  const navigation::SpeedProfile profile(corridor, {});
  RouteFollower follower(corridor, profile);
  const double radius = 4.0, carrot_m = 1.5, speed = 2.4, dt = 0.05;
  const Eigen::Vector2d centre(0.0, radius);
  navigation::Pose2D pose;
  pose.speed_mps = speed;
  navigation::TruthLocalization truth;
  double worst = 0.0;
  for (int k = 0; k * dt < 2.5; ++k) {
    pose.t_s = k * dt;
    truth.set(pose);
    const Eigen::Vector2d p(pose.east_m, pose.north_m);
    const double nearest = std::atan2(p.x() - centre.x(), centre.y() - p.y());  // angle round the circle
    const double a = nearest + carrot_m / radius;
    const Eigen::Vector2d carrot = centre + radius * Eigen::Vector2d(std::sin(a), -std::cos(a));
    Guidance g{std::atan2(carrot.y() - p.y(), carrot.x() - p.x()), speed, false,
               with_distance ? std::max((carrot - p).norm(), carrot_m) : 0.0};
    const auto cmd = follower.update(pose.t_s, truth, &g);
    pose.yaw_rad += speed * std::tan(cmd.steering_angle_rad) / RouteFollowerOptions{}.pursuit.wheelbase_m * dt;
    pose.east_m += speed * std::cos(pose.yaw_rad) * dt;
    pose.north_m += speed * std::sin(pose.yaw_rad) * dt;
    worst = std::max(worst, std::abs((Eigen::Vector2d(pose.east_m, pose.north_m) - centre).norm() - radius));
  }
  return worst;
}

TEST(RouteFollower, PursuesAPathsCarrotAtItsDistanceAndHoldsThePathsCurvature) {
  // Pure pursuit of the carrot itself: the circle's curvature, a few centimetres off it.
  EXPECT_LT(follow_circle(true), 0.1);
  // The same heading pursued as a bare direction, at the 4.4 m speed-scheduled lookahead, steers a
  // third of the curvature and runs out of the turn (the site-visit trials drove into the can the
  // path went round).
  EXPECT_GT(follow_circle(false), 0.5);
}

}  // namespace
}  // namespace sleipnir::control
