#pragma once
// Follows the route corridor: tracks the vehicle's progress along it, steers with pure pursuit
// onto the centerline ahead and drives the speed profile. The same code runs on the vehicle, in
// simulation and in replay: it sees only a pose from Localization and the time it is given.

#include <limits>
#include <string>

#include "sleipnir/control/actuator_command.hpp"
#include "sleipnir/control/pure_pursuit.hpp"
#include "sleipnir/control/speed_controller.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/localization.hpp"
#include "sleipnir/navigation/speed_profile.hpp"

namespace sleipnir::control {

struct RouteFollowerOptions {
  double speed_preview_s = 0.5;
  double speed_preview_min_m = 1.0;
  double progress_window_back_m = 10.0;
  double progress_window_ahead_m = 30.0;
  double finish_tolerance_m = 1.5;
  PursuitOptions pursuit;
  SpeedControllerOptions speed;

  static const core::ParamTable<RouteFollowerOptions>& params();
};

/// What the follower knows after a step, for logs, summaries and the supervisor.
struct RouteFollowerStatus {
  double station_m = 0.0;
  double lateral_offset_m = 0.0;
  double boundary_distance_m = 0.0;
  bool inside = true;
  double target_speed_mps = 0.0;
  bool finished = false;
  bool has_pose = false;
};

/// What obstacle avoidance asks of the follower this cycle (navigation::HeadingSelector's decision):
/// a heading to hold instead of the centerline, and a cap on the speed; or a controlled stop.
struct Guidance {
  double heading_rad = 0.0;  // ENU yaw to steer along
  double speed_mps = 0.0;    // at most this fast
  bool stop = false;
  // > 0: heading_rad points at a point this far away (a path's carrot), pursued as it is; 0: a
  // direction only, pursued at the speed-scheduled lookahead.
  double pursuit_distance_m = 0.0;
};

class RouteFollower {
 public:
  RouteFollower(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile, RouteFollowerOptions o = {});

  /// One control cycle at time t_s. Without a pose the vehicle brakes to a stop. With `guidance`,
  /// pure pursuit aims one lookahead along its heading and the speed is the lower of the profile's
  /// and its cap; `guidance.stop` brakes to a controlled stop at the speed loop's deceleration.
  /// `speed_cap_mps` caps the speed target whatever guides it (the safety supervisor's cap).
  ActuatorCommand update(double t_s, const navigation::Localization& localization,
                         const Guidance* guidance = nullptr,
                         double speed_cap_mps = std::numeric_limits<double>::infinity());

  const RouteFollowerStatus& status() const { return status_; }
  const RouteFollowerOptions& options() const { return o_; }

 private:
  const navigation::Corridor& corridor_;
  const navigation::SpeedProfile& profile_;
  RouteFollowerOptions o_;
  SpeedController speed_;
  RouteFollowerStatus status_;
  double last_t_s_ = -1.0;
};

}  // namespace sleipnir::control
