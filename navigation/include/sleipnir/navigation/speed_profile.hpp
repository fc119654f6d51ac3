#pragma once
// The planned speed along the route: the lowest of the RDDF limit, the vehicle's top speed and a
// lateral-acceleration limit on the centerline's curvature, then made drivable by a forward pass
// (acceleration limit, from rest at the start) and a backward pass (deceleration limit, braking
// ahead of every lower limit and to a stop at the finish). It never exceeds any of the limits.

#include <vector>

#include "sleipnir/core/params.hpp"
#include "sleipnir/navigation/corridor.hpp"

namespace sleipnir::navigation {

struct SpeedProfileOptions {
  double max_speed_mps = 8.0;
  double max_lateral_accel_mps2 = 1.5;
  double max_accel_mps2 = 1.0;
  double max_decel_mps2 = 1.5;
  double sample_spacing_m = 0.5;
  double curvature_window_m = 3.0;
  double start_speed_mps = 0.0;
  double finish_speed_mps = 0.0;

  static const core::ParamTable<SpeedProfileOptions>& params();
};

struct SpeedSample {
  double station_m;
  double limit_mps;      // min(RDDF, vehicle, curvature) before the passes
  double speed_mps;      // the profile
  double curvature_1pm;  // |curvature| of the centerline (1/m)
};

class SpeedProfile {
 public:
  SpeedProfile(const Corridor& corridor, const SpeedProfileOptions& options);

  /// The profile's speed at station s (linear between samples, never above the limit there).
  double speed_at(double station_m) const;
  /// The speed limit at s before the acceleration passes (linear between samples, like speed_at).
  double limit_at(double station_m) const;
  /// Time to drive the whole profile, from its start speed.
  double time_s() const { return time_s_; }
  const std::vector<SpeedSample>& samples() const { return samples_; }

 private:
  std::size_t lower_sample(double s) const;
  std::vector<SpeedSample> samples_;
  double time_s_ = 0.0;
};

/// |curvature| (1/m) of the circle through three points; 0 when they are collinear or coincide.
double three_point_curvature(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

}  // namespace sleipnir::navigation
