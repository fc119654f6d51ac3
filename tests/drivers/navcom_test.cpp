// Navcom NCT: framing, block decoding and the host's data request, against navcom.log and gpsd.

#include "sleipnir/drivers/navcom.hpp"

#include "sleipnir/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include <gtest/gtest.h>

#include "gpsd_oracle.hpp"
#include "test_data.hpp"

namespace sleipnir::drivers {
namespace {

TEST(NavcomCapture, SixPvtEpochsMatchGpsdPositionsWithTheTrueUtc) {
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/navcom.log");
  const auto capture = read_gpsd_capture(log.string());
  EXPECT_EQ(capture.header_bytes, 247u);
  EXPECT_EQ(capture.bytes.size(), 6380u);
  GpsDecoder decoder;  // auto-detect
  std::vector<GpsFix> fixes;
  decoder.push(capture.bytes, fixes);
  decoder.flush(fixes);
  EXPECT_EQ(decoder.protocol(), GpsProtocol::kNavcom);
  const auto& st = decoder.navcom().stats();
  // 77 frames, all good (README); the capture ends inside a 78th, a seventh PVT.
  EXPECT_EQ(st.frames, 77u);
  EXPECT_EQ(st.bad_checksum, 0u);
  EXPECT_EQ(st.truncated, 1u);
  EXPECT_EQ(st.acks, 3u);
  ASSERT_EQ(decoder.navcom().acknowledged().size(), 3u);
  EXPECT_EQ(decoder.navcom().acknowledged()[0], nct::kDataRequest);

  const auto expected = testing::gpsd_epochs(log.string() + ".chk");
  ASSERT_EQ(expected.size(), 6u);
  ASSERT_EQ(fixes.size(), 6u);
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    const auto& e = expected[i];
    const GpsFix& f = fixes[i];
    SCOPED_TRACE(e["time"].get<std::string>());
    EXPECT_EQ(static_cast<int>(f.mode), e["mode"].get<int>());
    EXPECT_EQ(gpsd_status(f.quality), e["status"].get<int>());  // DGPS
    EXPECT_NEAR(*f.latitude_deg, e["lat"].get<double>(), 1e-6);
    EXPECT_NEAR(*f.longitude_deg, e["lon"].get<double>(), 1e-6);
    EXPECT_NEAR(*f.altitude_hae_m, e["altHAE"].get<double>(), 0.01);
    EXPECT_NEAR(*f.altitude_msl_m, e["altMSL"].get<double>(), 0.01);
    // GPS week 1410, TOW 123624 s + i is 10:20:24 GPS = 10:20:10 UTC (GPS - UTC = 14 s in 2007);
    // gpsd assumed 18 leap seconds and wrote 4 s earlier.
    ASSERT_TRUE(f.time_utc_s.has_value());
    EXPECT_EQ(iso8601_utc(*f.time_utc_s), "2007-01-15T10:20:" + std::to_string(10 + i) + ".000Z");
    const auto gpsd_time = e["time"].get<std::string>();
    EXPECT_EQ(std::stoi(gpsd_time.substr(17, 2)) + 4, 10 + static_cast<int>(i));
    // Velocity at gpsd's 0.1 m/s scale, where gpsd gives the components.
    if (e.contains("velN")) {
      EXPECT_NEAR(*f.velocity_north_mps, e["velN"].get<double>(), 1e-9);
    }
    if (e.contains("velE")) {
      EXPECT_NEAR(*f.velocity_east_mps, e["velE"].get<double>(), 1e-9);
    }
    EXPECT_NEAR(*f.hdop, 1.0, 1e-9);
    EXPECT_NEAR(*f.pdop, 2.0, 1e-9);
  }
  // Channel status: 12 channel records, 9 used (gpsd's SKY uSat), identification strings.
  ASSERT_TRUE(decoder.navcom().channel_status().has_value());
  EXPECT_EQ(decoder.navcom().channel_status()->channels, 12);
  EXPECT_EQ(decoder.navcom().channel_status()->satellites_used, 9);
  EXPECT_EQ(fixes[1].satellites_used, 9);
  // Identification, field by field as gpsd reads it: gpsd logs "Black Box GIS (LBM) M-ASIC Ver.
  // 3.0.45, DC S/N: 45716.3, RF S/N: 45253.0, Build ID: DAT 060302.1151, Boot software:
  // BootBlockV 0.040, IOP Ver.: 2.9.0, PIC: 8, IOP Build ID:  xxx041102.0953" for this block.
  ASSERT_TRUE(decoder.navcom().identification().has_value());
  const auto& id = *decoder.navcom().identification();
  EXPECT_STREQ(navcom_engine_name(id.engine_config), "Black Box GIS (LBM)");
  EXPECT_STREQ(navcom_asic_name(id.asic), "M-ASIC");
  EXPECT_EQ(id.software_major, 3);
  EXPECT_EQ(id.software_minor, 0);
  EXPECT_EQ(id.software_build, 45);
  EXPECT_EQ(id.dc_serial, 45716);
  EXPECT_EQ(id.dc_class, 3);
  EXPECT_EQ(id.rf_serial, 45253);
  EXPECT_EQ(id.rf_class, 0);
  EXPECT_EQ(id.software_id, "DAT 060302.1151");
  EXPECT_EQ(id.boot_software, "BootBlockV 0.040") << "16 characters, not the byte after them";
  ASSERT_TRUE(id.has_iop);
  EXPECT_EQ(id.iop_major, 2);
  EXPECT_EQ(id.iop_minor, 9);
  EXPECT_EQ(id.iop_build, 0);
  EXPECT_EQ(id.pic_version, 8);
  EXPECT_EQ(id.iop_software_id, " xxx041102.0953");
}

TEST(NavcomIdentification, TheBytesOfNavcomLogsBlockWithAndWithoutTheIop) {
  // navcom.log's 0xAE payload (71 bytes: with the I/O processor's fields), byte for byte.
  const std::vector<std::uint8_t> with_iop = {
      0x08, 0x04, 0x03, 0x00, 0x94, 0xb2, 0x03, 0xc5, 0xb0, 0x00, 'D',  'A',  'T',  ' ',  '0',  '6',  '0',  '3',
      '0',  '2',  '.',  '1',  '1',  '5',  '1',  0x00, 'B',  'o',  'o',  't',  'B',  'l',  'o',  'c',  'k',  'V',
      ' ',  '0',  '.',  '0',  '4',  '0',  0x40, 0xfe, 0x2e, 0x70, 0x00, 0x01, 0xe2, 0xe7, 0x02, 0x09, ' ',  'x',
      'x',  'x',  '0',  '4',  '1',  '1',  '0',  '2',  '.',  '0',  '9',  '5',  '3',  0x00, 0x08, 0x2d, 0x00};
  ASSERT_EQ(with_iop.size(), 71u);
  auto id = decode_identification(with_iop);
  ASSERT_TRUE(id);
  EXPECT_EQ(id->software_build, 0x2d);
  EXPECT_EQ(id->pic_version, 8);
  // The same engine without an IOP: length 0x37 (51 payload bytes), the build number at byte 50.
  std::vector<std::uint8_t> without(with_iop.begin(), with_iop.begin() + 51);
  without[50] = 0x2d;
  id = decode_identification(without);
  ASSERT_TRUE(id);
  EXPECT_FALSE(id->has_iop);
  EXPECT_EQ(id->software_build, 45);
  EXPECT_EQ(id->boot_software, "BootBlockV 0.040");
  // Neither layout: refused, not guessed at.
  EXPECT_FALSE(decode_identification(std::vector<std::uint8_t>(with_iop.begin(), with_iop.begin() + 60)));
  EXPECT_FALSE(decode_identification(std::vector<std::uint8_t>(10, 0)));
  EXPECT_STREQ(navcom_engine_name(0x42), "?");
}

TEST(NavcomCapture, UntrimmedHistoryCaptureGives22Epochs) {
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/history-7c78d5fdc/navcom.log");
  const auto capture = read_gpsd_capture(log.string());
  NavcomDecoder decoder;
  std::vector<GpsFix> fixes;
  decoder.push(capture.bytes, fixes);
  decoder.flush(fixes);
  EXPECT_EQ(fixes.size(), 22u);
  EXPECT_EQ(decoder.stats().bad_checksum, 0u);
  // 2015's expected output: positions only (its times and velocities are wrong, README).
  const auto expected = testing::gpsd_epochs(log.string() + ".chk");
  ASSERT_EQ(expected.size(), fixes.size());
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    EXPECT_NEAR(*fixes[i].latitude_deg, expected[i]["lat"].get<double>(), 1e-6);
    EXPECT_NEAR(*fixes[i].longitude_deg, expected[i]["lon"].get<double>(), 1e-6);
  }
  EXPECT_EQ(iso8601_utc(*fixes.back().time_utc_s), "2007-01-15T10:20:31.000Z");
}

TEST(NctFramer, ResynchronisesAfterGarbageFalseStartsAndBadFrames) {
  const std::vector<std::uint8_t> payload = {1, 2, 3, 4, 5};
  const auto good = encode_nct_frame(0x42, payload);
  std::vector<std::uint8_t> bad_ck(good), bad_end(good);
  bad_ck.rbegin()[1] = static_cast<std::uint8_t>(bad_ck.rbegin()[1] ^ 0xFF);
  bad_end.rbegin()[0] = 0x04;
  std::vector<std::uint8_t> stream = {0x00, 0x02, 0x99, 0x02, 0x99, 0x66};  // garbage and two false starts
  stream.insert(stream.end(), bad_ck.begin(), bad_ck.end());
  stream.insert(stream.end(), good.begin(), good.end());
  stream.insert(stream.end(), bad_end.begin(), bad_end.end());
  stream.insert(stream.end(), good.begin(), good.end());
  NavcomOptions opts;
  NctFramer framer(opts);
  std::vector<NctFrame> frames;
  // Byte by byte: a frame split over reads must come out the same.
  for (const std::uint8_t b : stream) framer.push(std::span(&b, 1), frames);
  framer.flush(frames);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].id, 0x42);
  EXPECT_EQ(frames[0].payload, payload);
  EXPECT_EQ(frames[0].offset, 6u + bad_ck.size());
  EXPECT_EQ(framer.stats().bad_checksum, 1u);
  EXPECT_EQ(framer.stats().bad_end, 1u);
  // The false start "02 99 02 99 66 ..." reads a length from the next frame's bytes: a bad length.
  EXPECT_GE(framer.stats().garbage_bytes, 3u);
  EXPECT_EQ(framer.stats().truncated, 0u);
}

TEST(NctFramer, RejectsLengthBelowFourAndCountsAFrameCutByTheEnd) {
  std::vector<std::uint8_t> stream = {0x02, 0x99, 0x66, 0x42, 0x03, 0x00, 0x00, 0x03};
  const auto good = encode_nct_frame(0x42, std::vector<std::uint8_t>{9});
  stream.insert(stream.end(), good.begin(), good.end() - 3);
  NctFramer framer;
  std::vector<NctFrame> frames;
  framer.push(stream, frames);
  framer.flush(frames);
  EXPECT_TRUE(frames.empty());
  EXPECT_EQ(framer.stats().bad_length, 1u);
  EXPECT_EQ(framer.stats().truncated, 1u);
  ASSERT_FALSE(framer.problems().empty());
  EXPECT_EQ(framer.problems()[0].offset, 0u);
  EXPECT_NE(framer.problems()[0].reason.find("length 3"), std::string::npos);
}

// A corrupt header whose length (2044, the longest accepted) runs over good frames: inserted at
// every offset of navcom.log, it costs at most the one frame it lands inside (and that frame's
// epoch, when it is a PVT); before, the framer waited for the claimed length and, 1565 bytes
// before the end, lost 11 frames and 2 epochs.
TEST(NctFramer, ABadLengthAtEveryOffsetOfNavcomLogLosesAtMostTheFrameItLandsIn) {
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/navcom.log");
  const auto bytes = read_gpsd_capture(log.string()).bytes;
  NctFramer clean;
  std::vector<NctFrame> frames;
  clean.push(bytes, frames);
  clean.flush(frames);
  ASSERT_EQ(frames.size(), 77u);
  const std::uint8_t bad[] = {kNctStx, kNctSync1, kNctSync2, nct::kPvt, 0xFC, 0x07};  // length 2044
  for (std::size_t at = 0; at <= bytes.size(); ++at) {
    std::vector<std::uint8_t> corrupted(bytes.begin(), bytes.begin() + std::ptrdiff_t(at));
    corrupted.insert(corrupted.end(), std::begin(bad), std::end(bad));
    corrupted.insert(corrupted.end(), bytes.begin() + std::ptrdiff_t(at), bytes.end());
    // The frame the insertion lands strictly inside, if any.
    const NctFrame* inside = nullptr;
    for (const auto& f : frames) {
      if (f.offset < at && at < f.offset + f.payload.size() + 8) inside = &f;
    }
    // In reads of 64 bytes, as a serial port delivers them.
    NctFramer framer;
    NavcomDecoder decoder;
    std::vector<NctFrame> found;
    std::vector<GpsFix> fixes;
    for (std::size_t i = 0; i < corrupted.size(); i += 64) {
      const auto read = std::span(corrupted).subspan(i, std::min<std::size_t>(64, corrupted.size() - i));
      framer.push(read, found);
      decoder.push(read, fixes);
    }
    framer.flush(found);
    decoder.flush(fixes);
    // Every frame the insertion does not land inside is found where it now lies, whole. (The one
    // it lands inside is lost, or, once in a while, the 8-bit checksum and the ETX pass by chance
    // with the six bytes in it: a frame with a wrong payload, which no framer can tell.)
    std::size_t kept = 0;
    for (const auto& f : frames) {
      if (&f == inside) continue;
      const std::uint64_t now_at = f.offset >= at ? f.offset + sizeof bad : f.offset;
      const auto it = std::find_if(found.begin(), found.end(), [&](const NctFrame& g) { return g.offset == now_at; });
      ASSERT_NE(it, found.end()) << "bad header at byte " << at << ": the frame at byte " << f.offset << " was lost";
      ASSERT_EQ(it->payload, f.payload) << "bad header at byte " << at;
      ++kept;
    }
    ASSERT_EQ(kept, inside ? 76u : 77u);
    ASSERT_GE(fixes.size(), inside && inside->id == nct::kPvt ? 5u : 6u) << "bad header at byte " << at;
  }
}

TEST(NctFramer, FramesInsideALengthCutByTheEndOfTheStreamAreStillFound) {
  const auto a = encode_nct_frame(0x42, std::vector<std::uint8_t>{1, 2, 3});
  const auto b = encode_nct_frame(0x43, std::vector<std::uint8_t>{4, 5});
  std::vector<std::uint8_t> stream = {kNctStx, kNctSync1, kNctSync2, 0x41, 0x00, 0x04};  // claims 1024 bytes
  stream.insert(stream.end(), a.begin(), a.end());
  stream.insert(stream.end(), b.begin(), b.end());
  NctFramer framer;
  std::vector<NctFrame> frames;
  for (const std::uint8_t byte : stream) framer.push(std::span(&byte, 1), frames);
  // As soon as the first good frame inside it is whole, the lie is known: no waiting for 1024 bytes.
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].id, 0x42);
  EXPECT_EQ(frames[0].offset, 6u);
  EXPECT_EQ(frames[1].id, 0x43);
  EXPECT_EQ(framer.stats().bad_length, 1u);
  ASSERT_FALSE(framer.problems().empty());
  EXPECT_NE(framer.problems()[0].reason.find("claims 1028 bytes, running past the frame at byte 6"), std::string::npos)
      << framer.problems()[0].reason;
  framer.flush(frames);
  EXPECT_EQ(frames.size(), 2u);
  EXPECT_EQ(framer.stats().truncated, 0u);
}

TEST(NavcomPvt, EncodeDecodeRoundTripKeepsSubMillimetrePositions) {
  NavcomPvt p;
  p.gps_week = 2300;
  p.time_of_week_ms = 345678900;
  p.latitude_deg = -33.8567844123;
  p.longitude_deg = 151.2152967456;
  p.navigation_mode = 0xC1;
  p.ellipsoid_height_m = 58.123;
  p.msl_altitude_m = 35.5;
  p.velocity_north_mps = -3.2;
  p.velocity_east_mps = 4.5;
  p.velocity_up_mps = 0.1;
  p.hdop = 0.9;
  p.pdop = 1.6;
  const auto q = decode_pvt(encode_pvt(p));
  ASSERT_TRUE(q.has_value());
  EXPECT_EQ(q->gps_week, 2300);
  EXPECT_EQ(q->time_of_week_ms, 345678900u);
  // 2^-15 arc-second is 0.94 mm of latitude.
  EXPECT_NEAR(q->latitude_deg, p.latitude_deg, 1.0 / 32768 / 3600);
  EXPECT_NEAR(q->longitude_deg, p.longitude_deg, 1.0 / 32768 / 3600);
  EXPECT_NEAR(q->ellipsoid_height_m, 58.123, 1.0 / 1024);
  EXPECT_NEAR(q->velocity_east_mps, 4.5, 1e-9);
  EXPECT_TRUE(q->valid() && q->three_d() && q->differential());
  EXPECT_FALSE(q->gdop.has_value());  // 255 = undefined
  EXPECT_NEAR(*q->hdop, 0.9, 1e-9);
  const GpsFix f = pvt_to_fix(*q);
  EXPECT_NEAR(*f.speed_mps, std::hypot(3.2, 4.5), 1e-9);
  EXPECT_NEAR(*f.track_deg, 180.0 - std::atan2(4.5, 3.2) * 180.0 / M_PI, 1e-9);
  EXPECT_EQ(f.mode, FixMode::k3D);
  EXPECT_EQ(f.quality, FixQuality::kDgps);
}

TEST(NavcomPvt, ValidBitIsBitSevenNotGpsdsNegation) {
  NavcomPvt p;
  p.navigation_mode = 0x80;  // valid, 2D, not differential: gpsd's (-mode & 0x80) calls it invalid
  EXPECT_EQ(pvt_to_fix(*decode_pvt(encode_pvt(p))).mode, FixMode::k2D);
  p.navigation_mode = 0x40;  // 3D bit but not valid
  EXPECT_EQ(pvt_to_fix(*decode_pvt(encode_pvt(p))).mode, FixMode::kNoFix);
  EXPECT_FALSE(decode_pvt(std::vector<std::uint8_t>(40, 0)).has_value());
}

TEST(NavcomCommands, DataRequestBytesAreGpsdsAndTheReferences) {
  // gpsd's navcom_cmd_0x20(session, 0xb1, 0x4000): STX 99 66, id 0x20, length 0x000e, action
  // 0x00, one block, block 0xB1, logical port 0x02, rate 0x4000 (little-endian), 0x71 0x00, the
  // third-party address 0x0000, the XOR of id through the last payload byte, ETX. The Technical
  // Reference (Rev. N, 0x20) names the trailing fields Wf7 = 0x71, Wf8 = 0x00 and the address.
  const std::vector<std::uint8_t> gpsd_pvt = {0x02, 0x99, 0x66, 0x20, 0x0e, 0x00, 0x00, 0x01, 0xb1,
                                              0x02, 0x00, 0x40, 0x71, 0x00, 0x00, 0x00, 0xad, 0x03};
  EXPECT_EQ(nct_data_request(nct::kPvt, 0x4000), gpsd_pvt);
  // gpsd's identification every 10 min (rate 0x1770) and once (0x0000).
  const std::vector<std::uint8_t> gpsd_ae = {0x02, 0x99, 0x66, 0x20, 0x0e, 0x00, 0x00, 0x01, 0xae,
                                             0x02, 0x70, 0x17, 0x71, 0x00, 0x00, 0x00, 0x95, 0x03};
  EXPECT_EQ(nct_data_request(nct::kIdentification, 0x1770), gpsd_ae);
  const auto once = nct_data_request(nct::kIdentification, 0x0000);
  EXPECT_EQ(once[10] | (once[11] << 8), 0);
}

TEST(NavcomCommands, RateCodesFollowTheReference) {
  // Wn3: 0x0001 2 Hz, 0x0002 5 Hz, 0x0003 10 Hz, 0x0004 25 Hz, 0x0005 50 Hz, 0x0006-0x0009
  // reserved, 0x000a-0x1ffe ten times the period in seconds, 0x2000 external trigger, 0x4000 on change.
  EXPECT_EQ(nct_rate_code(0.0), 0x4000);
  EXPECT_EQ(nct_rate_code(0.5), 0x0001);
  EXPECT_EQ(nct_rate_code(0.2), 0x0002);
  EXPECT_EQ(nct_rate_code(0.1), 0x0003) << "10 Hz is code 3, not 0.1 s in tenths";
  EXPECT_EQ(nct_rate_code(0.04), 0x0004);
  EXPECT_EQ(nct_rate_code(0.02), 0x0005);
  EXPECT_EQ(nct_rate_code(1.0), 0x000a);
  EXPECT_EQ(nct_rate_code(20.0), 0x00c8) << "gpsd's 0xB5 every 20 s";
  EXPECT_EQ(nct_rate_code(600.0), 0x1770);
  EXPECT_EQ(nct_rate_code(819.0), 0x1ffe);
  EXPECT_FALSE(nct_rate_code(0.3)) << "between the Hz codes: none";
  EXPECT_FALSE(nct_rate_code(1.05));
  EXPECT_FALSE(nct_rate_code(820.0)) << "0x2000 would be the external trigger";
  for (std::uint16_t code : {0x0001, 0x0003, 0x0005, 0x000a, 0x1770}) {
    EXPECT_EQ(nct_rate_code(*nct_rate_interval_s(code)), code) << code;
  }
  EXPECT_FALSE(nct_rate_interval_s(0x0007)) << "reserved";
  EXPECT_FALSE(nct_rate_interval_s(0x2000)) << "external trigger";
  EXPECT_EQ(nct_rate_interval_s(0x4000), 0.0);

  NavcomOptions o;
  o.output_interval_s = 0.3;
  try {
    check_navcom_interval(o);
    FAIL() << "0.3 s accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gps.decoder.navcom.output_interval_s"), std::string::npos) << e.what();
  }
}

TEST(NavcomCommands, StartUpAsksForPvtChannelStatusAndIdentificationOnce) {
  NavcomOptions opts;
  opts.output_interval_s = 0.1;
  NctFramer framer;
  std::vector<NctFrame> frames;
  framer.push(navcom_startup_commands(opts), frames);  // the decoder reads host frames too
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].payload[2], nct::kPvt);
  EXPECT_EQ(frames[0].payload[4] | (frames[0].payload[5] << 8), 0x0003);  // 10 Hz
  EXPECT_EQ(frames[1].payload[2], nct::kChannelStatus);
  EXPECT_EQ(frames[2].payload[2], nct::kIdentification);
  EXPECT_EQ(frames[2].payload[4] | (frames[2].payload[5] << 8), 0);  // once
  for (const auto& f : frames) EXPECT_EQ(f.payload[6], 0x71);
}

}  // namespace
}  // namespace sleipnir::drivers
