#pragma once
// DARPA Route Definition Data File (RDDF): one waypoint per line, comma separated.
//   2005 layout: number, latitude, longitude, lateral boundary offset (ft), speed limit (mph)
//   2004 layout: the same plus phase-line hour, minute, second ("####" when absent)
// The offset and speed limit on line i govern the segment from waypoint i to waypoint i+1.

#include <optional>
#include <string>
#include <vector>

#include "sleipnir/core/limits.hpp"

namespace sleipnir::navigation {

struct PhaseLine {
  int hour = 0, minute = 0, second = 0;  // local time, 24-hour clock
};

struct Waypoint {
  int number = 0;                          // 1, 2, 3, ... in driving order
  double latitude_deg = 0.0;               // WGS84
  double longitude_deg = 0.0;              // WGS84, negative west
  double lateral_boundary_offset_m = 0.0;  // corridor half-width (the file's feet, converted)
  double speed_limit_mps = 0.0;            // the file's mph, converted; 0 on the last line marks the finish
  std::optional<PhaseLine> phase_line;     // 2004 layout only, when not "####"
};

struct Route {
  std::string source;  // the file it came from, for messages
  std::vector<Waypoint> waypoints;
};

/// The widest corridor and the highest speed limit a route may state: the 2004 race's widest
/// offset was 800 ft and its highest limit 60 mph; beyond these a number is a mistake, not a course.
inline constexpr double kMaxLateralBoundaryOffsetFt = 10000.0;
inline constexpr double kMaxSpeedLimitMph = 300.0;
/// The longest route read unless the configuration says otherwise (limits.max_route_waypoints).
inline const int kDefaultMaxRouteWaypoints = core::InputLimits{}.max_route_waypoints;

/// Parses RDDF text. Accepts LF or CRLF, a UTF-8 byte-order mark, a last line without a newline
/// and trailing blank lines. Throws core::InputError "source:line: reason" for a wrong field
/// count, a non-number, latitude or longitude out of range, non-consecutive numbering from 1, an
/// offset outside [0, 10000] ft or a speed outside [0, 300] mph, or fewer than two waypoints; and,
/// before parsing any, "source: ..." when the text holds more than `max_waypoints` lines.
Route parse_rddf(const std::string& text, const std::string& source, int max_waypoints = kDefaultMaxRouteWaypoints);

/// An RDDF file's text: a file larger than 256 bytes a waypoint at `max_waypoints` is refused
/// before it is read, naming limits.max_route_waypoints.
std::string read_rddf_text(const std::string& path, int max_waypoints = kDefaultMaxRouteWaypoints);

/// Reads and parses an RDDF file (read_rddf_text, then parse_rddf).
Route load_rddf(const std::string& path, int max_waypoints = kDefaultMaxRouteWaypoints);

/// Writes a route in the 2005 layout (offsets in feet, speeds in mph).
std::string format_rddf(const Route& route);

}  // namespace sleipnir::navigation
