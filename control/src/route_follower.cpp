#include "sleipnir/control/route_follower.hpp"

#include <algorithm>

namespace sleipnir::control {

const core::ParamTable<RouteFollowerOptions>& RouteFollowerOptions::params() {
  using O = RouteFollowerOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(speed_preview_s), "s", 0.0, 5.0, "the speed target is read this far ahead at current speed")
      .add(SLEIPNIR_PARAM(speed_preview_min_m), "m", 0.1, 10.0, "shortest speed preview (lets the vehicle start from rest)")
      .add(SLEIPNIR_PARAM(progress_window_back_m), "m", 1.0, 200.0, "station search window behind the last station")
      .add(SLEIPNIR_PARAM(progress_window_ahead_m), "m", 1.0, 500.0, "station search window ahead of the last station")
      .add(SLEIPNIR_PARAM(finish_tolerance_m), "m", 0.1, 20.0, "distance from the end station that counts as finished")
      .nest(SLEIPNIR_PARAM(pursuit))
      .nest(SLEIPNIR_PARAM(speed));
  return t;
}

RouteFollower::RouteFollower(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                             RouteFollowerOptions o)
    : corridor_(corridor), profile_(profile), o_(o), speed_(o.speed) {}

ActuatorCommand RouteFollower::update(double t_s, const navigation::Localization& localization,
                                      const Guidance* guidance, double speed_cap_mps) {
  const double dt = last_t_s_ < 0.0 ? 0.0 : std::max(0.0, t_s - last_t_s_);
  last_t_s_ = t_s;
  ActuatorCommand cmd;
  cmd.t_s = t_s;
  const auto pose = localization.pose(t_s);
  status_.has_pose = pose.has_value();
  if (!pose) {
    const auto lon = speed_.update(0.0, 0.0, dt);
    cmd.brake = std::max(lon.brake, o_.speed.hold_brake);
    return cmd;
  }
  const Eigen::Vector2d p(pose->east_m, pose->north_m);
  const auto q = corridor_.query_near_station(p, status_.station_m - o_.progress_window_back_m,
                                              status_.station_m + o_.progress_window_ahead_m);
  status_.station_m = std::max(status_.station_m, q.station_m);  // progress never goes backwards
  status_.lateral_offset_m = q.lateral_offset_m;
  status_.boundary_distance_m = q.boundary_distance_m;
  status_.inside = q.inside;
  status_.finished = status_.finished || status_.station_m >= corridor_.length_m() - o_.finish_tolerance_m;

  const double v = std::max(pose->speed_mps, 0.0);
  // Goal: the centerline one lookahead ahead of the vehicle's own station (not of the monotone
  // progress marker, so a vehicle that fell back still steers to the line beside it).
  const double goal_station = q.station_m + lookahead_m(o_.pursuit, v);
  Eigen::Vector2d goal = corridor_.point_at_station(goal_station);
  if (goal_station > corridor_.length_m()) {
    // Past the end, extend the last segment's direction so the goal stays ahead.
    const double yaw = corridor_.heading_at_station_rad(corridor_.length_m());
    goal += (goal_station - corridor_.length_m()) * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
  }
  if (guidance) {
    const double l = guidance->pursuit_distance_m > 0.0 ? guidance->pursuit_distance_m : lookahead_m(o_.pursuit, v);
    goal = Eigen::Vector2d(pose->east_m, pose->north_m) +
           l * Eigen::Vector2d(std::cos(guidance->heading_rad), std::sin(guidance->heading_rad));
  }
  cmd.steering_angle_rad = pursue(o_.pursuit, *pose, goal);

  const double preview = std::max(o_.speed_preview_min_m, o_.speed_preview_s * v);
  status_.target_speed_mps = status_.finished ? 0.0 : profile_.speed_at(q.station_m + preview);
  if (guidance) {
    status_.target_speed_mps = guidance->stop ? 0.0 : std::min(status_.target_speed_mps, guidance->speed_mps);
  }
  status_.target_speed_mps = std::min(status_.target_speed_mps, std::max(speed_cap_mps, 0.0));
  const auto lon = speed_.update(status_.target_speed_mps, v, dt);
  cmd.throttle = lon.throttle;
  cmd.brake = lon.brake;
  return cmd;
}

}  // namespace sleipnir::control
