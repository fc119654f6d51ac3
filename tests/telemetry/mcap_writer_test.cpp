// The MCAP container against an independent reader: @mcap/core (tools/foxglove-check) reads
// what McapWriter writes start to end (every chunk's CRC, the data section's CRC) and through its
// summary and index (footer, summary CRC, chunk and message indexes, statistics), and finds the
// very messages written, with their times.

#include "sleipnir/telemetry/mcap_writer.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "foxglove_check.hpp"
#include "sleipnir/core/error.hpp"

namespace sleipnir::telemetry {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const auto d = fs::temp_directory_path() / fmt::format("sleipnir-mcap-{}-{}", name, ::getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size())), 0xCBF43926u);
  // Continued over two pieces, as the writer computes the data section's.
  const auto a = crc32(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), 4));
  EXPECT_EQ(crc32(std::span(reinterpret_cast<const std::uint8_t*>(s.data()) + 4, 5), a), 0xCBF43926u);
}

TEST(McapWriter, McapCoreReadsEveryMessageAcrossManyChunks) {
  if (const auto why = testing::foxglove_check_missing(); !why.empty()) GTEST_SKIP() << why;
  const auto dir = temp_dir("chunks");
  const fs::path path = dir / "t.mcap";
  std::map<std::string, std::vector<std::uint64_t>> written;
  {
    McapWriter w(path, McapWriterOptions{16});  // 16 KiB chunks: many of them
    const auto fix = w.advertise({"/gps/fix", "sleipnir.Test", R"({"type":"object"})", false});
    const auto big = w.advertise({"/big", "sleipnir.Test", R"({"type":"object"})", false});
    const auto once = w.advertise({"/once", "sleipnir.Other", R"({"type":"object"})", true});
    w.advertise({"/never", "sleipnir.Other", R"({"type":"object"})", false});
    w.write(once, 5, R"({"n":0})");
    written["/once"].push_back(5);
    for (int i = 0; i < 2000; ++i) {
      const std::uint64_t t = 1'700'000'000'000'000'000ull + std::uint64_t(i) * 50'000'000ull;  // 20 Hz, epoch time
      w.write(fix, t, fmt::format(R"({{"n":{}}})", i));
      written["/gps/fix"].push_back(t);
      if (i % 10 == 0) {
        w.write(big, t + 1, fmt::format(R"({{"pad":"{}"}})", std::string(3000 + i, 'x')));
        written["/big"].push_back(t + 1);
      }
    }
    EXPECT_FALSE(fs::exists(path)) << "nothing under the name until the file is complete";
    w.close();
  }
  ASSERT_TRUE(fs::exists(path));
  const auto r = testing::run_foxglove_check("read_mcap.js", path.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(r.json.is_object()) << r.output;
  EXPECT_TRUE(r.json["errors"].empty()) << r.json["errors"].dump(1);
  EXPECT_GT(r.json["chunk_indexes"].get<int>(), 20);
  EXPECT_EQ(r.json["statistics"]["message_count"], 2000 + 200 + 1);
  EXPECT_EQ(r.json["statistics"]["channel_count"], 4);
  for (const auto& [topic, times] : written) {
    const auto& t = r.json["topics"][topic];
    ASSERT_EQ(t["count"].get<std::size_t>(), times.size()) << topic;
    EXPECT_EQ(t["schema_encoding"], "jsonschema");
    EXPECT_EQ(t["encoding"], "json");
    for (std::size_t i = 0; i < times.size(); ++i) ASSERT_EQ(t["log_times_ns"][i].get<std::string>(), std::to_string(times[i])) << topic << " " << i;
  }
  EXPECT_EQ(r.json["topics"]["/never"]["count"], 0);
  fs::remove_all(dir);
}

TEST(McapWriter, AFileNotClosedLeavesNothingBehind) {
  const auto dir = temp_dir("unfinished");
  {
    McapWriter w(dir / "run.mcap");
    const auto c = w.advertise({"/x", "sleipnir.Test", "{}", false});
    for (int i = 0; i < 100; ++i) w.write(c, std::uint64_t(i), R"({"a":1})");
  }  // an exception unwinding, say
  EXPECT_TRUE(fs::is_empty(dir)) << "no run.mcap and no temporary file";
  fs::remove_all(dir);
}

TEST(McapWriter, AnUnwritablePathIsRefusedByName) {
  try {
    McapWriter w("/proc/sleipnir-no/such/run.mcap");
    ADD_FAILURE() << "opened an unwritable path";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/sleipnir-no/such/run.mcap"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sleipnir::telemetry
