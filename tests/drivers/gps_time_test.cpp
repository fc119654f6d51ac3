// UTC, GPS week/time of week and the leap seconds between them.

#include "sleipnir/drivers/gps_time.hpp"

#include <gtest/gtest.h>

namespace sleipnir::drivers {
namespace {

TEST(GpsTime, LeapSecondsAtTheirDates) {
  EXPECT_EQ(gps_minus_utc_s(*utc_seconds(1980, 1, 6, 0.0)), 0);
  EXPECT_EQ(gps_minus_utc_s(*utc_seconds(2007, 1, 15, 0.0)), 14);  // navcom.log
  EXPECT_EQ(gps_minus_utc_s(*utc_seconds(2016, 12, 31, 86399.0)), 17);
  EXPECT_EQ(gps_minus_utc_s(*utc_seconds(2017, 1, 1, 0.0)), 18);
  EXPECT_EQ(gps_minus_utc_s(*utc_seconds(2026, 12, 13, 0.0)), 18);
}

TEST(GpsTime, WeekAndTimeOfWeekToUtc) {
  // navcom.log's first PVT: week 1410, TOW 123624 s = Monday 10:20:24 GPS = 10:20:10 UTC.
  EXPECT_EQ(iso8601_utc(gps_to_utc_s(1410, 123624.0)), "2007-01-15T10:20:10.000Z");
  EXPECT_EQ(iso8601_utc(gps_to_utc_s(0, 0.0)), "1980-01-06T00:00:00.000Z");
  for (const double utc : {*utc_seconds(2007, 1, 15, 37210.0), *utc_seconds(2025, 6, 15, 54400.25),
                           *utc_seconds(2017, 1, 1, 0.5)}) {
    const auto g = utc_to_gps(utc);
    EXPECT_NEAR(gps_to_utc_s(g.week, g.time_of_week_s), utc, 1e-6);
  }
}

TEST(GpsTime, CivilDatesAndFormatting) {
  EXPECT_EQ(days_from_civil(1970, 1, 1), 0);
  EXPECT_EQ(days_from_civil(2000, 3, 1), 11017);
  EXPECT_FALSE(utc_seconds(2019, 2, 29, 0.0).has_value());
  EXPECT_TRUE(utc_seconds(2020, 2, 29, 0.0).has_value());
  EXPECT_FALSE(utc_seconds(2020, 13, 1, 0.0).has_value());
  EXPECT_EQ(iso8601_utc(1584538099.6), "2020-03-18T13:28:19.600Z");
  EXPECT_EQ(iso8601_utc(*utc_seconds(1999, 12, 31, 86399.9996)), "2000-01-01T00:00:00.000Z");
}

}  // namespace
}  // namespace sleipnir::drivers
