#include "sleipnir/drivers/gps_time.hpp"

#include <array>
#include <cmath>
#include <cstdio>

namespace sleipnir::drivers {

namespace {
bool is_leap_year(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int days_in_month(int y, int m) {
  static constexpr std::array<int, 12> kDays = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && is_leap_year(y) ? 29 : kDays[static_cast<std::size_t>(m - 1)];
}

struct LeapSecond {
  int year, month;  // first day of the month at which GPS - UTC became `offset_s`
  int offset_s;
};
// IERS Bulletin C: each leap second was inserted at the end of the day before these dates.
constexpr std::array<LeapSecond, 18> kLeapSeconds = {{{1981, 7, 1}, {1982, 7, 2}, {1983, 7, 3}, {1985, 7, 4},
                                                       {1988, 1, 5}, {1990, 1, 6}, {1991, 1, 7}, {1992, 7, 8},
                                                       {1993, 7, 9}, {1994, 7, 10}, {1996, 1, 11}, {1997, 7, 12},
                                                       {1999, 1, 13}, {2006, 1, 14}, {2009, 1, 15}, {2012, 7, 16},
                                                       {2015, 7, 17}, {2017, 1, 18}}};
}  // namespace

std::int64_t days_from_civil(int year, int month, int day) {
  // Howard Hinnant's days_from_civil algorithm (public domain description of the Gregorian calendar).
  const int y = year - (month <= 2 ? 1 : 0);
  const int era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = static_cast<unsigned>((153 * (month + (month > 2 ? -3 : 9)) + 2) / 5 + day - 1);
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return static_cast<std::int64_t>(era) * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

std::optional<double> utc_seconds(int year, int month, int day, double seconds_of_day) {
  if (year < 1970 || year > 2200 || month < 1 || month > 12 || day < 1 || day > days_in_month(year, month)) {
    return std::nullopt;
  }
  if (!(seconds_of_day >= 0.0 && seconds_of_day < 86401.0)) return std::nullopt;
  return static_cast<double>(days_from_civil(year, month, day)) * 86400.0 + seconds_of_day;
}

int gps_minus_utc_s(double utc_unix_s) {
  int offset = 0;
  for (const auto& l : kLeapSeconds) {
    if (utc_unix_s >= static_cast<double>(days_from_civil(l.year, l.month, 1)) * 86400.0) offset = l.offset_s;
  }
  return offset;
}

double gps_to_utc_s(int gps_week, double time_of_week_s) {
  const double gps_as_unix = kGpsEpochUnixS + gps_week * kSecondsPerWeek + time_of_week_s;
  // The offset is defined on the UTC scale; evaluating it at (GPS - previous offset) is exact
  // except within the leap second itself.
  const int guess = gps_minus_utc_s(gps_as_unix);
  return gps_as_unix - gps_minus_utc_s(gps_as_unix - guess);
}

GpsWeekTime utc_to_gps(double utc_unix_s) {
  const double gps_s = utc_unix_s + gps_minus_utc_s(utc_unix_s) - kGpsEpochUnixS;
  GpsWeekTime out;
  out.week = static_cast<int>(std::floor(gps_s / kSecondsPerWeek));
  out.time_of_week_s = gps_s - out.week * kSecondsPerWeek;
  return out;
}

std::string iso8601_utc(double utc_unix_s) {
  const std::int64_t ms = std::llround(utc_unix_s * 1000.0);
  std::int64_t days = ms >= 0 ? ms / 86400000 : (ms - 86399999) / 86400000;
  const std::int64_t ms_of_day = ms - days * 86400000;
  // civil_from_days (inverse of days_from_civil).
  days += 719468;
  const std::int64_t era = (days >= 0 ? days : days - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(days - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  const unsigned d = doy - (153 * mp + 2) / 5 + 1;
  const unsigned m = mp < 10 ? mp + 3 : mp - 9;
  const std::int64_t y = static_cast<std::int64_t>(yoe) + era * 400 + (m <= 2 ? 1 : 0);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04lld-%02u-%02uT%02d:%02d:%02d.%03dZ", static_cast<long long>(y), m, d,
                static_cast<int>(ms_of_day / 3600000), static_cast<int>(ms_of_day / 60000 % 60),
                static_cast<int>(ms_of_day / 1000 % 60), static_cast<int>(ms_of_day % 1000));
  return buf;
}

}  // namespace sleipnir::drivers
