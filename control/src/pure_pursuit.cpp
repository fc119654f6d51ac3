#include "sleipnir/control/pure_pursuit.hpp"

#include <algorithm>
#include <cmath>

namespace sleipnir::control {

const core::ParamTable<PursuitOptions>& PursuitOptions::params() {
  using O = PursuitOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(lookahead_min_m), "m", 0.5, 20.0, "lookahead at standstill")
      .add(SLEIPNIR_PARAM(lookahead_gain_s), "s", 0.0, 3.0, "lookahead added per m/s of speed")
      .add(SLEIPNIR_PARAM(lookahead_max_m), "m", 1.0, 50.0, "longest lookahead")
      .add(SLEIPNIR_PARAM(wheelbase_m), "m", 0.5, 5.0, "front to rear axle")
      .add(SLEIPNIR_PARAM(max_steering_angle_rad), "rad", 0.1, 0.8, "front wheel angle limit");
  return t;
}

double steering_angle_for_curvature_rad(double curvature_1pm, double wheelbase_m) {
  return std::atan(curvature_1pm * wheelbase_m);
}

double lookahead_m(const PursuitOptions& o, double speed_mps) {
  return std::clamp(o.lookahead_min_m + o.lookahead_gain_s * std::max(speed_mps, 0.0), o.lookahead_min_m, o.lookahead_max_m);
}

double pursue(const PursuitOptions& o, const navigation::Pose2D& pose, const Eigen::Vector2d& goal_enu_m) {
  const Eigen::Vector2d d = goal_enu_m - Eigen::Vector2d(pose.east_m, pose.north_m);
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  const Eigen::Vector2d body(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  // A goal behind the vehicle: turn as hard as allowed towards its side.
  if (body.x() <= 0.0) return std::copysign(o.max_steering_angle_rad, body.y() == 0.0 ? 1.0 : body.y());
  const double angle = steering_angle_for_curvature_rad(pursuit_curvature_1pm(body), o.wheelbase_m);
  return std::clamp(angle, -o.max_steering_angle_rad, o.max_steering_angle_rad);
}

}  // namespace sleipnir::control
