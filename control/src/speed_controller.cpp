#include "sleipnir/control/speed_controller.hpp"

#include <algorithm>
#include <cmath>

namespace sleipnir::control {

const core::ParamTable<SpeedControllerOptions>& SpeedControllerOptions::params() {
  using O = SpeedControllerOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(kp_per_mps), "1/(m/s)", 0.0, 5.0, "proportional effort per m/s of speed error")
      .add(SLEIPNIR_PARAM(ki_per_m), "1/m", 0.0, 5.0, "integral effort per metre of accumulated error")
      .add(SLEIPNIR_PARAM(integral_limit), "", 0.0, 1.0, "anti-windup bound on the integral effort")
      .add(SLEIPNIR_PARAM(accel_ff_per_mps2), "1/(m/s^2)", 0.0, 2.0, "feed-forward effort per m/s^2 of reference acceleration")
      .add(SLEIPNIR_PARAM(max_accel_mps2), "m/s^2", 0.1, 5.0, "rate limit on a rising speed reference")
      .add(SLEIPNIR_PARAM(max_decel_mps2), "m/s^2", 0.1, 8.0, "rate limit on a falling speed reference")
      .add(SLEIPNIR_PARAM(brake_deadband), "", 0.0, 0.5, "small negative efforts coast instead of braking")
      .add(SLEIPNIR_PARAM(hold_brake), "", 0.0, 1.0, "brake held when stopped with a zero target");
  return t;
}

LongitudinalCommand SpeedController::update(double target_mps, double measured_mps, double dt_s) {
  target_mps = std::max(target_mps, 0.0);
  // The reference approaches the target no faster than the vehicle can follow.
  const double prev = reference_mps_;
  reference_mps_ = std::clamp(target_mps, prev - o_.max_decel_mps2 * dt_s, prev + o_.max_accel_mps2 * dt_s);
  const double ref_accel = dt_s > 0.0 ? (reference_mps_ - prev) / dt_s : 0.0;

  const double error = reference_mps_ - measured_mps;
  integral_ = std::clamp(integral_ + o_.ki_per_m * error * dt_s, -o_.integral_limit, o_.integral_limit);
  const double effort = o_.kp_per_mps * error + integral_ + o_.accel_ff_per_mps2 * ref_accel;

  LongitudinalCommand out;
  out.reference_mps = reference_mps_;
  if (target_mps <= 0.0 && reference_mps_ <= 0.0 && measured_mps < 0.3) {
    out.brake = std::max(o_.hold_brake, std::clamp(-effort, 0.0, 1.0));
    integral_ = 0.0;
    return out;
  }
  if (effort >= 0.0) {
    out.throttle = std::min(effort, 1.0);
  } else if (effort < -o_.brake_deadband) {
    out.brake = std::min(-effort - o_.brake_deadband, 1.0);
  }
  return out;
}

}  // namespace sleipnir::control
