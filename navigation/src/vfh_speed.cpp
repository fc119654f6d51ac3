#include "sleipnir/navigation/vfh_speed.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sleipnir::navigation {

const core::ParamTable<VfhSpeedOptions>& VfhSpeedOptions::params() {
  using O = VfhSpeedOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(max_speed_mps), "m/s", 0.1, 30.0, "highest speed the selector commands")
          .add(SLEIPNIR_PARAM(brake_decel_mps2), "m/s^2", 0.1, 10.0, "braking used to stop before an obstacle")
          .add(SLEIPNIR_PARAM(standoff_m), "m", 0.0, 20.0, "distance kept from the nearest obstacle in the chosen direction")
          .add(SLEIPNIR_PARAM(lateral_accel_mps2), "m/s^2", 0.1, 10.0, "lateral acceleration allowed in turns")
          .add(SLEIPNIR_PARAM(turn_lookahead_m), "m", 0.5, 50.0, "distance over which a heading change is made")
          .add(SLEIPNIR_PARAM(narrow_valley_fraction), "", 0.0, 1.0,
               "speed fraction in the narrowest valley (1 in a wide one)");
  return t;
}

double speed_for_obstacle_distance(double distance_m, const VfhSpeedOptions& o) {
  if (!std::isfinite(distance_m)) return std::numeric_limits<double>::infinity();
  return std::sqrt(2.0 * o.brake_decel_mps2 * std::max(0.0, distance_m - o.standoff_m));
}

double speed_for_turn(double delta_rad, const VfhSpeedOptions& o) {
  const double curvature = 2.0 * std::abs(std::sin(std::min(std::abs(delta_rad), 1.5707963267948966))) / o.turn_lookahead_m;
  if (curvature <= 0.0) return std::numeric_limits<double>::infinity();
  return std::sqrt(o.lateral_accel_mps2 / curvature);
}

double speed_for_valley(double width_rad, double wide_valley_rad, const VfhSpeedOptions& o) {
  const double f = std::clamp(width_rad / wide_valley_rad, 0.0, 1.0);
  return o.max_speed_mps * (o.narrow_valley_fraction + (1.0 - o.narrow_valley_fraction) * f);
}

}  // namespace sleipnir::navigation
