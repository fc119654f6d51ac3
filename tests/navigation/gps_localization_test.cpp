// GPS + wheel odometry localization: tracking, heading hold, jump rejection, GPS lost.

#include "sleipnir/navigation/gps_localization.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <GeographicLib/LocalCartesian.hpp>
#include <gtest/gtest.h>

#include "sleipnir/core/units.hpp"

namespace sleipnir::navigation {
namespace {

const GeodeticPoint kOrigin{34.5, -117.1, 700.0};

/// A fix at an ENU point (the receiver's view of the truth).
drivers::GpsFix fix_at(double e, double n, double speed_mps, double yaw_rad, double utc_s) {
  static const GeographicLib::LocalCartesian local(kOrigin.latitude_deg, kOrigin.longitude_deg, kOrigin.height_m);
  double lat = 0, lon = 0, h = 0;
  local.Reverse(e, n, 0.0, lat, lon, h);  // on the origin's tangent plane
  drivers::GpsFix f;
  f.mode = drivers::FixMode::k3D;
  f.quality = drivers::FixQuality::kAutonomous;
  f.latitude_deg = lat;
  f.longitude_deg = lon;
  f.speed_mps = speed_mps;
  f.track_deg = core::yaw_rad_to_bearing_deg(yaw_rad);
  f.hdop = 0.8;
  f.time_utc_s = utc_s;
  return f;
}

/// Truth for a drive on a circle of radius R at constant speed, with the steering it needs.
struct Circle {
  double radius_m = 20.0, speed_mps = 5.0, wheelbase_m = 1.25;
  double yaw(double t) const { return speed_mps / radius_m * t; }
  double east(double t) const { return radius_m * std::sin(yaw(t)); }
  double north(double t) const { return radius_m * (1.0 - std::cos(yaw(t))); }
  double steering() const { return std::atan(wheelbase_m / radius_m); }
};

TEST(GpsLocalization, TracksACircleAtControlRateBetweenTenHertzFixes) {
  GpsLocalization loc(kOrigin);
  const Circle c;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.3);
  double worst_m = 0.0, worst_yaw = 0.0;
  for (int k = 0; k <= 1500; ++k) {  // 15 s at 100 Hz
    const double t = k * 0.01;
    if (k % 2 == 0) loc.add_odometry(t, c.speed_mps, c.steering());  // 50 Hz CAN feedback
    if (k % 10 == 0) {                                                 // 10 Hz GPS
      const auto v = loc.add_fix(fix_at(c.east(t) + noise(rng), c.north(t) + noise(rng), c.speed_mps, c.yaw(t), 1e9 + t), t);
      EXPECT_TRUE(v == FixVerdict::kAccepted || v == FixVerdict::kInitialised);
    }
    const auto p = loc.pose(t + 0.005);  // control asks between samples
    ASSERT_TRUE(p.has_value());
    if (t > 3.0) {
      worst_m = std::max(worst_m, std::hypot(p->east_m - c.east(t + 0.005), p->north_m - c.north(t + 0.005)));
      worst_yaw = std::max(worst_yaw, std::abs(core::wrap_angle_rad(p->yaw_rad - c.yaw(t + 0.005))));
    }
  }
  EXPECT_LT(worst_m, 0.5);
  EXPECT_LT(worst_yaw, 0.05);
  EXPECT_EQ(loc.status(15.0).health, LocalizationHealth::kOk);
  EXPECT_NEAR(loc.pose(15.0)->yaw_rate_radps, c.speed_mps / c.radius_m, 1e-9);
}

TEST(GpsLocalization, HeadingHeldWhileStandingStillDespiteNoisyTrack) {
  GpsLocalization loc(kOrigin);
  const double north = std::numbers::pi / 2;
  double t = 0.0;
  for (; t < 5.0; t += 0.1) {  // drive north at 4 m/s
    loc.add_odometry(t, 4.0, 0.0);
    loc.add_fix(fix_at(0.0, 4.0 * t, 4.0, north, t), t);
  }
  ASSERT_TRUE(loc.heading_known());
  const double stop_n = 4.0 * (t - 0.1);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> any_yaw(-3.14, 3.14);
  for (; t < 15.0; t += 0.1) {  // stopped: the receiver's course is noise, its speed tiny
    loc.add_odometry(t, 0.0, 0.0);
    loc.add_fix(fix_at(0.0, stop_n, 0.05, any_yaw(rng), t), t);
  }
  EXPECT_NEAR(loc.pose(t)->yaw_rad, north, 0.02);
  EXPECT_NEAR(loc.pose(t)->speed_mps, 0.0, 0.05);
  EXPECT_EQ(loc.status(t).health, LocalizationHealth::kOk);
}

TEST(GpsLocalization, NoHeadingBeforeMovingIsDegraded) {
  GpsLocalization loc(kOrigin);
  loc.add_fix(fix_at(1.0, 2.0, 0.0, 0.0, 0.0), 0.0);
  const auto s = loc.status(0.1);
  EXPECT_EQ(s.health, LocalizationHealth::kDegraded);
  EXPECT_NE(s.reason.find("heading"), std::string::npos);
}

TEST(GpsLocalization, ImpossibleJumpIsRejectedAndReportedThenTheTrackResumes) {
  GpsLocalization loc(kOrigin);
  double t = 0.0;
  for (; t < 2.0; t += 0.1) loc.add_fix(fix_at(5.0 * t, 0.0, 5.0, 0.0, t), t);
  // A multipath jump of 40 m north in 0.1 s: 400 m/s.
  EXPECT_EQ(loc.add_fix(fix_at(5.0 * t, 40.0, 5.0, 0.0, t), t), FixVerdict::kRejectedJump);
  EXPECT_EQ(loc.rejected_jumps(), 1u);
  const auto s = loc.status(t + 0.01);
  EXPECT_EQ(s.health, LocalizationHealth::kDegraded);
  EXPECT_NE(s.reason.find("jump of 40"), std::string::npos) << s.reason;
  EXPECT_NEAR(loc.pose(t)->north_m, 0.0, 0.3);  // not pulled toward the jump
  t += 0.1;
  EXPECT_EQ(loc.add_fix(fix_at(5.0 * t, 0.0, 5.0, 0.0, t), t), FixVerdict::kAccepted);
  EXPECT_EQ(loc.status(t).health, LocalizationHealth::kOk);
}

TEST(GpsLocalization, PersistentOffsetRestartsTheFilterAfterConfiguredRejections) {
  GpsLocalizationOptions o;
  o.reinit_after_rejections = 3;
  GpsLocalization loc(kOrigin, o);
  loc.add_fix(fix_at(0, 0, 0, 0, 0), 0.0);
  EXPECT_EQ(loc.add_fix(fix_at(500, 0, 0, 0, 1), 0.1), FixVerdict::kRejectedJump);
  EXPECT_EQ(loc.add_fix(fix_at(500, 0, 0, 0, 2), 0.2), FixVerdict::kRejectedJump);
  EXPECT_EQ(loc.add_fix(fix_at(500, 0, 0, 0, 3), 0.3), FixVerdict::kReinitialised);
  EXPECT_NEAR(loc.pose(0.3)->east_m, 500.0, 1e-3);
}

TEST(GpsLocalization, GpsLostAfterTimeoutWhileDeadReckoningCarriesThePose) {
  GpsLocalization loc(kOrigin);
  const Circle c;
  double t = 0.0;
  for (; t < 5.0; t += 0.02) {
    loc.add_odometry(t, c.speed_mps, c.steering());
    if (std::fmod(t + 1e-9, 0.1) < 0.02) loc.add_fix(fix_at(c.east(t), c.north(t), c.speed_mps, c.yaw(t), t), t);
  }
  const double last_fix = t;
  for (; t < last_fix + 2.0; t += 0.02) loc.add_odometry(t, c.speed_mps, c.steering());  // fixes stop
  EXPECT_EQ(loc.status(last_fix + 0.5).health, LocalizationHealth::kDegraded);
  const auto lost = loc.status(t);
  EXPECT_EQ(lost.health, LocalizationHealth::kLost);
  EXPECT_NE(lost.reason.find("GPS lost"), std::string::npos);
  // Two seconds (10 m of arc) on wheel odometry alone.
  const auto p = loc.pose(t);
  EXPECT_LT(std::hypot(p->east_m - c.east(t), p->north_m - c.north(t)), 0.5);
}

TEST(GpsLocalization, NoFixEpochsAreIgnoredAndDuplicatesOnlyRefineSpeed) {
  GpsLocalization loc(kOrigin);
  drivers::GpsFix none;
  none.mode = drivers::FixMode::kNoFix;
  EXPECT_EQ(loc.add_fix(none, 0.0), FixVerdict::kNoPosition);
  EXPECT_FALSE(loc.pose(0.0).has_value());
  EXPECT_EQ(loc.status(0.0).health, LocalizationHealth::kLost);
  auto f = fix_at(3, 4, 0, 0, 100.0);
  loc.add_fix(f, 0.0);
  f.latitude_deg = *f.latitude_deg + 1e-4;  // same epoch time: position not applied again
  EXPECT_EQ(loc.add_fix(f, 0.05), FixVerdict::kDuplicate);
  EXPECT_NEAR(loc.pose(0.05)->north_m, 4.0, 1e-6);
}

TEST(GpsLocalization, RefusesInvalidOptions) {
  GpsLocalizationOptions o;
  o.wheelbase_m = -1.0;
  EXPECT_THROW(GpsLocalization(kOrigin, o), core::InputError);
}

}  // namespace
}  // namespace sleipnir::navigation
