// The sleipnir program's command-line contracts (DESIGN.md, README): run the real binary.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "run_command.hpp"
#include "test_data.hpp"

namespace {

using sleipnir::testing::run_command;
namespace fs = std::filesystem;

const std::string kBin = SLEIPNIR_BINARY;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sleipnir-cli-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Cli, SimWithNoArgumentsDrivesTheSiteVisitCourse) {
  const auto dir = temp_dir("sim");
  // No arguments but --out (so the test does not litter the working directory).
  const auto r = run_command("cd " + dir.string() + " && " + kBin + " sim --out report");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("succeeded"), std::string::npos);
  const auto j = nlohmann::json::parse(std::ifstream(dir / "report/summary.json"));
  for (const char* key : {"completed", "time_s", "distance_m", "max_abs_lateral_offset_m", "min_boundary_distance_m",
                          "corridor_exits", "mean_speed_mps"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["completed"].get<bool>());
  EXPECT_EQ(j["corridor_exits"].get<int>(), 0);
  // The shipped default is the site visit: two cans, seen by dense stereo, passed without a touch.
  EXPECT_EQ(j["obstacles"].size(), 2u);
  EXPECT_EQ(j["collisions"].get<int>(), 0);
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.0);
  EXPECT_GT(j["frames"].get<int>(), 100);
  EXPECT_GT(j["mean_speed_mps"].get<double>(), 3.0);
  const cv::Mat png = cv::imread((dir / "report/track.png").string());
  EXPECT_GT(png.cols, 400);
  std::ifstream kml(dir / "report/track.kml");
  const std::string text((std::istreambuf_iterator<char>(kml)), {});
  EXPECT_NE(text.find("<name>driven track</name>"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Cli, SimCampaignWritesTheReport) {
  const auto dir = temp_dir("campaign");
  {
    std::ofstream cfg(dir / "quick.yaml");
    cfg << "sim:\n  site_visit:\n    camera_scale: 0.25\n    raw_frame:\n      enabled: false\n    camera_rate_hz: 5.0\n    time_limit_s: 14.0\n";
  }
  const auto r = run_command(kBin + " sim --quiet --json --trials 2 --seed 11 --jobs 2 --config " +
                             (dir / "quick.yaml").string() + " --out " + (dir / "c").string());
  // Fourteen seconds pass the first can but do not finish the course: not successes (exit status 3).
  ASSERT_EQ(r.exit_code, 3) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "c/summary.json"));
  for (const char* key : {"trials", "succeeded", "collisions", "corridor_exits", "min_clearance_m", "mean_speed_mps",
                          "per_trial"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["trials"].get<int>(), 2);
  ASSERT_EQ(j["per_trial"].size(), 2u);
  int with_depth = 0;
  for (const auto& t : j["per_trial"]) {
    const int seed = t["seed"].get<int>();
    EXPECT_TRUE(seed == 11 || seed == 12) << seed;
    EXPECT_EQ(t["obstacles"].size(), 2u);
    EXPECT_GT(t["frames"].get<int>(), 10);
    const auto png = [&](const char* pic) {
      return cv::imread((dir / "c/trials" / (std::string(pic) + "_" + std::to_string(seed) + ".png")).string());
    };
    EXPECT_FALSE(png("track").empty()) << seed;
    // The depth frame and histogram exist once a can was in full view (a short run may not get there).
    if (fs::exists(dir / "c/trials" / ("depth_" + std::to_string(seed) + ".png"))) {
      EXPECT_FALSE(png("depth").empty()) << seed;
      EXPECT_FALSE(png("polar").empty()) << seed;
      ++with_depth;
    }
  }
  EXPECT_GE(with_depth, 1) << "no trial saw a can in full view";
  std::ifstream html(dir / "c/report.html");
  const std::string text((std::istreambuf_iterator<char>(html)), {});
  // Both failed: both in the gallery, their pictures copied beside the report.
  EXPECT_NE(text.find("gallery/track_11.png"), std::string::npos);
  EXPECT_NE(text.find("gallery/track_12.png"), std::string::npos);
  EXPECT_NE(text.find("gallery/depth_"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "c/gallery/track_11.png"));
  EXPECT_TRUE(fs::exists(dir / "c/closest_approach.png"));
  fs::remove_all(dir);
}

TEST(Cli, RecordedTrialReplaysToTheSameCommands) {
  const auto dir = temp_dir("replay");
  {
    std::ofstream cfg(dir / "quick.yaml");
    cfg << "sim:\n  site_visit:\n    camera_scale: 0.25\n    raw_frame:\n      enabled: false\n    camera_rate_hz: 5.0\n    time_limit_s: 6.0\n";
  }
  const auto rec = run_command(kBin + " sim --quiet --config " + (dir / "quick.yaml").string() + " --out " +
                               (dir / "live").string() + " --record " + (dir / "log").string());
  ASSERT_EQ(rec.exit_code, 3) << rec.output;  // six seconds: not finished, but logged
  for (const char* f : {"manifest.json", "route.rddf", "gps.log", "gps_index.csv", "can_rx.log", "can_tx.log",
                        "frames.csv", "control.csv"}) {
    EXPECT_TRUE(fs::exists(dir / "log" / f)) << f;
  }
  EXPECT_FALSE(cv::imread((dir / "log/frames/000000.png").string(), cv::IMREAD_UNCHANGED).empty());
  const auto r = run_command(kBin + " replay --json " + (dir / "log").string() + " --out " + (dir / "rp").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(0, r.output.find('\n')));
  EXPECT_TRUE(j["identical"].get<bool>()) << j.dump();
  EXPECT_GT(j["can_frames_sent"].get<int>(), 100);
  EXPECT_EQ(j["can_frames_sent"], j["can_frames_sent_in_log"]);
  EXPECT_FALSE(cv::imread((dir / "rp/track.png").string()).empty());
  EXPECT_TRUE(fs::exists(dir / "rp/track.csv"));
  // Not a log: named.
  const auto bad = run_command(kBin + " replay " + (dir / "live").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("manifest.json"), std::string::npos) << bad.output;
  fs::remove_all(dir);
}

TEST(Cli, ARecordedSectionOfARouteReplaysToTheSameCommands) {
  // A section's interpolated ends are driven as the log's route.rddf holds them (its precision):
  // before, the replay steered a thousandth of a radian off from the moment the route was joined.
  const auto dir = temp_dir("section-replay");
  const auto rec = run_command(kBin + " sim --quiet --distance 30 --cans 0 --perception none --out " + (dir / "live").string() +
                               " --record " + (dir / "log").string());
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  const auto r = run_command(kBin + " replay --json " + (dir / "log").string() + " --out " + (dir / "rp").string());
  const auto j = nlohmann::json::parse(r.output.substr(0, r.output.find('\n')), nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.output;
  EXPECT_EQ(r.exit_code, 0) << j.dump();
  EXPECT_EQ(j["command_mismatches"], 0) << j.dump();
  EXPECT_EQ(j["sent_mismatches"], 0) << j.dump();
  fs::remove_all(dir);
}

TEST(Cli, SimPartOfALongRoute) {
  SLEIPNIR_REQUIRE_SHARED_DATA(path, "routes/dgc2004/RDDF.txt");
  const auto dir = temp_dir("section");
  const auto r = run_command(kBin + " sim --quiet --json --route " + path.string() +
                             " --from-station 10000 --distance 600 --perception none --cans 0 --out " + (dir / "r").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(0, r.output.find('\n')));
  // The cut ends as RDDF holds them (1e-7 degree, a centimetre at most each).
  EXPECT_NEAR(j["route_length_m"].get<double>(), 600.0, 0.02);
  EXPECT_TRUE(j["completed"].get<bool>());
  fs::remove_all(dir);
}

TEST(Cli, RouteInfoJson) {
  const auto r = run_command(kBin + " route info --json " + (sleipnir::testing::project_root() / "routes/site_visit.rddf").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["waypoints"].get<int>(), 8);
  EXPECT_NEAR(j["length_m"].get<double>(), 214.0, 10.0);
  EXPECT_GE(j["offset_min_m"].get<double>(), 3.0);
  EXPECT_LE(j["offset_max_m"].get<double>(), 5.0);
  EXPECT_LE(j["speed_max_mps"].get<double>(), 4.5);
  EXPECT_GT(j["estimated_time_s"].get<double>(), 214.0 / 4.5);
}

TEST(Cli, RouteExportWritesAllThree) {
  const auto dir = temp_dir("export");
  const auto r = run_command(kBin + " route export " + (sleipnir::testing::project_root() / "routes/site_visit.rddf").string() +
                             " --kml " + (dir / "c.kml").string() + " --geojson " + (dir / "c.geojson").string() +
                             " --gpx " + (dir / "c.gpx").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto g = nlohmann::json::parse(std::ifstream(dir / "c.geojson"));
  EXPECT_EQ(g["features"].size(), 2u + 8u);
  EXPECT_GT(fs::file_size(dir / "c.kml"), 500u);
  EXPECT_GT(fs::file_size(dir / "c.gpx"), 500u);
  fs::remove_all(dir);
}

TEST(Cli, BadRouteLineIsNamed) {
  const auto dir = temp_dir("bad");
  std::ofstream(dir / "bad.rddf") << "1,34.1,-117.1,10,5\n2,34.2,-117.1,10\n";
  const auto r = run_command(kBin + " route info " + (dir / "bad.rddf").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("bad.rddf:2: expected 5 fields"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(Cli, BadConfigValueIsNamedWithKeyAndRange) {
  const auto dir = temp_dir("cfg");
  std::ofstream(dir / "c.yaml") << "control:\n  route_follower:\n    pursuit:\n      lookahead_min_m: 0.1\n";
  const auto r = run_command(kBin + " sim --quiet --config " + (dir / "c.yaml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("c.yaml:4: 'control.route_follower.pursuit.lookahead_min_m' = 0.1 m is out of range [0.5, 20.0]"),
            std::string::npos)
      << r.output;
  fs::remove_all(dir);
}

TEST(Cli, GroundFollowRangesOutOfOrderAreRefusedByName) {
  const auto dir = temp_dir("gf");
  // (the raw frame off: the refusal comes when the stack is built, after the rig's calibration)
  std::ofstream(dir / "c.yaml") << "perception:\n  ground_follow:\n    min_range_m: 30.0\n"
                                   "sim:\n  site_visit:\n    raw_frame:\n      enabled: false\n";
  const auto r = run_command(kBin + " sim --quiet --config " + (dir / "c.yaml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("perception.ground_follow:min_range_m: 30 m must be less than max_range_m (20 m)"), std::string::npos)
      << r.output;
  fs::remove_all(dir);
}

TEST(Cli, ConfigListsEveryShippedParameter) {
  const auto r = run_command(kBin + " config --json");
  ASSERT_EQ(r.exit_code, 0);
  // Every listed key appears in a shipped file (config/sleipnir.yaml or an area's config/*.yaml),
  // so the files document them all.
  std::string shipped;
  for (const auto& e : fs::directory_iterator(sleipnir::testing::project_root() / "config")) {
    if (e.path().extension() != ".yaml") continue;
    std::ifstream f(e.path());
    shipped += std::string((std::istreambuf_iterator<char>(f)), {});
  }
  std::istringstream lines(r.output);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    const std::string key = j["key"];
    const std::string leaf = key.substr(key.rfind('.') + 1);
    EXPECT_NE(shipped.find(" " + leaf + ": "), std::string::npos) << key;
    ++n;
  }
  EXPECT_GT(n, 20);
}

TEST(Cli, ShippedConfigIsTheDefaultsFile) {
  // config/sleipnir.yaml is `sleipnir config --yaml`: regenerate it when a parameter changes.
  const auto r = run_command(kBin + " config --yaml");
  ASSERT_EQ(r.exit_code, 0);
  std::ifstream f(sleipnir::testing::project_root() / "config/sleipnir.yaml");
  const std::string shipped((std::istreambuf_iterator<char>(f)), {});
  EXPECT_EQ(r.output, shipped) << "run: build/bin/sleipnir config --yaml > config/sleipnir.yaml";
}

}  // namespace
