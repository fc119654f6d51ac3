#pragma once
// Pure pursuit steering (Coulter, "Implementation of the Pure Pursuit Path Tracking Algorithm",
// CMU-RI-TR-92-01): steer onto the circle through the vehicle and a goal point one lookahead
// distance ahead; the lookahead grows with speed.

#include <Eigen/Core>

#include "sleipnir/core/params.hpp"
#include "sleipnir/navigation/localization.hpp"

namespace sleipnir::control {

struct PursuitOptions {
  double lookahead_min_m = 3.0;
  double lookahead_gain_s = 0.6;
  double lookahead_max_m = 12.0;
  double wheelbase_m = 1.3;
  double max_steering_angle_rad = 0.52;

  static const core::ParamTable<PursuitOptions>& params();
};

/// Curvature (1/m, positive left) of the arc from the rear axle to a goal at body-frame (x, y).
inline double pursuit_curvature_1pm(const Eigen::Vector2d& goal_body_m) {
  const double l2 = goal_body_m.squaredNorm();
  return l2 > 1e-9 ? 2.0 * goal_body_m.y() / l2 : 0.0;
}

/// Front-wheel angle of a kinematic bicycle that follows curvature k.
double steering_angle_for_curvature_rad(double curvature_1pm, double wheelbase_m);

/// Lookahead distance at speed v.
double lookahead_m(const PursuitOptions& o, double speed_mps);

/// The steering angle (rad, clamped to the limit) that brings the vehicle at `pose` onto `goal_enu`.
double pursue(const PursuitOptions& o, const navigation::Pose2D& pose, const Eigen::Vector2d& goal_enu_m);

}  // namespace sleipnir::control
