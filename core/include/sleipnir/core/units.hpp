#pragma once
// Unit conversions used at the edges (RDDF feet and mph, NMEA knots, degrees in reports).
// Inside the stack everything is SI: m, s, rad, m/s.

#include <cmath>
#include <numbers>

namespace sleipnir::core {

inline constexpr double kMetresPerFoot = 0.3048;            // exact, international foot
inline constexpr double kMetresPerSecondPerMph = 0.44704;   // exact
inline constexpr double kMetresPerSecondPerKnot = 1852.0 / 3600.0;

constexpr double feet_to_m(double ft) { return ft * kMetresPerFoot; }
constexpr double mph_to_mps(double mph) { return mph * kMetresPerSecondPerMph; }
constexpr double mps_to_mph(double mps) { return mps / kMetresPerSecondPerMph; }
constexpr double knots_to_mps(double kn) { return kn * kMetresPerSecondPerKnot; }
constexpr double deg_to_rad(double deg) { return deg * std::numbers::pi / 180.0; }
constexpr double rad_to_deg(double rad) { return rad * 180.0 / std::numbers::pi; }

/// Wraps an angle to (-pi, pi].
inline double wrap_angle_rad(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

/// ENU yaw (counter-clockwise from east) to a compass bearing (clockwise from north), degrees in [0, 360).
inline double yaw_rad_to_bearing_deg(double yaw_rad) {
  double b = 90.0 - rad_to_deg(yaw_rad);
  b = std::fmod(b, 360.0);
  return b < 0.0 ? b + 360.0 : b;
}

/// Compass bearing in degrees (clockwise from north) to ENU yaw in radians.
inline double bearing_deg_to_yaw_rad(double bearing_deg) { return wrap_angle_rad(deg_to_rad(90.0 - bearing_deg)); }

}  // namespace sleipnir::core
