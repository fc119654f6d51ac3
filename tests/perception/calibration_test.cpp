#include "sleipnir/perception/calibration.hpp"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sleipnir/core/error.hpp"
#include "test_data.hpp"

namespace sleipnir::perception {
namespace {

std::vector<std::pair<std::string, std::string>> chessboard_pairs(const std::filesystem::path& dir) {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (int k = 1; k <= 14; ++k) {
    char l[32], r[32];
    std::snprintf(l, sizeof l, "left%02d.jpg", k);
    std::snprintf(r, sizeof r, "right%02d.jpg", k);
    if (std::filesystem::exists(dir / l)) pairs.emplace_back((dir / l).string(), (dir / r).string());
  }
  return pairs;
}

// Calibrates the shared rig and compares the left camera with the published calibration.
TEST(Calibration, ChessboardPairsMatchThePublishedLeftIntrinsics) {
  SLEIPNIR_REQUIRE_SHARED_DATA(dir, "calib/chessboard_pairs/reference_left_intrinsics.yml");
  const auto folder = dir.parent_path();
  CalibrationReport rep;
  const StereoRig rig = calibrate_stereo(chessboard_pairs(folder), ChessboardOptions{}, rep);
  const PinholeCamera ref = PinholeCamera::load(dir.string());
  EXPECT_GE(rep.pairs_found, 10);
  EXPECT_LT(rep.left_rms_px, 0.5) << "published: 0.39 px";
  EXPECT_LT(rep.stereo_rms_px, 1.0);
  EXPECT_NEAR(rig.left.fx_px(), ref.fx_px(), 0.01 * ref.fx_px());
  EXPECT_NEAR(rig.left.fy_px(), ref.fy_px(), 0.01 * ref.fy_px());
  EXPECT_NEAR(rig.left.cx_px(), ref.cx_px(), 5.0);
  EXPECT_NEAR(rig.left.cy_px(), ref.cy_px(), 5.0);
  EXPECT_NEAR(rig.left.distortion[0], ref.distortion[0], 0.05) << "k1";
  // Squares of 25 mm: a baseline of a few centimetres to decimetres, along x.
  EXPECT_GT(std::fabs(rig.translation_m[0]), 0.02);
  EXPECT_GT(std::fabs(rig.translation_m[0]), 5 * std::fabs(rig.translation_m[1]));

  // Rectified, the board's corners lie on the same rows in both views.
  const Rectifier rect(rig);
  const auto pairs = chessboard_pairs(folder);
  cv::Mat l, r;
  rect.apply(cv::imread(pairs[0].first, cv::IMREAD_GRAYSCALE), cv::imread(pairs[0].second, cv::IMREAD_GRAYSCALE), l, r);
  std::vector<cv::Point2f> cl, cr;
  ASSERT_TRUE(cv::findChessboardCorners(l, cv::Size(9, 6), cl));
  ASSERT_TRUE(cv::findChessboardCorners(r, cv::Size(9, 6), cr));
  double dy = 0.0, dx = 0.0;
  for (std::size_t k = 0; k < cl.size(); ++k) {
    dy += std::fabs(cl[k].y - cr[k].y);
    dx += cl[k].x - cr[k].x;
  }
  EXPECT_LT(dy / cl.size(), 1.0) << "mean row difference after rectification";
  EXPECT_GT(dx / cl.size(), 0.0) << "positive disparity";

  // The rig survives a round trip through its YAML file.
  const std::string path = (std::filesystem::temp_directory_path() / "sleipnir_rig_test.yaml").string();
  rig.save(path);
  const StereoRig back = StereoRig::load(path);
  EXPECT_NEAR(back.rectified.baseline_m, rig.rectified.baseline_m, 1e-9);
  EXPECT_NEAR(back.left.fx_px(), rig.left.fx_px(), 1e-9);
}

TEST(Calibration, RefusesUnreadableImagesAndFilesWithoutCameras) {
  EXPECT_THROW(calibrate_stereo({{"/nonexistent/left01.jpg", "/nonexistent/right01.jpg"}}, ChessboardOptions{},
                                *std::make_unique<CalibrationReport>()),
               core::InputError);
  const std::string path = (std::filesystem::temp_directory_path() / "sleipnir_rig_bad.yaml").string();
  {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "rig" << "two_cameras" << "left_camera_matrix" << cv::Mat::eye(3, 3, CV_64F);
  }
  try {
    StereoRig::load(path);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.position(), "left_distortion_coefficients") << e.what();
  }
}

}  // namespace
}  // namespace sleipnir::perception
