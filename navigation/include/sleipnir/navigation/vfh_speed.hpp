#pragma once
// The speed laws of the heading selector: the commanded speed is the lowest of the route's speed
// profile, a speed for the chosen valley's clearance and obstacle distance, and a speed for the turn.

#include "sleipnir/core/params.hpp"

namespace sleipnir::navigation {

struct VfhSpeedOptions {
  double max_speed_mps = 6.0;
  double brake_decel_mps2 = 1.5;
  double standoff_m = 2.0;
  double lateral_accel_mps2 = 2.0;
  double turn_lookahead_m = 6.0;
  double narrow_valley_fraction = 0.4;

  static const core::ParamTable<VfhSpeedOptions>& params();
};

/// Highest speed that can still stop `standoff_m` short of an obstacle `distance_m` ahead: sqrt(2 a s).
double speed_for_obstacle_distance(double distance_m, const VfhSpeedOptions& o);
/// Highest speed for a heading change `delta_rad` made along a circular arc to a point
/// turn_lookahead_m ahead (curvature 2 sin(delta) / L, as pure pursuit): sqrt(a_lat / curvature).
double speed_for_turn(double delta_rad, const VfhSpeedOptions& o);
/// Speed for a valley `width_rad` wide: from narrow_valley_fraction of the maximum (a valley just
/// wide enough) to the maximum (a wide valley, width >= wide_valley_rad).
double speed_for_valley(double width_rad, double wide_valley_rad, const VfhSpeedOptions& o);

}  // namespace sleipnir::navigation
