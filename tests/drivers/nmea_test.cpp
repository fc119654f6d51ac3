// NMEA 0183 framing, checksums, resynchronisation and epoch assembly.

#include "sleipnir/drivers/nmea.hpp"

#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <fmt/format.h>

#include "gpsd_oracle.hpp"
#include "test_data.hpp"

namespace sleipnir::drivers {
namespace {

std::vector<GpsFix> decode(const std::string& text, NmeaDecoder& d) {
  std::vector<GpsFix> fixes;
  d.push(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()), fixes);
  d.flush(fixes);
  return fixes;
}

const std::string kGga = nmea_sentence("GPGGA,123519.00,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
const std::string kRmc = nmea_sentence("GPRMC,123519.00,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W");

TEST(NmeaChecksum, KnownSentence) {
  // The NMEA standard's example GGA.
  EXPECT_EQ(nmea_checksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"), 0x47);
  EXPECT_EQ(nmea_sentence("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n");
}

TEST(NmeaDecoder, OneEpochFromGgaAndRmc) {
  NmeaDecoder d;
  const auto fixes = decode(kGga + kRmc, d);
  ASSERT_EQ(fixes.size(), 1u);
  const GpsFix& f = fixes[0];
  EXPECT_EQ(f.mode, FixMode::k3D);
  EXPECT_EQ(f.quality, FixQuality::kAutonomous);
  EXPECT_NEAR(*f.latitude_deg, 48.0 + 7.038 / 60.0, 1e-12);
  EXPECT_NEAR(*f.longitude_deg, 11.0 + 31.0 / 60.0, 1e-12);
  EXPECT_NEAR(*f.altitude_msl_m, 545.4, 1e-9);
  EXPECT_NEAR(*f.altitude_hae_m, 545.4 + 46.9, 1e-9);
  EXPECT_NEAR(*f.speed_mps, 22.4 * 1852.0 / 3600.0, 1e-9);
  EXPECT_NEAR(*f.track_deg, 84.4, 1e-9);
  EXPECT_EQ(*f.satellites_used, 8);
  EXPECT_NEAR(*f.hdop, 0.9, 1e-12);
  EXPECT_EQ(iso8601_utc(*f.time_utc_s), "1994-03-23T12:35:19.000Z");
  EXPECT_EQ(d.stats().sentences, 2u);
  EXPECT_EQ(d.stats().epochs, 1u);
}

TEST(NmeaDecoder, ANegativeSpeedOrACourseOutsideTheCircleIsDroppedAndListedTheEpochKept) {
  NmeaDecoder d;
  const auto fixes = decode(kGga + nmea_sentence("GPRMC,123519.00,A,4807.038,N,01131.000,E,-5.0,-400.0,230394,003.1,W") +
                                nmea_sentence("GPVTG,360.0,T,,M,-1.0,N,,K,A") + nmea_sentence("GPHDT,400.0,T"),
                            d);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_TRUE(fixes[0].has_position());  // the epoch is kept
  EXPECT_FALSE(fixes[0].speed_mps);
  EXPECT_FALSE(fixes[0].track_deg);
  EXPECT_FALSE(fixes[0].heading_deg);
  ASSERT_EQ(d.problems().size(), 5u);
  EXPECT_NE(d.problems()[0].reason.find("GPRMC speed -5.0 kn is negative"), std::string::npos) << d.problems()[0].reason;
  EXPECT_NE(d.problems()[1].reason.find("GPRMC course -400.0 deg is outside [0, 360)"), std::string::npos);
  EXPECT_NE(d.problems()[2].reason.find("GPVTG course 360.0 deg"), std::string::npos);
  EXPECT_NE(d.problems()[3].reason.find("GPVTG speed -1.0 kn"), std::string::npos);
  EXPECT_NE(d.problems()[4].reason.find("GPHDT heading 400.0 deg"), std::string::npos);
  EXPECT_EQ(d.stats().malformed, 5u);
}

TEST(NmeaDecoder, TalkersAndSentenceTypes) {
  struct Case {
    const char* body;
    const char* what;
  };
  // Each case is a whole epoch from one talker; every field the sentence carries lands in the fix.
  NmeaDecoder d;
  const std::string text =
      nmea_sentence("GNRMC,010203.50,A,3000.0000,S,02000.0000,W,1.0,90.0,010125,,,D") +
      nmea_sentence("GNGSA,A,3,01,02,03,,,,,,,,,,1.8,1.0,1.5") + nmea_sentence("GLGSA,A,3,65,66,,,,,,,,,,,1.8,1.0,1.5") +
      nmea_sentence("GAGST,010203.50,1.2,0.5,0.4,30.0,0.45,0.35,0.9") + nmea_sentence("BDHDT,271.5,T") +
      nmea_sentence("GBZDA,010203.50,01,01,2025,00,00") +
      nmea_sentence("INGLL,3000.0100,S,02000.0000,W,010204.50,A,A");  // next epoch
  const auto fixes = decode(text, d);
  ASSERT_EQ(fixes.size(), 2u);
  const GpsFix& f = fixes[0];
  EXPECT_EQ(f.mode, FixMode::k3D);  // from GSA
  EXPECT_EQ(f.quality, FixQuality::kDgps);  // RMC mode letter D
  EXPECT_NEAR(*f.latitude_deg, -30.0, 1e-12);
  EXPECT_NEAR(*f.longitude_deg, -20.0, 1e-12);
  EXPECT_EQ(*f.satellites_used, 5);  // both GSAs
  EXPECT_NEAR(*f.pdop, 1.8, 1e-12);
  EXPECT_NEAR(*f.latitude_sigma_m, 0.45, 1e-12);
  EXPECT_NEAR(*f.longitude_sigma_m, 0.35, 1e-12);
  EXPECT_NEAR(*f.altitude_sigma_m, 0.9, 1e-12);
  EXPECT_NEAR(*f.heading_deg, 271.5, 1e-12);
  EXPECT_EQ(iso8601_utc(*f.time_utc_s), "2025-01-01T01:02:03.500Z");
  // The GLL epoch keeps the date and is a 2D fix without altitude.
  EXPECT_EQ(iso8601_utc(*fixes[1].time_utc_s), "2025-01-01T01:02:04.500Z");
  EXPECT_EQ(fixes[1].mode, FixMode::k3D);  // RMC/GLL-only epoch keeps the previous 3D
  EXPECT_NEAR(*fixes[1].speed_mps, 18.47, 0.02);  // derived: 0.01 arc-minute of latitude (18.47 m at 30 S) in 1 s
  EXPECT_TRUE(fixes[1].speed_derived);
}

TEST(NmeaDecoder, RtkQualitiesAndNoFix) {
  NmeaDecoder d;
  const auto fixes = decode(nmea_sentence("GPGGA,000001,4807.038,N,01131.000,E,4,12,0.5,545.4,M,46.9,M,1.0,0001") +
                                nmea_sentence("GPGGA,000002,4807.038,N,01131.000,E,5,12,0.5,545.4,M,46.9,M,1.0,0001") +
                                nmea_sentence("GPGGA,000003,,,,,0,00,99.9,,,,,,") + nmea_sentence("GPRMC,000004,V,,,,,,,,,,N"),
                            d);
  ASSERT_EQ(fixes.size(), 4u);
  EXPECT_EQ(fixes[0].quality, FixQuality::kRtkFixed);
  EXPECT_EQ(gpsd_status(fixes[0].quality), 3);
  EXPECT_EQ(fixes[1].quality, FixQuality::kRtkFloat);
  EXPECT_EQ(gpsd_status(fixes[1].quality), 4);
  EXPECT_EQ(fixes[2].mode, FixMode::kNoFix);
  EXPECT_FALSE(fixes[2].has_position());
  EXPECT_EQ(fixes[3].mode, FixMode::kNoFix);
}

TEST(NmeaFraming, BadChecksumIsDroppedAndCountedTheNextSentenceSurvives) {
  std::string bad = kGga;
  bad[bad.size() - 3] = bad[bad.size() - 3] == '0' ? '1' : '0';
  NmeaDecoder d;
  const auto fixes = decode(bad + kRmc, d);
  EXPECT_EQ(d.stats().bad_checksum, 1u);
  EXPECT_EQ(d.stats().sentences, 1u);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_EQ(fixes[0].mode, FixMode::k2D);  // RMC alone
  ASSERT_EQ(d.problems().size(), 1u);
  EXPECT_EQ(d.problems()[0].offset, 0u);
  EXPECT_NE(d.problems()[0].reason.find("bad checksum"), std::string::npos);
}

TEST(NmeaFraming, GarbageTruncationAndGluedSentences) {
  // Garbage before, a sentence cut off by the next "$" (glued), one cut by a line end, binary junk.
  const std::string cut = kGga.substr(0, 30);
  const std::string text = "xx\x01\xff junk " + cut + kRmc + cut + "\r\n" + std::string("\x00\x02\x99", 3) + kGga;
  NmeaDecoder d;
  d.record_sentences(true);
  const auto fixes = decode(text, d);
  EXPECT_EQ(d.stats().truncated, 2u);
  EXPECT_EQ(d.stats().bad_checksum, 0u);
  ASSERT_EQ(d.recorded().size(), 2u);
  EXPECT_EQ(d.recorded()[0] + "\r\n", kRmc);
  EXPECT_EQ(d.recorded()[1] + "\r\n", kGga);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_EQ(fixes[0].mode, FixMode::k3D);
}

TEST(NmeaFraming, MissingChecksumRefusedOrAcceptedBySetting) {
  const std::string text = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,\r\n";
  NmeaDecoder strict;
  EXPECT_TRUE(decode(text, strict).empty());
  EXPECT_EQ(strict.stats().truncated, 1u);
  NmeaOptions lenient;
  lenient.accept_missing_checksum = true;
  NmeaDecoder d(lenient);
  const auto fixes = decode(text, d);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_EQ(d.stats().missing_checksum_accepted, 1u);
  EXPECT_NEAR(*fixes[0].altitude_msl_m, 545.4, 1e-9);
}

TEST(NmeaFraming, OverlongLineIsGarbage) {
  NmeaDecoder d;
  const auto fixes = decode("$GPGGA," + std::string(300, '1') + "\r\n" + kGga, d);
  EXPECT_EQ(d.stats().truncated, 1u);
  EXPECT_EQ(fixes.size(), 1u);
}

TEST(NmeaDecoder, EpochIsEmittedAtTheLearnedCycleEndNotOneCycleLate) {
  NmeaDecoder d;
  std::vector<GpsFix> fixes;
  auto push = [&](const std::string& s) { d.push(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), fixes); };
  for (int i = 0; i < 3; ++i) {
    const std::string t = fmt::format("1200{:02d}.00", i);
    push(nmea_sentence(std::string("GPGGA,") + t + ",4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"));
    push(nmea_sentence(std::string("GPRMC,") + t + ",A,4807.038,N,01131.000,E,0.0,0.0,230394,,"));
    push(nmea_sentence("GPVTG,0.0,T,,M,0.0,N,0.0,K,A"));
  }
  // Epoch 0 closes when epoch 1 starts; from then on the VTG (the cycle's last sentence) closes it.
  EXPECT_EQ(fixes.size(), 3u);
}

TEST(NmeaDecoder, RandomGarbageAndTruncationsNeverCrashAndGoodSentencesSurvive) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 40);
  std::string text;
  int good = 0;
  for (int i = 0; i < 300; ++i) {
    for (int k = len(rng); k > 0; --k) {
      char c = static_cast<char>(byte(rng));
      if (c == '$' || c == '!') c = '#';
      text += c;
    }
    text += "\r\n";
    if (i % 3 == 0) {
      text += kGga.substr(0, static_cast<std::size_t>(len(rng)));  // a truncation
      text += "\n";
    } else {
      text += kGga;
      ++good;
    }
  }
  NmeaDecoder d;
  d.record_sentences(true);
  decode(text, d);
  EXPECT_EQ(d.recorded().size(), static_cast<std::size_t>(good));
  EXPECT_EQ(d.stats().bad_checksum, 0u);
}

TEST(NmeaCorruptCapture, Gp320fwCountsAndGoodEpochs) {
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/gp-320fw-2019-04-07-coldboot.log");
  const auto decoded = testing::decode_capture(log.string());
  const auto echoed = testing::gpsd_echoed_sentences(log.string() + ".chk");
  // Exactly the sentences gpsd accepted (and echoed), in order: every good sentence, none of the bad.
  EXPECT_EQ(decoded.sentences, echoed);
  EXPECT_EQ(echoed.size(), 91u);
  // README: 35 bad-checksum and 11 checksum-less sentences, 46 refused in all. Our framer splits
  // a line at a second "$": 5 lines hold two sentences, so the first of each is truncated (no
  // checksum before the next "$") and the second is checked on its own; per sentence this gives
  // 36 with a wrong checksum and 10 ended without one (3 cut by "$", 2 glued valid GSAs that
  // never reached their line end, 5 cut by the line end).
  EXPECT_EQ(decoded.summary.bad_checksum + decoded.summary.truncated, 35u + 11u);
  EXPECT_EQ(decoded.summary.bad_checksum, 36u);
  EXPECT_EQ(decoded.summary.truncated, 10u);
  // The one timed 3D fix gpsd reports (later TPVs of that second, after the reboot, say no fix).
  std::ifstream chk(log.string() + ".chk");
  std::vector<nlohmann::json> expected;
  for (std::string line; std::getline(chk, line);) {
    if (line.rfind("{\"class\":\"TPV\"", 0) != 0) continue;
    auto j = nlohmann::json::parse(line);
    if (j.contains("time") && j["mode"].get<int>() >= 2) expected.push_back(j);
  }
  ASSERT_EQ(expected.size(), 1u);
  int three_d = 0;
  for (const auto& f : decoded.fixes) {
    if (f.mode == FixMode::k3D) {
      ++three_d;
      EXPECT_NEAR(*f.latitude_deg, 48.149988, 2e-6);
      EXPECT_NEAR(*f.longitude_deg, 11.584663, 2e-6);
    }
  }
  // gpsd's four mode-3 TPV lines are two epochs (GGA 000343.03 and 000345.03) reported twice each.
  EXPECT_EQ(three_d, 2);
  bool found = false;
  for (const auto& f : decoded.fixes) {
    if (f.time_utc_s && iso8601_utc(*f.time_utc_s) == expected[0]["time"].get<std::string>()) {
      found = true;
      EXPECT_NEAR(*f.latitude_deg, expected[0]["lat"].get<double>(), 1e-6);
      EXPECT_NEAR(*f.longitude_deg, expected[0]["lon"].get<double>(), 1e-6);
      EXPECT_NEAR(*f.altitude_msl_m, expected[0]["altMSL"].get<double>(), 0.01);
      EXPECT_NEAR(*f.altitude_hae_m, expected[0]["altHAE"].get<double>(), 0.01);
    }
  }
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace sleipnir::drivers

namespace sleipnir::drivers {
namespace {

TEST(NmeaHemiCapture, NoFixEpochsAndHdtHeadingsMatchGpsdAtt) {
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/hemi.log");
  const auto decoded = testing::decode_capture(log.string());
  std::vector<double> ours;
  int no_fix = 0;
  for (const auto& f : decoded.fixes) {
    if (f.heading_deg) ours.push_back(*f.heading_deg);
    if (f.mode == FixMode::kNoFix) {
      ++no_fix;
      EXPECT_FALSE(f.has_position());
    }
  }
  std::ifstream chk(log.string() + ".chk");
  std::vector<double> gpsd;
  for (std::string line; std::getline(chk, line);) {
    if (line.rfind("{\"class\":\"ATT\"", 0) == 0) gpsd.push_back(nlohmann::json::parse(line)["heading"].get<double>());
  }
  ASSERT_EQ(gpsd.size(), 4u);
  ASSERT_EQ(ours.size(), gpsd.size());
  for (std::size_t i = 0; i < ours.size(); ++i) EXPECT_NEAR(ours[i], gpsd[i], 1e-3);
  EXPECT_GT(no_fix, 190);  // 215 GGA epochs, mostly quality 0 with empty fields
}

}  // namespace
}  // namespace sleipnir::drivers
