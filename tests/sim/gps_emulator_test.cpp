// GPS emulator -> bytes -> the stack's own decoder: round trips for NCT and NMEA, faults, host
// commands, and the localization fed through the whole chain.

#include "sleipnir/sim/gps_emulator.hpp"

#include <cmath>
#include <numbers>

#include <GeographicLib/LocalCartesian.hpp>
#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/units.hpp"
#include "sleipnir/drivers/byte_stream.hpp"
#include "sleipnir/drivers/gps_decoder.hpp"
#include "sleipnir/drivers/gps_time.hpp"
#include "sleipnir/navigation/gps_localization.hpp"

namespace sleipnir::sim {
namespace {

const navigation::GeodeticPoint kOrigin{35.0, -117.5, 650.0};

/// A straight drive: 4 m/s east, 3 m/s north, climbing 0.1 m/s.
GpsTruth truth_at(double t) {
  return {4.0 * t + 10.0, 3.0 * t - 5.0, 0.1 * t, 4.0, 3.0, 0.1};
}

struct Trip {
  std::vector<drivers::GpsFix> fixes;
  std::vector<double> received_at_s;  // sim time at which each fix came out of the decoder
  drivers::GpsDecodeSummary summary;
};

Trip run_trip(GpsEmulator& emu, double duration_s, double step_s = 0.01) {
  drivers::MemoryStream stream("emulated receiver");
  drivers::GpsDecoder decoder;
  Trip r;
  std::vector<std::uint8_t> buf(1024);
  for (int k = 0; k * step_s <= duration_s + 1e-9; ++k) {
    const double t = k * step_s;
    stream.push(emu.step(t, truth_at(t)));
    while (true) {
      const auto got = stream.read(buf, 0.0);
      if (got.bytes == 0) break;
      const std::size_t before = r.fixes.size();
      decoder.push(std::span(buf.data(), got.bytes), r.fixes);
      r.received_at_s.insert(r.received_at_s.end(), r.fixes.size() - before, t);
    }
  }
  decoder.flush(r.fixes);
  r.received_at_s.resize(r.fixes.size(), duration_s);
  r.summary = decoder.summary();
  return r;
}

void expect_matches_truth(const GpsEmulator& emu, const Trip& r, double position_tol_m, double speed_tol_mps) {
  const GeographicLib::LocalCartesian local(kOrigin.latitude_deg, kOrigin.longitude_deg, kOrigin.height_m);
  for (std::size_t i = 0; i < r.fixes.size(); ++i) {
    const auto& f = r.fixes[i];
    ASSERT_TRUE(f.has_position());
    ASSERT_TRUE(f.time_utc_s.has_value());
    const double te = *f.time_utc_s - emu.options().start_utc_s;  // the epoch's sim time
    EXPECT_NEAR(te, std::round(te * emu.options().rate_hz) / emu.options().rate_hz, 1e-6);
    double e = 0, n = 0, u = 0;
    local.Forward(*f.latitude_deg, *f.longitude_deg, *f.altitude_hae_m, e, n, u);
    const GpsTruth t = truth_at(te);
    EXPECT_NEAR(e, t.east_m, position_tol_m);
    EXPECT_NEAR(n, t.north_m, position_tol_m);
    EXPECT_NEAR(u, t.up_m, position_tol_m);
    EXPECT_NEAR(*f.altitude_hae_m - *f.altitude_msl_m, emu.options().geoid_separation_m, 2e-3);
    EXPECT_NEAR(*f.speed_mps, 5.0, speed_tol_mps);
    EXPECT_NEAR(*f.track_deg, std::atan2(4.0, 3.0) * 180.0 / std::numbers::pi, 0.01);
    EXPECT_EQ(f.quality, drivers::FixQuality::kDgps);
  }
}

TEST(GpsEmulator, NavcomRoundTripIsByteExactToTheDecodersResolution) {
  GpsEmulator emu(kOrigin);  // NCT, 10 Hz, no noise
  const Trip r = run_trip(emu, 3.0);
  EXPECT_EQ(r.summary.protocol, drivers::GpsProtocol::kNavcom);
  ASSERT_EQ(r.fixes.size(), 31u);  // epochs at 0.0, 0.1, ..., 3.0
  EXPECT_EQ(r.summary.bad_checksum, 0u);
  // PVT resolution: 2^-15 arc-second (1 mm), 2^-10 m in height; velocity 0.1 m/s per component.
  expect_matches_truth(emu, r, 2e-3, 0.08);
  // Each fix comes out in the same step its epoch was sent.
  for (std::size_t i = 0; i < r.fixes.size(); ++i) EXPECT_NEAR(r.received_at_s[i], 0.1 * static_cast<double>(i), 1e-9);
}

TEST(GpsEmulator, NmeaRoundTripGgaRmcVtg) {
  GpsEmulatorOptions o;
  o.protocol = "nmea";
  o.rate_hz = 20.0;
  GpsEmulator emu(kOrigin, o);
  const Trip r = run_trip(emu, 2.0);
  EXPECT_EQ(r.summary.protocol, drivers::GpsProtocol::kNmea);
  ASSERT_EQ(r.fixes.size(), 41u);
  EXPECT_EQ(r.summary.units, 3u * 41u);
  expect_matches_truth(emu, r, 2e-3, 1e-3);
  EXPECT_EQ(drivers::iso8601_utc(*r.fixes[1].time_utc_s), "2025-06-15T15:06:40.050Z");
  // After the first cycle the decoder closes each epoch at its VTG: no cycle of latency.
  for (std::size_t i = 1; i < r.fixes.size(); ++i) EXPECT_NEAR(r.received_at_s[i], 0.05 * static_cast<double>(i), 1e-9);
}

TEST(GpsEmulator, DropoutsNoFixSpellsAndCorruptionAreSeenByTheDecoder) {
  GpsEmulatorOptions o;
  o.protocol = "nmea";
  o.dropout_probability = 0.2;
  o.corrupt_byte_probability = 0.002;
  o.seed = 42;
  GpsEmulator emu(kOrigin, o);
  emu.force_no_fix(5.0, 7.0);
  const Trip r = run_trip(emu, 20.0);
  const auto& c = emu.counters();
  EXPECT_EQ(c.epochs, 201u);
  EXPECT_NEAR(static_cast<double>(c.dropped) / static_cast<double>(c.epochs), 0.2, 0.07);
  EXPECT_GT(c.corrupted_bytes, 0u);
  // Every corrupted sentence is refused (a bit flip always changes the XOR, or breaks framing).
  EXPECT_GT(r.summary.bad_checksum + r.summary.truncated, 0u);
  int no_fix = 0, with_position = 0;
  for (const auto& f : r.fixes) {
    if (!f.time_utc_s) continue;
    const double te = *f.time_utc_s - o.start_utc_s;
    if (te >= 5.0 && te < 7.0) {
      EXPECT_FALSE(f.has_position());
      ++no_fix;
    } else if (f.has_position()) {
      ++with_position;
      const double lat = *f.latitude_deg;
      EXPECT_TRUE(std::isfinite(lat));
    }
  }
  EXPECT_GT(no_fix, 10);
  EXPECT_GT(with_position, 100);
}

TEST(GpsEmulator, NoFixSpellsAtTheConfiguredRate) {
  GpsEmulatorOptions o;
  o.no_fix_probability_per_s = 0.05;
  o.no_fix_duration_s = 3.0;
  o.seed = 9;
  GpsEmulator emu(kOrigin, o);
  const Trip r = run_trip(emu, 200.0, 0.1);
  const auto& c = emu.counters();
  // About 200 s * 0.05/s = 10 spells (fewer: a spell cannot begin during one), 3 s each at 10 Hz.
  EXPECT_GT(c.no_fix, 100u);
  EXPECT_LT(c.no_fix, 700u);
  std::size_t decoded_no_fix = 0;
  for (const auto& f : r.fixes) decoded_no_fix += f.mode == drivers::FixMode::kNoFix;
  EXPECT_EQ(decoded_no_fix, c.no_fix);
}

TEST(GpsEmulator, AcknowledgesTheDriversDataRequestsAndTakesTheRate) {
  GpsEmulator emu(kOrigin);
  drivers::NavcomOptions n;
  n.output_interval_s = 0.2;  // 5 Hz
  emu.receive_from_host(drivers::navcom_startup_commands(n));
  EXPECT_EQ(emu.counters().acks, 3u);
  drivers::NavcomDecoder decoder;
  std::vector<drivers::GpsFix> fixes;
  for (int k = 0; k <= 100; ++k) decoder.push(emu.step(k * 0.01, truth_at(k * 0.01)), fixes);
  EXPECT_EQ(decoder.acknowledged(), (std::vector<std::uint8_t>{0x20, 0x20, 0x20}));
  EXPECT_EQ(fixes.size(), 6u);  // 0.0, 0.2, ..., 1.0
}

TEST(GpsEmulator, PlanarTruthFromYawAndSpeed) {
  const GpsTruth t = GpsTruth::planar(1.0, 2.0, std::numbers::pi / 2, 3.0);  // heading north
  EXPECT_NEAR(t.velocity_east_mps, 0.0, 1e-12);
  EXPECT_NEAR(t.velocity_north_mps, 3.0, 1e-12);
  GpsEmulator emu(kOrigin);
  drivers::NavcomDecoder d;
  std::vector<drivers::GpsFix> fixes;
  d.push(emu.step(0.0, t), fixes);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_NEAR(*fixes[0].track_deg, 0.0, 1e-9);  // compass north
  EXPECT_NEAR(*fixes[0].speed_mps, 3.0, 1e-9);
}

TEST(GpsEmulator, RefusesOutOfRangeOptions) {
  GpsEmulatorOptions o;
  o.rate_hz = 50.0;
  EXPECT_THROW(GpsEmulator(kOrigin, o), core::InputError);
  o.rate_hz = 10.0;
  o.protocol = "sirf";
  EXPECT_THROW(GpsEmulator(kOrigin, o), core::InputError);
}

TEST(GpsEmulator, LocalizationFedThroughEmulatorAndDecoderTracksTheTruth) {
  GpsEmulatorOptions o;
  o.position_noise_m = 0.5;
  o.velocity_noise_mps = 0.1;
  o.dropout_probability = 0.1;
  GpsEmulator emu(kOrigin, o);
  drivers::MemoryStream stream;
  drivers::GpsDecoder decoder;
  navigation::GpsLocalization loc(kOrigin);
  std::vector<drivers::GpsFix> fixes;
  std::vector<std::uint8_t> buf(1024);
  double worst_m = 0.0;
  int ok_steps = 0, steps = 0;  // dropouts of 3 epochs in a row make it "dead reckoning" (degraded) briefly
  const double yaw = std::atan2(3.0, 4.0);
  for (int k = 0; k <= 2000; ++k) {  // 20 s at 100 Hz
    const double t = k * 0.01;
    stream.push(emu.step(t, truth_at(t)));
    if (k % 2 == 0) loc.add_odometry(t, 5.0, 0.0);
    for (auto got = stream.read(buf, 0.0); got.bytes > 0; got = stream.read(buf, 0.0)) {
      decoder.push(std::span(buf.data(), got.bytes), fixes);
    }
    for (const auto& f : fixes) loc.add_fix(f, t);
    fixes.clear();
    const auto p = loc.pose(t);
    ASSERT_TRUE(p.has_value());
    if (t > 2.0) {
      const GpsTruth tr = truth_at(t);
      worst_m = std::max(worst_m, std::hypot(p->east_m - tr.east_m, p->north_m - tr.north_m));
      // Course noise: 0.1 m/s per component at 5 m/s is 0.02 rad per epoch.
      EXPECT_NEAR(core::wrap_angle_rad(p->yaw_rad - yaw), 0.0, 0.05);
      const auto health = loc.status(t).health;
      EXPECT_NE(health, navigation::LocalizationHealth::kLost);
      ok_steps += health == navigation::LocalizationHealth::kOk;
      ++steps;
    }
  }
  EXPECT_LT(worst_m, 0.6);
  EXPECT_GT(ok_steps, steps * 9 / 10);
}

// ---- the receiver classes trials run with ----

struct ErrorStats {
  double rms_horizontal_m = 0.0;   // fix minus truth
  double rms_step_m = 0.0;         // epoch-to-epoch change of the error (white noise: sqrt(2) x the error)
  double lost_fraction = 0.0;
  std::uint64_t multipath = 0;
};

// A long standing drive of `seconds` through the receiver and the stack's decoder.
ErrorStats error_stats(const GpsEmulatorOptions& o, double seconds) {
  GpsEmulator emu(kOrigin, o);
  drivers::GpsDecoder decoder;
  const GeographicLib::LocalCartesian local(kOrigin.latitude_deg, kOrigin.longitude_deg, kOrigin.height_m);
  std::vector<drivers::GpsFix> fixes;
  double sum2 = 0.0, step2 = 0.0, prev_e = 0.0, prev_n = 0.0, prev_t = -1.0;
  int n = 0, steps = 0;
  const double dt = 1.0 / o.rate_hz;
  for (int k = 0; k * dt <= seconds; ++k) {
    const double t = k * dt;
    const GpsTruth truth{10.0, -5.0, 1.0, 0.0, 0.0, 0.0};
    const auto bytes = emu.step(t, truth);
    decoder.push(std::span(bytes.data(), bytes.size()), fixes);
    for (const auto& f : fixes) {
      if (!f.has_position()) continue;
      double e = 0, nn = 0, u = 0;
      local.Forward(*f.latitude_deg, *f.longitude_deg, *f.altitude_hae_m, e, nn, u);
      const double ex = e - truth.east_m, ny = nn - truth.north_m;
      sum2 += ex * ex + ny * ny;
      ++n;
      const double te = *f.time_utc_s - o.start_utc_s;
      if (prev_t >= 0.0 && std::abs(te - prev_t - dt) < 1e-3) {
        step2 += (ex - prev_e) * (ex - prev_e) + (ny - prev_n) * (ny - prev_n);
        ++steps;
      }
      prev_e = ex;
      prev_n = ny;
      prev_t = te;
    }
    fixes.clear();
  }
  ErrorStats s;
  s.rms_horizontal_m = std::sqrt(sum2 / std::max(1, n));
  s.rms_step_m = std::sqrt(step2 / std::max(1, steps));
  s.lost_fraction = double(emu.counters().dropped) / double(emu.counters().epochs);
  s.multipath = emu.counters().multipath;
  return s;
}

TEST(GpsReceiverPreset, StarFireClassIsATenthToThreeTenthsOfAMetre) {
  const auto o = gps_receiver_preset("starfire", {}, "test");
  const auto s = error_stats(o, 3600.0);
  EXPECT_GE(s.rms_horizontal_m, 0.1);
  EXPECT_LE(s.rms_horizontal_m, 0.3);
  // The error wanders (a bias over a minute): white noise would change by sqrt(2) times itself per epoch.
  EXPECT_LT(s.rms_step_m, 0.5 * s.rms_horizontal_m);
  EXPECT_GT(s.multipath, 3u);   // a jump every five minutes or so
  EXPECT_NEAR(s.lost_fraction, 0.005, 0.002);
}

TEST(GpsReceiverPreset, APlainReceiverIsOneToThreeMetres) {
  const auto o = gps_receiver_preset("plain", {}, "test");
  EXPECT_FALSE(o.differential);
  const auto s = error_stats(o, 3600.0);
  EXPECT_GE(s.rms_horizontal_m, 1.0);
  EXPECT_LE(s.rms_horizontal_m, 3.0);
  EXPECT_LT(s.rms_step_m, 0.5 * s.rms_horizontal_m);
  EXPECT_GT(s.multipath, 30u);
  EXPECT_NEAR(s.lost_fraction, 0.02, 0.004);
}

TEST(GpsReceiverPreset, IdealIsTheTruthAndAnotherWordIsRefused) {
  auto noisy = gps_receiver_preset("plain", {}, "test");
  noisy.rate_hz = 20.0;
  const auto o = gps_receiver_preset("ideal", noisy, "test");
  EXPECT_EQ(o.rate_hz, 20.0);  // the rest of the receiver is kept
  const auto s = error_stats(o, 60.0);
  EXPECT_LT(s.rms_horizontal_m, 0.01);  // the encoding's resolution only
  EXPECT_EQ(s.lost_fraction, 0.0);
  try {
    gps_receiver_preset("survey", {}, "--gps");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--gps"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'survey'"), std::string::npos) << e.what();
  }
}

TEST(GpsReceiverPreset, TheNoiseIsTheSeedsAlone) {
  auto o = gps_receiver_preset("starfire", {}, "test");
  o.seed = 11;
  auto run = [](const GpsEmulatorOptions& opt) {
    GpsEmulator emu(kOrigin, opt);
    std::vector<std::uint8_t> all;
    for (int k = 0; k <= 600; ++k) {
      const auto b = emu.step(k * 0.1, GpsTruth{1.0, 2.0, 0.0, 0.0, 0.0, 0.0});
      all.insert(all.end(), b.begin(), b.end());
    }
    return all;
  };
  EXPECT_EQ(run(o), run(o));
  auto other = o;
  other.seed = 12;
  EXPECT_NE(run(o), run(other));
}

}  // namespace
}  // namespace sleipnir::sim
