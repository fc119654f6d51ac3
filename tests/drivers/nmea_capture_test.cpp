// NMEA captures from gpsd's regression suite: our fixes against gpsd's TPV output.

#include <cmath>
#include <iostream>
#include <map>

#include <gtest/gtest.h>

#include "gpsd_oracle.hpp"
#include "test_data.hpp"

namespace sleipnir::drivers {
namespace {

using testing::decode_capture;
using testing::gpsd_epochs;

struct CaptureCase {
  const char* name;
  bool check_time;  // false where gpsd moved the date (rst39's week-rollover guess)
};

class NmeaCapture : public ::testing::TestWithParam<CaptureCase> {};

TEST_P(NmeaCapture, FixesMatchGpsd) {
  const CaptureCase c = GetParam();
  SLEIPNIR_REQUIRE_SHARED_DATA(log, std::string("gps/gpsd/") + c.name + ".log");
  const auto decoded = decode_capture(log.string());
  const auto expected = gpsd_epochs(log.string() + ".chk");
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(decoded.summary.protocol, GpsProtocol::kNmea);

  // Our epochs by time of day in milliseconds (the date is checked separately).
  std::map<long long, const GpsFix*> ours;
  for (const auto& f : decoded.fixes) {
    if (f.time_of_day_s) ours[std::llround(*f.time_of_day_s * 1000.0)] = &f;
  }
  int compared = 0;
  for (const auto& e : expected) {
    const std::string iso = e["time"];
    const int mode = e["mode"];
    if (mode < 2) continue;
    const long long tod_ms = std::stoll(iso.substr(11, 2)) * 3600000 + std::stoll(iso.substr(14, 2)) * 60000 +
                             std::llround(std::stod(iso.substr(17, 6)) * 1000.0);
    const auto it = ours.find(tod_ms);
    ASSERT_NE(it, ours.end()) << c.name << ": no epoch at " << iso;
    const GpsFix& f = *it->second;
    SCOPED_TRACE(std::string(c.name) + " " + iso);
    ASSERT_TRUE(f.time_utc_s.has_value());
    if (c.check_time) {
      EXPECT_EQ(iso8601_utc(*f.time_utc_s), iso);
    } else {  // rst39: the receiver's own date (RMC 190214), not gpsd's rollover guess
      EXPECT_EQ(iso8601_utc(*f.time_utc_s).substr(0, 10), "2014-02-19");
      EXPECT_EQ(iso8601_utc(*f.time_utc_s).substr(10), iso.substr(10));
    }
    EXPECT_EQ(static_cast<int>(f.mode), mode);
    ASSERT_TRUE(f.latitude_deg && f.longitude_deg);
    EXPECT_NEAR(*f.latitude_deg, e["lat"].get<double>(), 1e-6);
    EXPECT_NEAR(*f.longitude_deg, e["lon"].get<double>(), 1e-6);
    if (e.contains("altMSL")) {
      ASSERT_TRUE(f.altitude_msl_m.has_value());
      EXPECT_NEAR(*f.altitude_msl_m, e["altMSL"].get<double>(), 0.01);
    }
    // Where the receiver gives the geoid separation, altHAE = altMSL + separation must match;
    // where it does not (rst39, humminbird), gpsd fills it from its own geoid model and we report none.
    if (e.contains("altHAE") && f.geoid_separation_m) {
      ASSERT_TRUE(f.altitude_hae_m.has_value());
      EXPECT_NEAR(*f.altitude_hae_m, e["altHAE"].get<double>(), 0.01);
    }
    // gpsd reported this epoch at its GLL, before the VTG of the same cycle arrived, and derived
    // its speed from positions (2.256 m/s); we take the receiver's VTG (5.2 kn = 2.675 m/s).
    const bool gpsd_missed_vtg = std::string(c.name) == "humminbird-M37" && iso == "2006-09-16T19:41:02.000Z";
    if (e.contains("speed") && !gpsd_missed_vtg) {
      ASSERT_TRUE(f.speed_mps.has_value());
      EXPECT_NEAR(*f.speed_mps, e["speed"].get<double>(), 0.0015);
    }
    if (e.contains("track")) {
      ASSERT_TRUE(f.track_deg.has_value());
      EXPECT_NEAR(*f.track_deg, e["track"].get<double>(), 1e-3);
    }
    ++compared;
  }
  EXPECT_GT(compared, 0);
  std::cout << c.name << ": " << compared << " epochs compared with gpsd, " << decoded.fixes.size() << " decoded\n";
}

INSTANTIATE_TEST_SUITE_P(GroundTruth, NmeaCapture,
                         ::testing::Values(CaptureCase{"bt451", true}, CaptureCase{"nl2008u", true},
                                           CaptureCase{"humminbird-M37", true}, CaptureCase{"garmin15x", true},
                                           CaptureCase{"haicom-305N", true}, CaptureCase{"rst39", false},
                                           CaptureCase{"bu353-glonass", true}, CaptureCase{"hemi", true},
                                           CaptureCase{"garmin-10x", true}, CaptureCase{"tr737A+", true},
                                           CaptureCase{"motorola-t805", true}),
                         [](const auto& param_info) {
                           std::string n = param_info.param.name;
                           for (char& ch : n) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return n;
                         });

}  // namespace
}  // namespace sleipnir::drivers
