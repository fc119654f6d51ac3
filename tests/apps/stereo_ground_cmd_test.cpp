// `sleipnir stereo ground` end to end: a mirror-box frame of flat ground rendered from a camera
// mounted steeper, lower and rolled gives that mount back through the configured rig; bad input
// is refused naming the file, exit status 2.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "run_command.hpp"

namespace {

// The program with `args`; its exit status in *rc, its stdout and stderr returned.
std::string run(const std::string& args, int* rc) {
  const auto r = sleipnir::testing::run_command(std::string(SLEIPNIR_BINARY) + " " + args);
  *rc = r.exit_code;
  return r.output;
}

class StereoGroundCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("sleipnir_ground_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    // The simulated camera's own rig (f 1100 px, principal point at each half's centre).
    std::ofstream(dir_ / "rig.yaml") << "%YAML:1.0\n---\nrig: mirror_box\nframe_width: 1280\nframe_height: 1024\n"
                                        "fx: 1100.\nfy: 1100.\ncx: 639.5\ncy: 255.5\nbaseline_m: 0.30\n";
    std::ofstream(dir_ / "drive.yaml") << "perception:\n  rig:\n    file: \"" << (dir_ / "rig.yaml").string() << "\"\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(StereoGroundCommand, AFrameOfFlatGroundGivesTheCamerasMount) {
  std::ofstream(dir_ / "scene.yaml") << "obstacles: []\n";
  std::ofstream(dir_ / "mounted.yaml") << "sim:\n  camera:\n    mount:\n      pitch_rad: 0.17\n      roll_rad: 0.01\n"
                                          "      height_m: 1.45\n";
  int rc = 0;
  std::string out = run("render --scene " + (dir_ / "scene.yaml").string() + " --config " + (dir_ / "mounted.yaml").string() +
                            " --out " + (dir_ / "pad").string(),
                        &rc);
  ASSERT_EQ(rc, 0) << out;
  out = run("stereo ground --frame " + (dir_ / "pad" / "frame.png").string() + " --config " + (dir_ / "drive.yaml").string() +
                " --json",
            &rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_NEAR(j["pitch_rad"].get<double>(), 0.17, 0.002) << out;
  EXPECT_NEAR(j["roll_rad"].get<double>(), 0.01, 0.002) << out;
  EXPECT_NEAR(j["height_m"].get<double>(), 1.45, 0.01) << out;
  EXPECT_DOUBLE_EQ(j["configured"]["pitch_rad"].get<double>(), 0.15) << out;
  EXPECT_GT(j["inliers"].get<int>(), j["points"].get<int>() * 8 / 10) << out;
  // Without --json: the block to put in the configuration.
  out = run("stereo ground --frame " + (dir_ / "pad" / "frame.png").string() + " --config " + (dir_ / "drive.yaml").string(), &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("perception:\n  rig:\n    mount:\n      height_m: 1.45"), std::string::npos) << out;
}

TEST_F(StereoGroundCommand, BadFramesAreRefusedNamingTheFile) {
  int rc = 0;
  const std::string cfg = " --config " + (dir_ / "drive.yaml").string();
  std::string out = run("stereo ground --frame " + (dir_ / "missing.png").string() + cfg, &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find((dir_ / "missing.png").string() + ": cannot read the image"), std::string::npos) << out;
  // A frame of another size than the rig's.
  cv::imwrite((dir_ / "small.png").string(), cv::Mat(100, 64, CV_8UC1, cv::Scalar(128)));
  out = run("stereo ground --frame " + (dir_ / "small.png").string() + cfg, &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find((dir_ / "small.png").string()), std::string::npos) << out;
  // A featureless frame: no ground to fit.
  cv::imwrite((dir_ / "grey.png").string(), cv::Mat(1024, 1280, CV_8UC1, cv::Scalar(128)));
  out = run("stereo ground --frame " + (dir_ / "grey.png").string() + cfg, &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find((dir_ / "grey.png").string() + ": only 0 ground points"), std::string::npos) << out;
}

}  // namespace
