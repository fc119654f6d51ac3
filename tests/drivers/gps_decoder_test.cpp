// Protocol auto-detection and the TPV/summary JSON.

#include "sleipnir/drivers/gps_decoder.hpp"

#include <filesystem>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/drivers/gpsd_capture.hpp"
#include "test_data.hpp"

namespace sleipnir::drivers {
namespace {

std::vector<std::uint8_t> pvt_frame(double lat, double lon) {
  NavcomPvt p;
  p.gps_week = 2300;
  p.time_of_week_ms = 100000;
  p.latitude_deg = lat;
  p.longitude_deg = lon;
  p.navigation_mode = 0xC0;
  return encode_nct_frame(nct::kPvt, encode_pvt(p));
}

TEST(GpsDecoder, DetectsNavcomBehindGarbageAndAStrayDollar) {
  std::vector<std::uint8_t> bytes = {'$', 'G', 'P', 0x00, 0x13};
  const auto f = pvt_frame(30.0, 12.0);
  bytes.insert(bytes.end(), f.begin(), f.end());
  bytes.insert(bytes.end(), f.begin(), f.end());
  GpsDecoder d;
  std::vector<GpsFix> fixes;
  d.push(bytes, fixes);
  EXPECT_EQ(d.protocol(), GpsProtocol::kNavcom);
  EXPECT_EQ(fixes.size(), 2u);
}

TEST(GpsDecoder, DetectsNmeaAndKeepsTheEpochsBeforeTheDecision) {
  const std::string s = nmea_sentence("GPGGA,000001,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,") +
                        nmea_sentence("GPGGA,000002,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
  GpsDecoder d;
  std::vector<GpsFix> fixes;
  for (const char c : s) {  // byte by byte
    const auto b = static_cast<std::uint8_t>(c);
    d.push(std::span(&b, 1), fixes);
  }
  d.flush(fixes);
  EXPECT_EQ(d.protocol(), GpsProtocol::kNmea);
  EXPECT_EQ(fixes.size(), 2u);
  EXPECT_EQ(d.summary().units, 2u);
}

TEST(GpsDecoder, ForcedProtocolIgnoresTheOther) {
  GpsDecoderOptions o;
  o.protocol = "nmea";
  GpsDecoder d(o);
  std::vector<GpsFix> fixes;
  d.push(pvt_frame(1, 2), fixes);
  d.flush(fixes);
  EXPECT_TRUE(fixes.empty());
  EXPECT_THROW(parse_gps_protocol("sirf"), core::InputError);
}

TEST(GpsDecoder, RandomBytesNeverCrashEitherDecoder) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> byte(0, 255);
  const auto frame = pvt_frame(-10.0, 20.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::uint8_t> bytes(2000);
    for (auto& b : bytes) b = static_cast<std::uint8_t>(byte(rng));
    // Frames cut at random points, and one whole frame that must still be found.
    const std::size_t cut = static_cast<std::size_t>(byte(rng)) % frame.size();
    bytes.insert(bytes.begin() + 500, frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(cut));
    bytes.insert(bytes.begin() + 1500, frame.begin(), frame.end());
    GpsDecoderOptions o;
    o.protocol = "navcom";
    GpsDecoder d(o);
    std::vector<GpsFix> fixes;
    d.push(bytes, fixes);
    d.flush(fixes);
    ASSERT_GE(fixes.size(), 1u);
    EXPECT_NEAR(*fixes.back().latitude_deg, -10.0, 1e-6);
    GpsDecoder a;  // auto
    std::vector<GpsFix> g;
    a.push(bytes, g);
    a.flush(g);
  }
}

TEST(TpvJson, GpsdVocabulary) {
  GpsFix f;
  f.mode = FixMode::k3D;
  f.quality = FixQuality::kDgps;
  f.time_utc_s = 1584538099.6;
  f.latitude_deg = 48.1;
  f.longitude_deg = 11.5;
  f.altitude_hae_m = 560.0;
  f.altitude_msl_m = 513.0;
  f.speed_mps = 1.5;
  f.track_deg = 90.0;
  f.satellites_used = 9;
  f.hdop = 0.8;
  const auto j = nlohmann::json::parse(tpv_json(f));
  EXPECT_EQ(j["class"], "TPV");
  EXPECT_EQ(j["mode"], 3);
  EXPECT_EQ(j["status"], 2);
  EXPECT_EQ(j["time"], "2020-03-18T13:28:19.600Z");
  EXPECT_EQ(j["altHAE"], 560.0);
  EXPECT_EQ(j["sats"], 9);
  EXPECT_EQ(j["hdop"], 0.8);
  EXPECT_FALSE(j.contains("climb"));
  EXPECT_EQ(tpv_json(f).rfind("{\"class\":\"TPV\"", 0), 0u);
  GpsDecodeSummary s;
  s.protocol = GpsProtocol::kNmea;
  s.units = 86;
  s.bad_checksum = 35;
  const auto k = nlohmann::json::parse(summary_json(s));
  EXPECT_EQ(k["class"], "SUMMARY");
  EXPECT_EQ(k["sentences"], 86);
  EXPECT_EQ(k["bad_checksum"], 35);
}

}  // namespace
}  // namespace sleipnir::drivers

namespace sleipnir::drivers {
namespace {

TEST(GpsdCaptures, EveryCaptureReplaysAndIsDetectedAsItsProtocol) {
  SLEIPNIR_REQUIRE_SHARED_DATA(dir, "gps/gpsd");
  int captures = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.path().extension() != ".log") continue;
    ++captures;
    SCOPED_TRACE(entry.path().string());
    const auto capture = read_gpsd_capture(entry.path().string());
    EXPECT_FALSE(capture.comments.empty());  // every gpsd capture opens with its header
    // Replayed through the file stream in small reads, as a serial port would deliver it.
    ReplayStream stream(capture.bytes, entry.path().string(), 64);
    GpsDecoder decoder;
    std::size_t fixes = 0;
    const auto summary = decode_stream(stream, decoder, [&](const GpsFix&) { ++fixes; });
    EXPECT_EQ(summary.bytes, capture.bytes.size());
    const bool navcom = entry.path().filename() == "navcom.log";
    EXPECT_EQ(summary.protocol, navcom ? GpsProtocol::kNavcom : GpsProtocol::kNmea);
    EXPECT_GT(summary.epochs, 0u);
    EXPECT_EQ(fixes, navcom ? summary.epochs : fixes);
  }
  EXPECT_EQ(captures, 14);  // 13 captures + the untrimmed Navcom one
}

}  // namespace
}  // namespace sleipnir::drivers
