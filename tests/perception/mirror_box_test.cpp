#include "sleipnir/perception/mirror_box.hpp"

#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"

namespace sleipnir::perception {
namespace {

cv::Mat random_view(int w, int h, unsigned seed) {
  cv::Mat v(h, w, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(v, cv::RNG::UNIFORM, 0, 256);
  return v;
}

TEST(MirrorBox, ComposeThenSplitGivesBackThePair) {
  const cv::Mat upper = random_view(128, 51, 1), lower = random_view(128, 51, 2);
  const cv::Mat frame = compose_mirror_frame(upper, lower);
  ASSERT_EQ(frame.rows, 102);
  // The recorded frame really is mirrored: the top half's first column is the upper view's last.
  EXPECT_EQ(frame.at<std::uint8_t>(0, 0), upper.at<std::uint8_t>(0, 127));
  // ... and the bottom half is upside down as well.
  EXPECT_EQ(frame.at<std::uint8_t>(101, 0), lower.at<std::uint8_t>(0, 127));
  const MirrorViews v = unmirror_frame(frame);
  EXPECT_EQ(cv::norm(v.upper, upper, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(v.lower, lower, cv::NORM_INF), 0.0);
  const MirrorPair p = split_mirror_frame(frame);
  ASSERT_EQ(p.reference.size(), cv::Size(51, 128)) << "transposed: rows are the vertical epipolar lines";
  cv::Mat t;
  cv::transpose(upper, t);
  EXPECT_EQ(cv::norm(p.reference, t, cv::NORM_INF), 0.0);
  cv::transpose(lower, t);
  EXPECT_EQ(cv::norm(p.other, t, cv::NORM_INF), 0.0);
}

TEST(MirrorBox, VerticalDisparityBecomesRowDisparity) {
  // A scene point seen at (x 40, y 30) by the upper camera and (40, 21) by the lower one:
  // d = y_upper - y_lower = 9, and in the transposed pair x_left - x_right = 9 on row 40.
  cv::Mat upper(64, 80, CV_8UC1, cv::Scalar(0)), lower = upper.clone();
  upper.at<std::uint8_t>(30, 40) = 255;
  lower.at<std::uint8_t>(21, 40) = 255;
  const MirrorPair p = split_mirror_frame(compose_mirror_frame(upper, lower));
  cv::Point a, b;
  cv::minMaxLoc(p.reference, nullptr, nullptr, nullptr, &a);
  cv::minMaxLoc(p.other, nullptr, nullptr, nullptr, &b);
  EXPECT_EQ(a.y, 40);
  EXPECT_EQ(b.y, 40);
  EXPECT_EQ(a.x - b.x, 9);
}

TEST(MirrorBox, GeometryOfTheTransposedPair) {
  MirrorBox m;
  m.fx_px = 900;
  m.fy_px = 910;
  m.cx_px = 640;
  m.cy_px = 250;
  m.baseline_m = 0.25;
  const RectifiedStereo g = m.rectified();
  EXPECT_EQ(g.width_px, 512);
  EXPECT_EQ(g.height_px, 1280);
  EXPECT_DOUBLE_EQ(g.fx_px, 910);  // the disparity runs along the original columns' focal length fy
  EXPECT_DOUBLE_EQ(g.cx_px, 250);
  EXPECT_DOUBLE_EQ(g.depth_m(10.0), 910 * 0.25 / 10.0);
  // A point right of and below the optical axis in the upper camera.
  const Eigen::Vector3d cam(0.5, 0.2, 10.0);
  const double u = m.cx_px + m.fx_px * cam.x() / cam.z(), v = m.cy_px + m.fy_px * cam.y() / cam.z();
  const double d = g.disparity_px(cam.z());
  const Eigen::Vector3d back = MirrorBox::to_camera(g.point_m(v, u, d));  // transposed pixel = (v, u)
  EXPECT_TRUE(back.isApprox(cam, 1e-9)) << back.transpose();
}

TEST(MirrorBox, RefusesOddFramesAndBadRigFiles) {
  EXPECT_THROW(split_mirror_frame(cv::Mat(101, 64, CV_8UC1, cv::Scalar(0)), "cam0"), core::InputError);
  try {
    split_mirror_frame(cv::Mat(), "frame_0007.png");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.source(), "frame_0007.png");
  }
  const auto dir = std::filesystem::temp_directory_path();
  const std::string good = (dir / "sleipnir_mirror_box_test.yaml").string();
  MirrorBox m;
  m.baseline_m = 0.31;
  m.save(good);
  EXPECT_DOUBLE_EQ(MirrorBox::load(good).baseline_m, 0.31);
  const std::string bad = (dir / "sleipnir_mirror_box_bad.yaml").string();
  std::ofstream(bad) << "%YAML:1.0\n---\nrig: mirror_box\nframe_width: 1280\nframe_height: 1024\nfx: 900\nfy: 900\ncx: 640\ncy: 256\n";
  try {
    MirrorBox::load(bad);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.position(), "baseline_m");
  }
}

}  // namespace
}  // namespace sleipnir::perception
