#include "sleipnir/eval/route_trial.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sleipnir/core/clock.hpp"

namespace sleipnir::eval {

using sim::VehicleModel;
using sim::VehicleModelOptions;
using sim::VehicleState;

const core::ParamTable<RouteTrialOptions>& RouteTrialOptions::params() {
  using O = RouteTrialOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(physics_dt_s), "s", 0.0005, 0.05, "integration step of the vehicle model")
      .add(SLEIPNIR_PARAM(control_rate_hz), "Hz", 1.0, 200.0, "rate of the stack's control cycle")
      .add(SLEIPNIR_PARAM(time_limit_s), "s", 0.0, 1.0e6, "trial time limit; 0 = three times the profile's time plus 60 s")
      .add(SLEIPNIR_PARAM(start_lateral_offset_m), "m", -50.0, 50.0, "start this far left of waypoint 1")
      .add(SLEIPNIR_PARAM(start_heading_error_rad), "rad", -3.2, 3.2, "start heading minus the first segment's");
  return t;
}

nlohmann::json RouteTrialSummary::to_json() const {
  return {{"completed", completed},
          {"time_s", time_s},
          {"distance_m", distance_m},
          {"max_abs_lateral_offset_m", max_abs_lateral_offset_m},
          {"min_boundary_distance_m", min_boundary_distance_m},
          {"corridor_exits", corridor_exits},
          {"mean_speed_mps", mean_speed_mps},
          {"stop_reason", stop_reason}};
}

RouteTrialResult run_route_trial(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                                 const control::RouteFollowerOptions& follower_options, const VehicleModelOptions& vehicle,
                                 const RouteTrialOptions& o, const ProgressFn& progress) {
  core::SimClock clock;
  VehicleState start;
  const double yaw0 = corridor.heading_at_station_rad(0.0);
  const Eigen::Vector2d left(-std::sin(yaw0), std::cos(yaw0));
  const Eigen::Vector2d p0 = corridor.waypoint_enu(0) + o.start_lateral_offset_m * left;
  start.east_m = p0.x();
  start.north_m = p0.y();
  start.yaw_rad = yaw0 + o.start_heading_error_rad;
  VehicleModel model(vehicle, start);
  navigation::TruthLocalization localization;
  control::RouteFollower follower(corridor, profile, follower_options);

  const double time_limit = o.time_limit_s > 0.0 ? o.time_limit_s : 3.0 * profile.time_s() + 60.0;
  const int steps_per_control = std::max(1, int(std::lround(1.0 / (o.control_rate_hz * o.physics_dt_s))));
  const double dt = o.physics_dt_s;

  RouteTrialResult result;
  auto& s = result.summary;
  s.min_boundary_distance_m = std::numeric_limits<double>::infinity();
  bool was_inside = true;
  double next_progress = 0.0;
  control::ActuatorCommand command;
  for (long step = 0;; ++step) {
    const double t = clock.now_s();
    if (step % steps_per_control == 0) {
      localization.set(model.pose(t));
      command = follower.update(t, localization);
      const auto& st = follower.status();
      const auto& x = model.state();
      result.track.push_back({t, x.east_m, x.north_m, x.yaw_rad, x.speed_mps, x.steering_angle_rad, st.station_m,
                              st.lateral_offset_m, st.boundary_distance_m, st.inside});
      s.max_abs_lateral_offset_m = std::max(s.max_abs_lateral_offset_m, std::abs(st.lateral_offset_m));
      s.min_boundary_distance_m = std::min(s.min_boundary_distance_m, st.boundary_distance_m);
      if (was_inside && !st.inside) ++s.corridor_exits;
      was_inside = st.inside;
      const double fraction = st.station_m / corridor.length_m();
      if (progress && fraction >= next_progress) {
        progress(fraction, t);
        next_progress = fraction + 0.01;
      }
      if (st.finished && x.speed_mps < 0.05) {
        s.completed = true;
        s.stop_reason = "finished";
        break;
      }
      if (t >= time_limit) {
        s.stop_reason = "time limit";
        break;
      }
    }
    const auto before = model.state();
    model.step(command, dt);
    s.distance_m += std::hypot(model.state().east_m - before.east_m, model.state().north_m - before.north_m);
    clock.advance(dt);
  }
  s.time_s = clock.now_s();
  s.mean_speed_mps = s.time_s > 0.0 ? s.distance_m / s.time_s : 0.0;
  if (progress) progress(std::min(1.0, result.track.back().station_m / corridor.length_m()), s.time_s);
  return result;
}

}  // namespace sleipnir::eval
