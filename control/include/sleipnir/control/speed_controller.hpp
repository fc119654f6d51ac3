#pragma once
// Speed loop: PI on the speed error plus feed-forward of the reference's acceleration, with the
// reference itself rate-limited to the vehicle's acceleration and deceleration limits. The output
// is split into throttle (positive effort) and brake (negative effort), never both.

#include "sleipnir/core/params.hpp"

namespace sleipnir::control {

struct SpeedControllerOptions {
  double kp_per_mps = 0.35;
  double ki_per_m = 0.08;
  double integral_limit = 0.4;
  double accel_ff_per_mps2 = 0.30;
  double max_accel_mps2 = 1.2;
  double max_decel_mps2 = 2.0;
  double brake_deadband = 0.03;
  double hold_brake = 0.3;

  static const core::ParamTable<SpeedControllerOptions>& params();
};

struct LongitudinalCommand {
  double throttle = 0.0;  // 0..1
  double brake = 0.0;     // 0..1
  double reference_mps = 0.0;
};

class SpeedController {
 public:
  explicit SpeedController(SpeedControllerOptions o = {}) : o_(o) {}

  /// One control step of dt seconds towards target speed; `measured_mps` from localization or odometry.
  LongitudinalCommand update(double target_mps, double measured_mps, double dt_s);
  void reset(double speed_mps = 0.0) {
    reference_mps_ = speed_mps;
    integral_ = 0.0;
  }
  double reference_mps() const { return reference_mps_; }

 private:
  SpeedControllerOptions o_;
  double reference_mps_ = 0.0;
  double integral_ = 0.0;
};

}  // namespace sleipnir::control
