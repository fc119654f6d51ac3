// `sleipnir vfh`: the command-line contract (human lines, --json, --viz, exit codes, input errors).

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "run_command.hpp"
#include "sleipnir/perception/contour_rig.hpp"
#include "sleipnir/perception/contour_scene.hpp"
#include "test_data.hpp"

namespace {

using sleipnir::testing::run_command;
namespace fs = std::filesystem;

const std::string kBin = SLEIPNIR_BINARY;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sleipnir-vfh-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(VfhCommand, CanToTheLeftGivesAHeadingToTheRightAsJson) {
  const auto r = run_command(kBin + " vfh --synthetic can --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["mode"], "vfh");
  EXPECT_LT(j["heading_deg"].get<double>(), -4.0);
  EXPECT_GT(j["speed_mps"].get<double>(), 0.0);
  EXPECT_GE(j["valleys"].size(), 1u);
  EXPECT_GT(j["obstacle_cells"].get<int>(), 500);
}

TEST(VfhCommand, WallMeansStopWithExitCode3) {
  const auto r = run_command(kBin + " vfh --synthetic wall");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("speed: 0.00 m/s (stop)"), std::string::npos) << r.output;
}

TEST(VfhCommand, ReadsA16BitDisparityPngAndWritesThePicture) {
  const auto dir = temp_dir("png");
  // The shipped rig's view of two cans with a wide gap, stored as KITTI-style 16-bit (value / 256).
  const auto rig = sleipnir::perception::load_contour_rig((sleipnir::testing::project_root() / "config/vfh_rig.yaml").string());
  sleipnir::perception::ContourScene scene;
  scene.cans.push_back({8.0, 2.55, 0.3, 1.0});
  scene.cans.push_back({8.0, -2.55, 0.3, 1.0});
  const auto img = sleipnir::perception::render_scene_disparity(scene, rig.stereo, rig.mount);
  cv::Mat png(img.disparity.size(), CV_16U);
  for (int v = 0; v < png.rows; ++v)
    for (int u = 0; u < png.cols; ++u) {
      const float d = img.disparity.at<float>(v, u);
      png.at<std::uint16_t>(v, u) = std::isfinite(d) ? std::uint16_t(std::lround(d * 256.0)) : 0;
    }
  ASSERT_TRUE(cv::imwrite((dir / "d.png").string(), png));
  const auto r = run_command(kBin + " vfh --disparity " + (dir / "d.png").string() + " --viz " + (dir / "v.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("heading: "), std::string::npos);
  const cv::Mat pic = cv::imread((dir / "v.png").string());
  ASSERT_FALSE(pic.empty());
  EXPECT_EQ(pic.cols, 3 * rig.stereo.width_px);
  fs::remove_all(dir);
}

// A real outdoor range image: KITTI 2015 frame 0's ground-truth disparity (16-bit, value / 256). The
// parked car on the left (about 20 to 30 degrees left) is an obstacle; the way is straight down the road.
TEST(VfhCommand, KittiGroundTruthDisparityGivesTheRoadAhead) {
  SLEIPNIR_REQUIRE_SHARED_DATA(gt, "stereo/kitti2015_000000/disp_gt.png");
  const auto r = run_command(kBin + " vfh --json --disparity " + gt.string() + " --rig config/kitti_rig.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["mode"], "vfh");
  EXPECT_LT(std::abs(j["heading_deg"].get<double>()), 10.0);
  int blocked_left = 0, left = 0;
  for (const auto& s : j["histogram"]) {
    const double a = s["azimuth_deg"];
    if (a > 20.0 && a < 28.0) {
      ++left;
      blocked_left += s["blocked"].get<bool>();
    }
  }
  EXPECT_GT(left, 10);
  EXPECT_EQ(blocked_left, left) << "the parked car blocks its sectors";
}

TEST(VfhCommand, BadInputsNameTheSource) {
  auto r = run_command(kBin + " vfh --disparity /nonexistent/d.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("/nonexistent/d.png"), std::string::npos) << r.output;
  const auto dir = temp_dir("bad");
  std::ofstream(dir / "rig.yaml") << "rig:\n  stereo:\n    width_px: 640\n    fx_px: -3\n";
  r = run_command(kBin + " vfh --synthetic open --rig " + (dir / "rig.yaml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("rig.yaml:4: 'rig.stereo.fx_px' = -3.0 px is out of range"), std::string::npos) << r.output;
  cv::imwrite((dir / "small.png").string(), cv::Mat(10, 10, CV_16U, cv::Scalar(100)));
  r = run_command(kBin + " vfh --disparity " + (dir / "small.png").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("image is 10x10 but the rig is 640x480"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

}  // namespace
