#include "sleipnir/drivers/candump.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "can_test_util.hpp"

namespace sleipnir::drivers {
namespace {

TEST(Candump, ParsesStandardExtendedRemoteAndErrorFrames) {
  CandumpRecord r;
  std::string err;
  ASSERT_TRUE(parse_candump_line("(1436509052.249713) can0 123#DEADBEEF", r, err)) << err;
  EXPECT_DOUBLE_EQ(r.time_s, 1436509052.249713);
  EXPECT_EQ(r.interface, "can0");
  EXPECT_EQ(r.frame, make_can_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}));
  EXPECT_DOUBLE_EQ(r.frame.timestamp_s, r.time_s);

  ASSERT_TRUE(parse_candump_line("(0000000001.000001) vcan0 18FF0A50#020300", r, err)) << err;
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x18FF0A50u);
  EXPECT_EQ(r.frame.dlc, 3);

  ASSERT_TRUE(parse_candump_line("(1.5) can1 7FF#R3", r, err)) << err;
  EXPECT_TRUE(r.frame.remote);
  EXPECT_EQ(r.frame.dlc, 3);

  ASSERT_TRUE(parse_candump_line("(1.5) can1 100#", r, err)) << err;
  EXPECT_EQ(r.frame.dlc, 0);

  ASSERT_TRUE(parse_candump_line("(1.5) can0 20000040#0000000000000000", r, err)) << err;
  EXPECT_TRUE(r.frame.error);
  EXPECT_EQ(r.frame.id, can_error::kBusOff);

  ASSERT_TRUE(parse_candump_line("(1.5) can0 123#11.22 T", r, err)) << err;  // separators, direction flag
  EXPECT_EQ(r.frame, make_can_frame(0x123, {0x11, 0x22}));
}

struct BadLine {
  const char* line;
  const char* error;
};

TEST(Candump, RefusesMalformedLinesSayingWhere) {
  const BadLine cases[] = {
      {"1436509052.249713 can0 123#00", "character 1: expected '(' and a time in seconds"},
      {"(1436509052) can0 123#00", "character 12: expected a time 'SECONDS.MICROSECONDS'"},
      {"(1.0) can0 1234#00", "character 12: expected a 3-digit (11-bit) or 8-digit (29-bit) hex id and '#'"},
      {"(1.0) can0 800#00", "character 12: identifier 800 does not fit 11 bits"},
      {"(1.0) can0 123#0", "character 16: expected data as pairs of hex digits"},
      {"(1.0) can0 123#000102030405060708", "character 32: more than 8 data bytes"},
      {"(1.0) can0 123##1DEAD", "character 16: CAN FD frames ('##') are not supported on this classic CAN bus"},
      {"(1.0) can0 123#00 junk", "character 19: unexpected text after the frame"},
      // found by fuzz/candump_fuzz.cpp: bits 30/31 and a remote flag on an error frame
      {"(1.5) can0 F18F0A50#R3", "character 12: error frame id has bits beyond CAN_ERR_FLAG and the 29-bit class mask"},
      {"(1.5) can0 20000004#R3", "character 21: an error frame carries data, not a remote request"},
  };
  for (const auto& c : cases) {
    CandumpRecord r;
    std::string err;
    EXPECT_FALSE(parse_candump_line(c.line, r, err)) << c.line;
    EXPECT_EQ(err, c.error) << c.line;
  }
}

TEST(Candump, OneBadLineDoesNotLoseTheRest) {
  std::istringstream in(
      "(1.000000) can0 100#01\n"
      "garbage\n"
      "\n"
      "(2.000000) can0 101#02\n"
      "(3.000000) can0 10#03\n"
      "(4.000000) can0 102#03\n");
  CandumpReader reader(in, "drive.log");
  std::vector<std::uint32_t> ids;
  while (auto r = reader.next()) ids.push_back(r->frame.id);
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x100, 0x101, 0x102}));
  ASSERT_EQ(reader.errors().size(), 2u);
  EXPECT_EQ(std::string(reader.errors()[0].what()), "drive.log:2: character 1: expected '(' and a time in seconds");
  EXPECT_EQ(reader.errors()[1].position(), "5");
}

TEST(Candump, ARecordGluedToABrokenLineAndAByteOrderMarkAreRead) {
  std::istringstream in("\xEF\xBB\xBF(1.000000) can0 100#01\n(2.000000) can0 1(3.000000) can0 101#02\n");
  CandumpReader reader(in, "glued.log");
  const auto a = reader.next(), b = reader.next();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->frame.id, 0x100u);
  EXPECT_EQ(b->frame.id, 0x101u);
  EXPECT_DOUBLE_EQ(b->time_s, 3.0);
  EXPECT_FALSE(reader.next());
  ASSERT_EQ(reader.errors().size(), 1u);  // the broken record is still reported
  EXPECT_NE(std::string(reader.errors()[0].what()).find("glued.log:2:"), std::string::npos);
}

TEST(Candump, WritesWhatItReads) {
  const char* lines[] = {"(1436509052.249713) can0 123#DEADBEEF", "(0000000001.000001) vcan0 18FF0A50#020300",
                         "(0000000002.500000) can0 7FF#R3", "(0000000003.000000) can0 20000040#0000000000000000",
                         "(0000000004.999999) can0 000#"};
  for (const char* l : lines) {
    CandumpRecord r;
    std::string err;
    ASSERT_TRUE(parse_candump_line(l, r, err)) << err;
    EXPECT_EQ(format_candump_line(r), l);
  }
}

/// A log with every kind of frame, written by our writer.
std::string write_sample_log(const std::string& path) {
  std::ofstream out(path);
  CandumpWriter w(out);
  w.write(make_can_frame(0x100, {0x10, 0x27, 0x03, 0xC5}), "can0", 1700000000.000125);
  w.write(make_can_frame(0x18FF0A50, {0x02, 0x07, 0x33}, true), "can0", 1700000000.020250);
  CanFrame rtr = make_can_frame(0x201, {});
  rtr.remote = true;
  rtr.dlc = 8;
  w.write(rtr, "can0", 1700000000.040000);
  w.write(make_can_frame(0x7FF, {}), "can0", 1700000000.060000);
  w.write(make_can_frame(0x200, {1, 2, 3, 4, 5, 6, 7, 8}), "can0", 1700000001.000001);
  return path;
}

TEST(Candump, CanUtilsLog2ascReadsOurLogs) {
  if (!testing::executable("/usr/bin/log2asc")) GTEST_SKIP() << "/usr/bin/log2asc not installed (Debian package can-utils)";
  testing::TempDir dir;
  const std::string log = write_sample_log(dir.file("sample.log"));
  const auto r = testing::run_process("/usr/bin/log2asc -I " + log + " can0 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // log2asc writes times relative to the first frame and one "channel id Rx d dlc bytes" line each.
  std::istringstream asc(r.output);
  std::vector<std::string> frames;
  for (std::string line; std::getline(asc, line);) {
    if (line.find(" Rx ") != std::string::npos) frames.push_back(line);
  }
  ASSERT_EQ(frames.size(), 5u) << r.output;
  EXPECT_NE(frames[0].find("0.000000 1  100             Rx   d 4 10 27 03 C5"), std::string::npos) << frames[0];
  EXPECT_NE(frames[1].find("0.020125 1  18FF0A50x       Rx   d 3 02 07 33"), std::string::npos) << frames[1];
  EXPECT_NE(frames[2].find("0.039875 1  201             Rx   r 8"), std::string::npos) << frames[2];
  EXPECT_NE(frames[3].find("0.059875 1  7FF             Rx   d 0"), std::string::npos) << frames[3];
  EXPECT_NE(frames[4].find("0.999876 1  200             Rx   d 8 01 02 03 04 05 06 07 08"), std::string::npos) << frames[4];
}

TEST(Candump, PythonCanLogReaderReadsOurLogs) {
  if (!testing::executable("/usr/bin/python3")) GTEST_SKIP() << "/usr/bin/python3 not installed";
  if (testing::run_process("/usr/bin/python3 -c 'import can' 2>&1").exit_code != 0) {
    GTEST_SKIP() << "python-can missing for /usr/bin/python3 (Debian package python3-can)";
  }
  testing::TempDir dir;
  const std::string log = write_sample_log(dir.file("sample.log"));
  const std::string script =
      "import can, json, sys\n"
      "for m in can.CanutilsLogReader(sys.argv[1]):\n"
      "    print(json.dumps({'t': m.timestamp, 'id': m.arbitration_id, 'ext': m.is_extended_id,\n"
      "                      'rtr': m.is_remote_frame, 'dlc': m.dlc, 'data': m.data.hex(), 'ch': m.channel}))\n";
  std::ofstream(dir.file("read.py")) << script;
  const auto r = testing::run_process("/usr/bin/python3 " + dir.file("read.py") + " " + log + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream in(r.output);
  std::ifstream ours_in(log);
  CandumpReader ours(ours_in, log);
  int n = 0;
  for (std::string line; std::getline(in, line); ++n) {
    const auto j = nlohmann::json::parse(line);
    const auto rec = ours.next();
    ASSERT_TRUE(rec) << "python-can read more frames than we wrote";
    EXPECT_NEAR(j["t"].get<double>(), rec->time_s, 1e-6);
    EXPECT_EQ(j["id"].get<std::uint32_t>(), rec->frame.id);
    EXPECT_EQ(j["ext"].get<bool>(), rec->frame.extended);
    EXPECT_EQ(j["rtr"].get<bool>(), rec->frame.remote);
    EXPECT_EQ(j["dlc"].get<int>(), rec->frame.dlc);
    EXPECT_EQ(j["ch"].get<std::string>(), "can0");
    if (!rec->frame.remote) {
      std::string hex;
      for (int i = 0; i < rec->frame.dlc; ++i) {
        char b[3];
        std::snprintf(b, sizeof b, "%02x", rec->frame.data[std::size_t(i)]);
        hex += b;
      }
      EXPECT_EQ(j["data"].get<std::string>(), hex);
    }
  }
  EXPECT_EQ(n, 5);
}

}  // namespace
}  // namespace sleipnir::drivers
