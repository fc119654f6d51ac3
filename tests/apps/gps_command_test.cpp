// `sleipnir gps decode|listen`, run as a person would run them.

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sleipnir/drivers/gpsd_capture.hpp"
#include "sleipnir/drivers/navcom.hpp"
#include "sleipnir/drivers/pseudo_terminal.hpp"
#include "test_data.hpp"

extern char** environ;

namespace sleipnir::apps {
namespace {

struct Output {
  int rc = -1;
  std::vector<nlohmann::json> lines;
  std::string text;
};

Output run(const std::string& args) {
  Output out;
  const std::string cmd = std::string(SLEIPNIR_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) {
    out.text += buf.data();
    std::string line(buf.data());
    if (!line.empty() && line[0] == '{') out.lines.push_back(nlohmann::json::parse(line));
  }
  out.rc = WEXITSTATUS(pclose(p));
  return out;
}

TEST(GpsCommand, DecodeNavcomCapture) {
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/navcom.log");
  const auto out = run("gps decode " + log.string());
  ASSERT_EQ(out.rc, 0) << out.text;
  ASSERT_EQ(out.lines.size(), 7u) << out.text;
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(out.lines[i]["class"], "TPV");
    EXPECT_EQ(out.lines[i]["mode"], 3);
    EXPECT_EQ(out.lines[i]["time"], "2007-01-15T10:20:" + std::to_string(10 + i) + ".000Z");
    EXPECT_NEAR(out.lines[i]["lat"].get<double>(), 30.3416832, 1e-6);
  }
  const auto& s = out.lines.back();
  EXPECT_EQ(s["class"], "SUMMARY");
  EXPECT_EQ(s["protocol"], "navcom");
  EXPECT_EQ(s["frames"], 77);
  EXPECT_EQ(s["epochs"], 6);
  EXPECT_EQ(s["truncated"], 1);
}

TEST(GpsCommand, DecodeCorruptNmeaCountsAndProblems) {
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/gp-320fw-2019-04-07-coldboot.log");
  const auto out = run("gps decode --protocol nmea --problems " + log.string());
  ASSERT_EQ(out.rc, 0) << out.text;
  const auto& s = out.lines.back();
  EXPECT_EQ(s["sentences"], 91);
  EXPECT_EQ(s["bad_checksum"], 36);
  EXPECT_EQ(s["truncated"], 10);
  // Problems name the file and the byte offset.
  EXPECT_NE(out.text.find(log.string() + ":byte "), std::string::npos);
  EXPECT_NE(out.text.find("bad checksum"), std::string::npos);
}

TEST(GpsCommand, DecodeDrawsTheTrack) {
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/haicom-305N.log");
  const std::string png = ::testing::TempDir() + "/gps_track.png";
  std::remove(png.c_str());
  ASSERT_EQ(run("gps decode --png " + png + " " + log.string()).rc, 0);
  const cv::Mat img = cv::imread(png);
  ASSERT_FALSE(img.empty());
  // The track plot on metre axes (report/track_plot.hpp); 3D fix markers are green (40, 160, 40).
  cv::Mat green;
  cv::inRange(img, cv::Scalar(30, 150, 30), cv::Scalar(50, 170, 50), green);
  EXPECT_GT(cv::countNonZero(green), 200);
}

TEST(GpsCommand, WrongProtocolFindsNothingAndSaysSo) {
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/navcom.log");
  const auto out = run("gps decode --protocol nmea " + log.string());
  EXPECT_EQ(out.rc, 2);
  EXPECT_NE(out.text.find("no NMEA sentence or NCT frame found"), std::string::npos) << out.text;
}

TEST(GpsCommand, ShippedConfigLoadsAndBadConfigIsRefusedWithItsLine) {
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/tr737A+.log");
  EXPECT_EQ(run("gps decode --config " + (testing::project_root() / "config/sleipnir.yaml").string() + " " + log.string()).rc, 0);
  const std::string bad = ::testing::TempDir() + "/bad_gps.yaml";
  std::ofstream(bad) << "gps:\n  decoder:\n    navcom:\n      velocity_lsb_mps: 5\n";
  const auto out = run("gps decode --config " + bad + " " + log.string());
  EXPECT_EQ(out.rc, 2);
  EXPECT_NE(out.text.find(bad + ":4:"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("velocity_lsb_mps"), std::string::npos);
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(GpsCommand, ListenOnAPtyConfiguresTheNavcomAndPrintsItsEpochs) {
  // Event by event, not by the clock, so that it holds on a busy machine: the capture is played
  // once the listener says its port is open, and the listener is stopped (SIGINT, as a person
  // stops it) once it has printed the capture's six epochs.
  SLEIPNIR_REQUIRE_SHARED_DATA(log, "gps/gpsd/navcom.log");
  const auto capture = drivers::read_gpsd_capture(log.string());
  drivers::PseudoTerminal pty;
  const std::filesystem::path dir = ::testing::TempDir() + "/gps_listen_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string cmd = "exec " + std::string(SLEIPNIR_BINARY) + " gps listen --device " + pty.slave_path() +
                          " --baud 115200 >" + (dir / "out").string() + " 2>" + (dir / "err").string();
  const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
  pid_t pid = -1;
  ASSERT_EQ(::posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  auto wait_for = [&](const char* file, auto done) {  // a minute: for a very busy machine
    for (int i = 0; i < 1200 && !done(read_file(dir / file)); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return done(read_file(dir / file));
  };
  const bool opened = wait_for("err", [](const std::string& s) { return s.find(" baud\n") != std::string::npos; });

  std::vector<std::uint8_t> from_host;
  if (opened) {
    const double bytes_per_s = 115200 / 10.0;
    for (std::size_t sent = 0; sent < capture.bytes.size();) {
      const std::size_t n = std::min<std::size_t>(115, capture.bytes.size() - sent);  // 10 ms of line time
      pty.write(std::span(capture.bytes.data() + sent, n));
      sent += n;
      std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(n / bytes_per_s * 1e6)));
    }
  }
  auto tpv_lines = [](const std::string& s) {
    std::size_t n = 0;
    for (auto at = s.find("\"class\":\"TPV\""); at != std::string::npos; at = s.find("\"class\":\"TPV\"", at + 1)) ++n;
    return n;
  };
  const bool six = opened && wait_for("out", [&](const std::string& s) { return tpv_lines(s) >= 6; });
  // The host's data requests (sent on recognising a Navcom) are waiting in the pty.
  std::vector<std::uint8_t> buf(256);
  for (auto r = pty.read(buf, 0.2); r.bytes > 0; r = pty.read(buf, 0.2)) {
    from_host.insert(from_host.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.bytes));
  }
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(opened) << read_file(dir / "err");
  ASSERT_TRUE(six) << read_file(dir / "out") << read_file(dir / "err");
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << read_file(dir / "err");

  Output out;
  std::istringstream lines(read_file(dir / "out"));
  for (std::string line; std::getline(lines, line);) {
    out.text += line + "\n";
    if (!line.empty() && line[0] == '{') out.lines.push_back(nlohmann::json::parse(line));
  }
  ASSERT_EQ(out.lines.size(), 7u) << out.text;
  EXPECT_EQ(out.lines[0]["time"], "2007-01-15T10:20:10.000Z");
  EXPECT_EQ(out.lines.back()["epochs"], 6);
  // The listener recognised a Navcom and sent its data requests for PVT, channel status, identification.
  drivers::NctFramer framer;
  std::vector<drivers::NctFrame> frames;
  framer.push(from_host, frames);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].id, drivers::nct::kDataRequest);
  EXPECT_EQ(frames[0].payload[2], drivers::nct::kPvt);
  EXPECT_EQ(frames[2].payload[2], drivers::nct::kIdentification);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sleipnir::apps
