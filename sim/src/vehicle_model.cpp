#include "sleipnir/sim/vehicle_model.hpp"

#include <algorithm>
#include <cmath>

#include "sleipnir/core/units.hpp"

namespace sleipnir::sim {

const core::ParamTable<VehicleModelOptions>& VehicleModelOptions::params() {
  using O = VehicleModelOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(wheelbase_m), "m", 0.5, 5.0, "front to rear axle")
      .add(SLEIPNIR_PARAM(max_steering_angle_rad), "rad", 0.1, 0.8, "front wheel angle limit")
      .add(SLEIPNIR_PARAM(steering_rate_radps), "rad/s", 0.05, 5.0, "steering actuator slew rate")
      .add(SLEIPNIR_PARAM(throttle_time_constant_s), "s", 0.0, 2.0, "first-order lag of the throttle")
      .add(SLEIPNIR_PARAM(brake_time_constant_s), "s", 0.0, 2.0, "first-order lag of the brake")
      .add(SLEIPNIR_PARAM(max_drive_accel_mps2), "m/s^2", 0.1, 10.0, "acceleration at full throttle from rest")
      .add(SLEIPNIR_PARAM(max_brake_decel_mps2), "m/s^2", 0.1, 10.0, "deceleration at full brake")
      .add(SLEIPNIR_PARAM(top_speed_mps), "m/s", 1.0, 40.0, "speed where the drive force fades to zero")
      .add(SLEIPNIR_PARAM(rolling_decel_mps2), "m/s^2", 0.0, 2.0, "rolling resistance")
      .add(SLEIPNIR_PARAM(drag_per_m), "1/m", 0.0, 0.1, "aerodynamic drag: deceleration = drag * v^2");
  return t;
}

namespace {
double lag(double current, double target, double tau_s, double dt_s) {
  if (tau_s <= 0.0) return target;
  return current + (target - current) * (1.0 - std::exp(-dt_s / tau_s));
}
}  // namespace

void VehicleModel::step(const control::ActuatorCommand& cmd, double dt) {
  const double steer_target = std::clamp(cmd.steering_angle_rad, -o_.max_steering_angle_rad, o_.max_steering_angle_rad);
  const double max_step = o_.steering_rate_radps * dt;
  x_.steering_angle_rad += std::clamp(steer_target - x_.steering_angle_rad, -max_step, max_step);
  x_.throttle = lag(x_.throttle, std::clamp(cmd.throttle, 0.0, 1.0), o_.throttle_time_constant_s, dt);
  x_.brake = lag(x_.brake, std::clamp(cmd.brake, 0.0, 1.0), o_.brake_time_constant_s, dt);
  integrate(dt);
}

void VehicleModel::step_applied(double steering_angle_rad, double throttle, double brake, double dt) {
  x_.steering_angle_rad = std::clamp(steering_angle_rad, -o_.max_steering_angle_rad, o_.max_steering_angle_rad);
  x_.throttle = std::clamp(throttle, 0.0, 1.0);
  x_.brake = std::clamp(brake, 0.0, 1.0);
  integrate(dt);
}

void VehicleModel::integrate(double dt) {

  const double v = x_.speed_mps;
  const double drive = x_.throttle * o_.max_drive_accel_mps2 * std::max(0.0, 1.0 - v / o_.top_speed_mps);
  const double resist = x_.brake * o_.max_brake_decel_mps2 + (v > 0.0 ? o_.rolling_decel_mps2 + o_.drag_per_m * v * v : 0.0);
  // Resistance stops the vehicle; it never drives it backwards.
  double v_next = v + drive * dt;
  v_next = std::max(0.0, v_next - resist * dt);
  const double v_mid = 0.5 * (v + v_next);

  x_.yaw_rate_radps = v_mid * std::tan(x_.steering_angle_rad) / o_.wheelbase_m;
  const double yaw_mid = x_.yaw_rad + 0.5 * x_.yaw_rate_radps * dt;
  x_.east_m += v_mid * std::cos(yaw_mid) * dt;
  x_.north_m += v_mid * std::sin(yaw_mid) * dt;
  x_.yaw_rad = core::wrap_angle_rad(x_.yaw_rad + x_.yaw_rate_radps * dt);
  x_.speed_mps = v_next;
}

}  // namespace sleipnir::sim
