// The commands of issue 17 as a person runs them: a trial on the shipped settings recorded with
// `sim --record --mcap` and its log exported by `log mcap`, both read by @mcap/core; a replay
// served live (`replay --view`) to a Foxglove client; a GPX drawn in a GPS tool imported with
// `route import` and driven by `sim --route`; bad input refused with its source and position.

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "foxglove_check.hpp"
#include "run_command.hpp"

namespace {

using sleipnir::testing::run_command;
namespace fs = std::filesystem;

const std::string kBin = SLEIPNIR_BINARY;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sleipnir-telemetry-cmd-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

nlohmann::json last_json(const std::string& output) {
  std::istringstream in(output);
  std::string line;
  nlohmann::json j;
  while (std::getline(in, line))
    if (!line.empty() && line.front() == '{') j = nlohmann::json::parse(line, nullptr, false);
  return j;
}

std::size_t csv_rows(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) n += !line.empty();
  return n - 1;  // the header
}

TEST(LogMcap, ATrialOnTheShippedSettingsAndItsLogExportedAreReadByMcapCore) {
  if (const auto why = sleipnir::testing::foxglove_check_missing(); !why.empty()) GTEST_SKIP() << why;
  const auto dir = temp_dir("trial");
  // The default trial's settings (640 x 512 mirror box, dense stereo) on the course's first 30 m.
  const auto sim = run_command(kBin + " sim --distance 30 --cans 0 --quiet --json --out " + (dir / "out").string() + " --record " +
                               (dir / "log").string() + " --mcap " + (dir / "live.mcap").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto s = last_json(sim.output);
  ASSERT_TRUE(s.contains("mcap")) << sim.output;
  const auto exp = run_command(kBin + " log mcap " + (dir / "log").string() + " -o " + (dir / "run.mcap").string() + " --json");
  ASSERT_EQ(exp.exit_code, 0) << exp.output;
  const auto e = last_json(exp.output);
  EXPECT_TRUE(e["replay_identical"].get<bool>());

  const auto live = sleipnir::testing::run_foxglove_check("read_mcap.js", (dir / "live.mcap").string());
  const auto run = sleipnir::testing::run_foxglove_check("read_mcap.js", (dir / "run.mcap").string());
  ASSERT_TRUE(live.json.is_object()) << live.output;
  ASSERT_TRUE(run.json.is_object()) << run.output;
  EXPECT_TRUE(live.json["errors"].empty()) << live.json["errors"].dump(1);
  EXPECT_TRUE(run.json["errors"].empty()) << run.json["errors"].dump(1);
  EXPECT_EQ(live.json["statistics"]["message_count"], s["mcap"]["messages"]);
  EXPECT_EQ(run.json["statistics"]["message_count"], e["messages"]);
  for (const auto& [topic, n] : e["topics"].items()) EXPECT_EQ(run.json["topics"][topic]["count"], n) << topic;

  const auto frames = csv_rows(dir / "log/frames.csv");
  const auto cycles = csv_rows(dir / "log/control.csv");
  EXPECT_GT(frames, 50u);
  for (const auto* j : {&live.json, &run.json}) {
    const auto& t = (*j)["topics"];
    EXPECT_EQ(t["/camera/image"]["count"].get<std::size_t>(), frames);
    EXPECT_EQ(t["/control/command"]["count"].get<std::size_t>(), cycles);
    EXPECT_EQ(t["/can/SteeringCommand"]["count"].get<std::size_t>(), cycles) << "one per cycle";
    EXPECT_GT(t["/perception/disparity"]["count"].get<std::size_t>(), frames / 2);
    EXPECT_GT(t["/gps/fix"]["count"].get<int>(), 50);
    EXPECT_GT(t["/perception/grid"]["count"].get<int>(), 10);
    EXPECT_EQ(t["/route/corridor"]["count"], 1);
  }
  EXPECT_EQ(live.json["topics"]["/truth/pose"]["count"].get<std::size_t>(), cycles) << "the simulation's truth, live only";
  EXPECT_FALSE(run.json["topics"].contains("/truth/pose"));
  fs::remove_all(dir);
}

TEST(LogMcap, AnUnreadableLogNamesTheFileAndNoMcapIsLeft) {
  const auto dir = temp_dir("bad");
  fs::create_directories(dir / "log");
  const auto r = run_command(kBin + " log mcap " + (dir / "log").string() + " -o " + (dir / "x.mcap").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find((dir / "log/manifest.json").string() + ": missing"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.mcap"));
  // A trial whose MCAP cannot be written is refused by the path, before it runs.
  const auto w = run_command(kBin + " sim --distance 5 --cans 0 --perception none --quiet --out " + (dir / "out").string() +
                             " --mcap /proc/sleipnir-no/run.mcap");
  EXPECT_EQ(w.exit_code, 2) << w.output;
  EXPECT_NE(w.output.find("/proc/sleipnir-no/run.mcap"), std::string::npos) << w.output;
  fs::remove_all(dir);
}

std::uint16_t free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

TEST(ReplayView, AFoxgloveClientSubscribesToAReplayAndGetsItsTopics) {
  if (const auto why = sleipnir::testing::foxglove_check_missing(); !why.empty()) GTEST_SKIP() << why;
  const auto dir = temp_dir("view");
  // Eight seconds of the trial with its camera at a quarter of its size: a log that replays to
  // the very same commands, so that the viewer can be seen to change nothing the stack does.
  std::ofstream(dir / "quick.yaml") << "sim:\n  site_visit:\n    camera_scale: 0.25\n    raw_frame:\n      enabled: false\n    camera_rate_hz: 5.0\n    time_limit_s: 8.0\n";
  const auto sim = run_command(kBin + " sim --cans 0 --quiet --config " + (dir / "quick.yaml").string() + " --out " +
                               (dir / "out").string() + " --record " + (dir / "log").string());
  ASSERT_EQ(sim.exit_code, 3) << sim.output;  // eight seconds: not finished, but logged
  const auto port = free_port();
  // The replay waits for the viewer to subscribe, then runs; the viewer takes 100 commands.
  auto replay = std::async(std::launch::async, [&] {
    return run_command(fmt::format("{} replay {} --out {} --json --view 127.0.0.1:{} --view-wait 60", kBin, (dir / "log").string(),
                                   (dir / "replay").string(), port));
  });
  sleipnir::testing::NodeResult c;
  for (int attempt = 0; attempt < 100; ++attempt) {  // until the replay listens (it starts in well under 10 s)
    c = sleipnir::testing::run_foxglove_check(
        "view_client.js", fmt::format("ws://127.0.0.1:{} --topics /control/command,/gps/fix,/localization/pose,/route/corridor,/camera/image "
                                      "--count 100 --timeout 60", port));
    if (!(c.json.is_object() && c.json["server"].is_null())) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const auto r = replay.get();
  ASSERT_EQ(r.exit_code, 0) << "the replay with a viewer is identical to the log: " << r.output;
  ASSERT_TRUE(c.json.is_object()) << c.output;
  EXPECT_EQ(c.json["server"]["name"], "sleipnir") << c.output;
  EXPECT_TRUE(c.json["errors"].empty()) << c.json["errors"].dump();
  EXPECT_GE(c.json["topics"]["/control/command"]["count"].get<int>(), 100);
  EXPECT_GE(c.json["topics"]["/gps/fix"]["count"].get<int>(), 1);
  EXPECT_EQ(c.json["topics"]["/route/corridor"]["count"], 1);
  const auto& first = c.json["topics"]["/localization/pose"]["first"];
  EXPECT_EQ(first["frame_id"], "enu");
  EXPECT_TRUE(first["pose"]["orientation"].contains("w"));
  const auto& image = c.json["topics"]["/camera/image"]["first"];
  EXPECT_EQ(image["format"], "png");
  EXPECT_GT(image["data"].get<std::string>().size(), 1000u);
  EXPECT_EQ(c.json["unsubscribed_messages"], 0);
  const auto j = last_json(r.output);
  EXPECT_GE(j["view"]["viewers_connected"].get<int>(), 1) << r.output;
  EXPECT_GT(j["view"]["messages_sent"].get<int>(), 100);
  fs::remove_all(dir);
}

// A track drawn in a GPS tool (GPX 1.1 with metadata, elevations and times): 60 m along the
// shipped course's first leg, with a gentle bend.
std::string drawn_gpx() {
  std::string g = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                  "<gpx xmlns=\"http://www.topografix.com/GPX/1/1\" version=\"1.1\" creator=\"https://gpx.studio\">\n"
                  "<metadata><name>first leg</name></metadata>\n<trk><name>first leg</name><trkseg>\n";
  for (int i = 0; i <= 12; ++i) {
    g += fmt::format("<trkpt lat=\"{:.7f}\" lon=\"{:.7f}\"><ele>560.0</ele></trkpt>\n", 34.8712345 + 2.0e-5 * std::sin(i / 4.0),
                     -116.9523456 + i * 5.48e-5);
  }
  return g + "</trkseg></trk>\n</gpx>\n";
}

TEST(RouteImportCommand, AGpxDrawnInAGpsToolBecomesARouteTheSimulatorDrives) {
  const auto dir = temp_dir("gpx");
  std::ofstream(dir / "leg.gpx") << drawn_gpx();
  const auto imp = run_command(kBin + " route import " + (dir / "leg.gpx").string() + " --to " + (dir / "leg.rddf").string() +
                               " --offset-m 3 --speed-mps 3 --json");
  ASSERT_EQ(imp.exit_code, 0) << imp.output;
  const auto j = last_json(imp.output);
  EXPECT_EQ(j["format"], "gpx");
  EXPECT_EQ(j["waypoints"], 13);
  EXPECT_NEAR(j["length_m"].get<double>(), 60.0, 2.0);
  const auto sim = run_command(kBin + " sim --route " + (dir / "leg.rddf").string() + " --cans 0 --perception none --quiet --json --out " +
                               (dir / "sim").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto s = last_json(sim.output);
  EXPECT_TRUE(s["completed"].get<bool>()) << sim.output;
  EXPECT_EQ(s["corridor_exits"], 0);
  EXPECT_GT(s["distance_m"].get<double>(), 55.0);

  // And the mission file a ground station opens, back to the same waypoints.
  ASSERT_EQ(run_command(kBin + " route export " + (dir / "leg.rddf").string() + " --qgc " + (dir / "leg.waypoints").string()).exit_code, 0);
  const auto back = run_command(kBin + " route import " + (dir / "leg.waypoints").string() + " --to " + (dir / "back.rddf").string() + " --json");
  ASSERT_EQ(back.exit_code, 0) << back.output;
  EXPECT_EQ(last_json(back.output)["waypoints"], 13);
  fs::remove_all(dir);
}

TEST(RouteImportCommand, ABadFileIsRefusedWithItsLineAndNothingIsWritten) {
  const auto dir = temp_dir("badroute");
  std::ofstream(dir / "field.kml") << "<kml>\n<Placemark>\n<Polygon><outerBoundaryIs><LinearRing><coordinates>-117,35 -116.9,35 "
                                      "-116.9,35.1 -117,35</coordinates></LinearRing></outerBoundaryIs></Polygon>\n</Placemark>\n</kml>\n";
  const auto r = run_command(kBin + " route import " + (dir / "field.kml").string() + " --to " + (dir / "x.rddf").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find((dir / "field.kml").string() + ":3: a Polygon is an area, not a route"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.rddf"));
  std::ofstream(dir / "m.waypoints") << "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t35\t-117\t0\t1\n1\t0\t3\t183\t9\t1500\t0\t0\t0\t0\t0\t1\n"
                                        "2\t0\t3\t16\t0\t0\t0\t0\t35.0003\t-117\t0\t1\n";
  const auto m = run_command(kBin + " route import " + (dir / "m.waypoints").string() + " --to " + (dir / "m.rddf").string());
  EXPECT_EQ(m.exit_code, 0) << m.output;
  EXPECT_NE(m.output.find((dir / "m.waypoints").string() + ":3: DO_SET_SERVO is not a navigation command; skipped"), std::string::npos)
      << m.output;
  fs::remove_all(dir);
}

}  // namespace
