#pragma once
// Kinematic bicycle model of the ATV, with the actuators' own dynamics: a steering rate limit and
// first-order lags on throttle and brake. Integrated on the simulated clock.

#include "sleipnir/control/actuator_command.hpp"
#include "sleipnir/core/params.hpp"
#include "sleipnir/navigation/localization.hpp"

namespace sleipnir::sim {

struct VehicleModelOptions {
  double wheelbase_m = 1.3;
  double max_steering_angle_rad = 0.52;
  double steering_rate_radps = 0.8;
  double throttle_time_constant_s = 0.25;
  double brake_time_constant_s = 0.15;
  double max_drive_accel_mps2 = 2.5;
  double max_brake_decel_mps2 = 5.0;
  double top_speed_mps = 15.0;
  double rolling_decel_mps2 = 0.15;
  double drag_per_m = 0.004;

  static const core::ParamTable<VehicleModelOptions>& params();
};

/// The vehicle's true state (body origin: rear axle centre on the ground).
struct VehicleState {
  double east_m = 0.0, north_m = 0.0, yaw_rad = 0.0;
  double speed_mps = 0.0;
  double yaw_rate_radps = 0.0;
  double steering_angle_rad = 0.0;  // measured front wheel angle
  double throttle = 0.0;            // applied (after the lag)
  double brake = 0.0;
};

class VehicleModel {
 public:
  explicit VehicleModel(VehicleModelOptions o = {}, VehicleState initial = {}) : o_(o), x_(initial) {}

  /// Advances dt seconds with `command` held (commanded values pass through the actuator dynamics).
  void step(const control::ActuatorCommand& command, double dt_s);
  /// Advances dt seconds with the actuators at the given positions (an emulated ECU moved them).
  void step_applied(double steering_angle_rad, double throttle, double brake, double dt_s);

  const VehicleState& state() const { return x_; }
  void set_state(const VehicleState& s) { x_ = s; }
  const VehicleModelOptions& options() const { return o_; }
  navigation::Pose2D pose(double t_s) const {
    return {t_s, x_.east_m, x_.north_m, x_.yaw_rad, x_.speed_mps, x_.yaw_rate_radps};
  }

 private:
  void integrate(double dt_s);
  VehicleModelOptions o_;
  VehicleState x_;
};

}  // namespace sleipnir::sim
