#pragma once
// Time scales at the GPS edge: UTC as seconds since 1970-01-01T00:00:00Z (no leap seconds, as
// POSIX), GPS time as week and time of week since 1980-01-06T00:00:00, and the GPS-UTC offset
// (whole leap seconds) that separates them.

#include <cstdint>
#include <optional>
#include <string>

namespace sleipnir::drivers {

/// Seconds from the Unix epoch to the GPS epoch (1980-01-06T00:00:00Z).
inline constexpr double kGpsEpochUnixS = 315964800.0;
inline constexpr double kSecondsPerWeek = 604800.0;

/// Days since 1970-01-01 of a proleptic Gregorian civil date.
std::int64_t days_from_civil(int year, int month, int day);

/// Unix seconds of a UTC date and time of day; nothing when the date is not a real date.
std::optional<double> utc_seconds(int year, int month, int day, double seconds_of_day);

/// GPS - UTC in whole seconds at a UTC instant (the leap seconds inserted since 1980; 18 since 2017).
int gps_minus_utc_s(double utc_unix_s);

/// UTC (Unix seconds) of GPS week and time of week, with the leap-second offset valid at that time.
double gps_to_utc_s(int gps_week, double time_of_week_s);

/// GPS week and time of week of a UTC instant.
struct GpsWeekTime {
  int week = 0;
  double time_of_week_s = 0.0;
};
GpsWeekTime utc_to_gps(double utc_unix_s);

/// ISO 8601 with milliseconds, gpsd's form: "2007-01-15T10:20:10.000Z".
std::string iso8601_utc(double utc_unix_s);

}  // namespace sleipnir::drivers
