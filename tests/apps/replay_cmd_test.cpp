// `sleipnir sim --record DIR` then `sleipnir replay DIR`: a simulated trial on the shipped
// configuration (its course, its sensors with their noise, its camera at the shipped resolution)
// replays to the very same CAN frames, for each matcher, with and without faults: run the real
// binary, as a user would (README, "Record and replay").

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.hpp"

namespace {

using sleipnir::testing::run_command;
namespace fs = std::filesystem;

const std::string kBin = SLEIPNIR_BINARY;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sleipnir-replay-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

nlohmann::json first_json_line(const std::string& output) {
  return nlohmann::json::parse(output.substr(0, output.find('\n')));
}

struct ReplayCase {
  const char* name;
  const char* perception;
  const char* faults;  // "" for none
};

void PrintTo(const ReplayCase& c, std::ostream* os) { *os << c.perception << (*c.faults ? " with " : "") << c.faults; }

class RecordedTrial : public ::testing::TestWithParam<ReplayCase> {};

// The shipped trial's first 12 s (the configuration's time limit is the one change: a short run
// keeps the test quick; the route section is the issue's `--from-station 0 --distance 110`).
TEST_P(RecordedTrial, ReplaysToTheVeryCommandsItSent) {
  const auto& c = GetParam();
  const auto dir = temp_dir(c.name);
  std::ofstream(dir / "short.yaml") << "sim:\n  site_visit:\n    time_limit_s: 12.0\n";
  std::string cmd = kBin + " sim --quiet --json --from-station 0 --distance 110 --perception " + c.perception +
                    " --config " + (dir / "short.yaml").string() + " --out " + (dir / "live").string() + " --record " +
                    (dir / "log").string();
  if (*c.faults) cmd += std::string(" --faults ") + c.faults;
  const auto live = run_command(cmd);
  ASSERT_EQ(live.exit_code, 3) << live.output;  // the time limit ends it before the finish
  const auto trial = first_json_line(live.output);
  EXPECT_EQ(trial["stop_reason"], "time limit") << trial.dump();
  // It drove (with the faults it stops for the dropout at 3 s and moves again between them).
  EXPECT_GT(trial["distance_m"].get<double>(), *c.faults ? 2.0 : 10.0) << "it drove";

  const auto r = run_command(kBin + " replay --json " + (dir / "log").string() + " --out " + (dir / "rp").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = first_json_line(r.output);
  EXPECT_TRUE(j["identical"].get<bool>()) << j.dump();
  EXPECT_EQ(j["command_mismatches"], 0) << j.dump();
  EXPECT_EQ(j["sent_mismatches"], 0) << j.dump();
  EXPECT_EQ(j["can_frames_sent"], j["can_frames_sent_in_log"]);
  EXPECT_EQ(j["max_steering_difference_rad"].get<double>(), 0.0);
  EXPECT_GE(j["cycles"].get<int>(), 12 * 20);
  if (std::string(c.perception) != "none") {
    EXPECT_GT(j["frames"].get<int>(), 90);
  }
  fs::remove_all(dir);
}

// Faults on every link the log keeps: the receiver's bytes, the camera's frames, the bus's timing,
// the e-stop.
constexpr const char* kFaults = "gps_dropout@3+1,camera_frozen@5+1,can_delay@7+1:0.3,estop_pause@9,estop_run@10.5";

INSTANTIATE_TEST_SUITE_P(
    ShippedTrial, RecordedTrial,
    ::testing::Values(ReplayCase{"dense", "dense", ""}, ReplayCase{"sparse", "sparse", ""}, ReplayCase{"none", "none", ""},
                      ReplayCase{"dense_faults", "dense", kFaults}, ReplayCase{"sparse_faults", "sparse", kFaults},
                      ReplayCase{"none_faults", "none", kFaults}),
    [](const auto& p) { return std::string(p.param.name); });

// The issue's own reproduction, whole: the shipped default trial over the first 110 m, finished.
TEST(RecordedTrial, TheShippedDefaultTrialReplaysIdentically) {
  const auto dir = temp_dir("default");
  const auto live = run_command(kBin + " sim --quiet --json --from-station 0 --distance 110 --out " + (dir / "live").string() +
                                " --record " + (dir / "log").string());
  ASSERT_EQ(live.exit_code, 0) << live.output;
  EXPECT_TRUE(first_json_line(live.output)["succeeded"].get<bool>());
  const auto r = run_command(kBin + " replay --json " + (dir / "log").string() + " --out " + (dir / "rp").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = first_json_line(r.output);
  EXPECT_TRUE(j["identical"].get<bool>()) << j.dump();
  EXPECT_EQ(j["can_frames_sent"], j["can_frames_sent_in_log"]);
  fs::remove_all(dir);
}

// A trial on the raw mirror-box frame (sim.site_visit.raw_frame: lens distortion and mirror tilts
// drawn from the seed, a rig calibrated on rendered chessboards) logs its rig, and the replay
// rectifies each raw frame through it: the very same commands. A log whose rig file is gone is
// refused, naming the file.
TEST(RecordedTrial, ARawFrameTrialReplaysThroughItsLoggedRig) {
  const auto dir = temp_dir("raw_frame");
  std::ofstream(dir / "raw.yaml") << "sim:\n  site_visit:\n    time_limit_s: 8.0\n    raw_frame:\n      enabled: true\n";
  const auto live = run_command(kBin + " sim --quiet --json --from-station 0 --distance 110 --config " + (dir / "raw.yaml").string() +
                                " --out " + (dir / "live").string() + " --record " + (dir / "log").string());
  ASSERT_EQ(live.exit_code, 3) << live.output;  // the time limit ends it
  EXPECT_GT(first_json_line(live.output)["distance_m"].get<double>(), 5.0) << "it drove";

  const auto manifest = nlohmann::json::parse(std::ifstream(dir / "log" / "manifest.json"));
  ASSERT_EQ(manifest["files"]["rig"], "rig.yaml") << manifest["files"].dump();
  ASSERT_TRUE(fs::is_regular_file(dir / "log" / "rig.yaml"));
  EXPECT_NE(manifest["rig"]["fx_px"].get<double>(), 550.0) << "the calibrated rig's geometry, not the ideal 1100 px x 0.5";

  const auto r = run_command(kBin + " replay --json " + (dir / "log").string() + " --out " + (dir / "rp").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = first_json_line(r.output);
  EXPECT_TRUE(j["identical"].get<bool>()) << j.dump();
  EXPECT_EQ(j["command_mismatches"], 0) << j.dump();
  EXPECT_EQ(j["sent_mismatches"], 0) << j.dump();
  EXPECT_EQ(j["can_frames_sent"], j["can_frames_sent_in_log"]);
  EXPECT_GT(j["frames"].get<int>(), 50);

  fs::rename(dir / "log" / "rig.yaml", dir / "rig.yaml");
  const auto missing = run_command(kBin + " replay --json " + (dir / "log").string() + " --out " + (dir / "rp2").string());
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find((dir / "log" / "rig.yaml").string() + ": missing from the log"), std::string::npos)
      << missing.output;
  fs::remove_all(dir);
}

}  // namespace
