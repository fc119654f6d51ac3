// `sleipnir render chessboards` and `sleipnir stereo calibrate --mirror-box` end to end: frames
// rendered through given optics calibrate into a mirror-box rig file that RigInput loads; bad
// input is refused with the file's name and exit status 2.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "run_command.hpp"

#include "sleipnir/perception/mirror_box.hpp"
#include "sleipnir/perception/rig_input.hpp"

namespace {

// The program with `args`; its exit status in *rc, its stdout and stderr returned.
std::string run(const std::string& args, int* rc) {
  const auto r = sleipnir::testing::run_command(std::string(SLEIPNIR_BINARY) + " " + args);
  *rc = r.exit_code;
  return r.output;
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("sleipnir_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(MirrorBoxCalibrateCommand, RenderedChessboardsCalibrateIntoARigFile) {
  const auto dir = scratch("mb_calibrate");
  int rc = 0;
  std::string out = run("render chessboards --scale 0.5 --count 12 --seed 4 --k1 -0.1 --upper-rx-deg 0.4 --out " +
                            (dir / "boards").string() + " --json",
                        &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_EQ(nlohmann::json::parse(out)["frames"], 12) << out;
  const cv::Mat frame = cv::imread((dir / "boards" / "board000.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(frame.cols, 640);
  EXPECT_EQ(frame.rows, 512);
  // No --square-m: the folder's boards.json gives the 8 cm board (the 0.025 m default would scale
  // the baseline to 0.094 m).
  out = run("stereo calibrate --mirror-box --frames " + (dir / "boards").string() + " --out " +
                (dir / "rig.yaml").string() + " --json",
            &rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_GE(j["frames"].get<int>(), 10) << out;
  EXPECT_LT(j["stereo_rms_px"].get<double>(), 0.2) << out;
  EXPECT_NEAR(j["upper_fx_px"].get<double>(), 550.0, 5.5) << out;
  // 11 of 12 boards: the views' intrinsics and their pose refined together, so the baseline is the
  // rendered one (T.z was 6.6 cm off with each view's intrinsics frozen first: it traded with the
  // 0.4 degree pitch and the principal points; 1.7 mm now).
  EXPECT_NEAR(j["T_m"][1].get<double>(), -0.30, 0.003) << out;
  EXPECT_LT(std::abs(j["T_m"][2].get<double>()), 0.005) << out;
  EXPECT_NEAR(j["baseline_m"].get<double>(), 0.30, 0.003) << out;
  EXPECT_NEAR(j["upper_distortion"][0].get<double>(), -0.1, 0.015) << out;
  const auto box = sleipnir::perception::MirrorBox::load((dir / "rig.yaml").string());
  ASSERT_TRUE(box.calibration.has_value());
  EXPECT_EQ(box.frame_width_px, 640);
  EXPECT_EQ(box.frame_height_px, 512);
  sleipnir::perception::RigOptions o;
  o.file = (dir / "rig.yaml").string();
  EXPECT_EQ(sleipnir::perception::RigInput::load(o).geometry().width_px, 256);
  std::filesystem::remove_all(dir);
}

TEST(MirrorBoxCalibrateCommand, BadFramesAreRefusedNamingTheFile) {
  const auto dir = scratch("mb_bad");
  int rc = 0;
  // Not a folder.
  std::string out = run("stereo calibrate --mirror-box --frames " + (dir / "missing").string(), &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find((dir / "missing").string() + ": not a folder"), std::string::npos) << out;
  // An unreadable frame.
  std::ofstream(dir / "a.png") << "not a png";
  out = run("stereo calibrate --mirror-box --frames " + dir.string(), &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find((dir / "a.png").string() + ": cannot read the image"), std::string::npos) << out;
  // An odd height.
  std::filesystem::remove(dir / "a.png");
  cv::imwrite((dir / "b.png").string(), cv::Mat(101, 64, CV_8UC1, cv::Scalar(128)));
  out = run("stereo calibrate --mirror-box --frames " + dir.string(), &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find((dir / "b.png").string() + ": frame height 101 px is odd"), std::string::npos) << out;
  // Frames without a board: too few found.
  std::filesystem::remove(dir / "b.png");
  for (int i = 0; i < 4; ++i)
    cv::imwrite((dir / ("c" + std::to_string(i) + ".png")).string(), cv::Mat(100, 64, CV_8UC1, cv::Scalar(128)));
  out = run("stereo calibrate --mirror-box --frames " + dir.string(), &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("c0.png (upper view): the chessboard was found in only 0 of 4 pairs; need 3"), std::string::npos) << out;
  // A boards.json without its board.
  std::ofstream(dir / "boards.json") << "{\"board\": {\"cols\": 9}}";
  out = run("stereo calibrate --mirror-box --frames " + dir.string(), &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find((dir / "boards.json").string() + ":board: expected {cols, rows, square_m}"), std::string::npos) << out;
  // --frames without --mirror-box is a usage error.
  out = run("stereo calibrate --frames " + dir.string(), &rc);
  EXPECT_NE(rc, 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
