// `sleipnir sim --faults SPEC` and `sim.faults` in a configuration file: run the real binary.

#include <unistd.h>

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
  const fs::path d = fs::temp_directory_path() / ("sleipnir-faults-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(SimFaultsCommand, ReportsEachFaultsResponseAndDrawsThem) {
  const auto dir = temp_dir("run");
  const auto r = run_command(kBin + " sim --quiet --json --distance 70 --cans 0 --perception none --faults estop_pause@8,estop_run@11,can_loss@16+1 --out " +
                             (dir / "o").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "o/summary.json"));
  ASSERT_EQ(j["faults"].size(), 3u) << j.dump();
  EXPECT_EQ(j["faults"][0]["spec"], "estop_pause@8");
  EXPECT_EQ(j["faults"][2]["type"], "can_loss");
  for (const auto& f : j["faults"]) EXPECT_TRUE(f["ok"].get<bool>()) << f.dump();
  EXPECT_TRUE(j["faults"][0]["stopped_in_time"].get<bool>());
  EXPECT_TRUE(j["faults"][2]["recovered"].get<bool>());
  EXPECT_TRUE(j["completed"].get<bool>());
  EXPECT_GE(j["supervisor_log"].size(), 4u);
  const cv::Mat png = cv::imread((dir / "o/faults_1.png").string());
  EXPECT_FALSE(png.empty());
  fs::remove_all(dir);
}

TEST(SimFaultsCommand, BadSpecIsRefusedNamingTheCharacter) {
  const auto dir = temp_dir("bad");
  const auto r = run_command(kBin + " sim --quiet --faults can_loss@1+2,gps_drop@3 --out " + (dir / "o").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--faults:char 14: unknown fault type 'gps_drop'"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(SimFaultsCommand, ReadsTheFaultsOfAConfigurationFile) {
  const auto dir = temp_dir("cfg");
  std::ofstream(dir / "c.yaml") << "sim:\n  faults:\n    - {type: estop_disable, at_s: 6}\n";
  const auto r = run_command(kBin + " sim --quiet --json --config " + (dir / "c.yaml").string() + " --out " + (dir / "o").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;  // stood for good after DISABLE, as it should
  const auto j = nlohmann::json::parse(std::ifstream(dir / "o/summary.json"));
  ASSERT_EQ(j["faults"].size(), 1u);
  EXPECT_FALSE(j["faults"][0]["recovered"].get<bool>());
  EXPECT_EQ(j["stop_reason"], "stopped: e-stop DISABLE");
  std::ofstream(dir / "bad.yaml") << "sim:\n  faults:\n    - {type: estop_disable, at_s: 6}\n    - {type: gps_jump, at_s: 9}\n";
  const auto bad = run_command(kBin + " sim --quiet --config " + (dir / "bad.yaml").string() + " --out " + (dir / "p").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("bad.yaml:4: gps_jump needs a value"), std::string::npos) << bad.output;
  fs::remove_all(dir);
}

}  // namespace
