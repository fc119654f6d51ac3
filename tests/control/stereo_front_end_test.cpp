#include "sleipnir/control/stereo_front_end.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace sleipnir::control {
namespace {

// A textured pair whose right image is the left shifted by `d` px: every matched pixel has disparity d.
void shifted_pair(int w, int h, int d, cv::Mat& left, cv::Mat& right, int seed) {
  cv::Mat wide(h, w + d, CV_8UC1);
  cv::theRNG().state = std::uint64_t(seed);
  cv::randu(wide, 0, 255);
  cv::GaussianBlur(wide, wide, cv::Size(3, 3), 0.8);
  left = wide.colRange(0, w).clone();
  right = wide.colRange(d, w + d).clone();
}

CameraRig rig(int w, int h, bool transposed) {
  CameraRig r;
  r.geometry = {w, h, 200.0, 200.0, w / 2.0, h / 2.0, 0.3};
  r.transposed = transposed;
  return r;
}

double median_disparity(const perception::DisparityImage& d) {
  std::vector<float> v;
  for (int y = 0; y < d.disparity.rows; ++y)
    for (int x = 0; x < d.disparity.cols; ++x)
      if (std::isfinite(d.disparity.at<float>(y, x))) v.push_back(d.disparity.at<float>(y, x));
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(StereoFrontEnd, MatchesAGoodPairAndStampsIt) {
  StereoFrontEnd fe(rig(120, 80, false), Perception::kDense, {}, 10.0);
  cv::Mat l, r;
  shifted_pair(120, 80, 7, l, r, 1);
  const auto out = fe.process(l, r, 12.5);
  EXPECT_EQ(out.health, FrameHealth::kGood);
  ASSERT_TRUE(out.disparity.has_value());
  EXPECT_DOUBLE_EQ(out.disparity->t_s, 12.5);
  EXPECT_NEAR(median_disparity(*out.disparity), 7.0, 0.25);
}

TEST(StereoFrontEnd, AFrozenOrBlackFrameIsReportedAndNotMatched) {
  StereoFrontEnd fe(rig(120, 80, false), Perception::kDense, {}, 10.0);
  cv::Mat l, r;
  shifted_pair(120, 80, 5, l, r, 2);
  ASSERT_TRUE(fe.process(l, r, 1.0).disparity);
  EXPECT_EQ(fe.frames_matched(), 1u);
  const auto frozen = fe.process(l, r, 1.1);
  EXPECT_EQ(fe.frames_matched(), 1u) << "a frozen frame is not matched";
  EXPECT_EQ(frozen.health, FrameHealth::kFrozen);
  EXPECT_FALSE(frozen.disparity);
  cv::Mat l2, r2;
  shifted_pair(120, 80, 5, l2, r2, 3);
  const auto black = fe.process(l2, cv::Mat(80, 120, CV_8UC1, cv::Scalar(2)), 1.2);
  EXPECT_EQ(black.health, FrameHealth::kBlack) << "a dead lower camera spoils the pair";
  EXPECT_FALSE(black.disparity);
}

TEST(StereoFrontEnd, AMirrorBoxPairComesBackUpright) {
  // The transposed pair is 80 rows x 120 columns; upright it is 120 rows x 80 columns.
  StereoFrontEnd fe(rig(120, 80, true), Perception::kDense, {}, 10.0);
  cv::Mat l, r;
  shifted_pair(120, 80, 6, l, r, 4);
  const auto out = fe.process(l, r, 0.0);
  ASSERT_TRUE(out.disparity);
  EXPECT_EQ(out.disparity->disparity.rows, 120);
  EXPECT_EQ(out.disparity->disparity.cols, 80);
  EXPECT_EQ(out.disparity->geometry.width_px, 80);
  EXPECT_NEAR(median_disparity(*out.disparity), 6.0, 0.25);
}

TEST(StereoFrontEnd, WithoutPerceptionFramesAreOnlyChecked) {
  StereoFrontEnd fe(rig(120, 80, false), Perception::kNone, {}, 10.0);
  cv::Mat l, r;
  shifted_pair(120, 80, 6, l, r, 5);
  const auto out = fe.process(l, r, 0.0);
  EXPECT_EQ(out.health, FrameHealth::kGood);
  EXPECT_FALSE(out.disparity);
}

// The sparse matcher's fovea (when enabled) follows the speed: it starts at the stopping distance,
// so at speed its lower edge moves up the upright image; transposed rigs get it transposed back.
TEST(StereoFrontEnd, TheSparseFoveaMovesOutWithSpeed) {
  perception::StereoOptions o;
  o.fovea.enabled = true;
  o.sparse.matching.max_disparity_px = 16;
  CameraRig upright = rig(320, 240, false);
  upright.mount.height_m = 1.5;
  upright.mount.pitch_rad = 0.2;
  StereoFrontEnd fe(upright, Perception::kSparse, o, 10.0);
  const cv::Rect still = fe.fovea(0.0), fast = fe.fovea(8.0);
  ASSERT_FALSE(still.empty());
  ASSERT_FALSE(fast.empty());
  EXPECT_LT(fast.br().y, still.br().y);
  CameraRig transposed = rig(240, 320, true);  // the same camera, its pair stored transposed
  transposed.mount = upright.mount;
  StereoFrontEnd ft(transposed, Perception::kSparse, o, 10.0);
  const cv::Rect t = ft.fovea(0.0);
  EXPECT_EQ(t, cv::Rect(still.y, still.x, still.height, still.width));
  // Dense and a disabled fovea have none.
  EXPECT_TRUE(StereoFrontEnd(upright, Perception::kDense, o, 10.0).fovea(0.0).empty());
  o.fovea.enabled = false;
  EXPECT_TRUE(StereoFrontEnd(upright, Perception::kSparse, o, 10.0).fovea(0.0).empty());
  // A fovea'd sparse pair is matched.
  o.fovea.enabled = true;
  StereoFrontEnd fm(upright, Perception::kSparse, o, 10.0);
  cv::Mat l, r;
  shifted_pair(320, 240, 6, l, r, 6);
  const auto out = fm.process(l, r, 0.0, 2.0);
  ASSERT_TRUE(out.disparity);
  EXPECT_NEAR(median_disparity(*out.disparity), 6.0, 0.5);
  EXPECT_EQ(fm.frames_matched(), 1u);
}

// Dense stereo with detail (perception.dense_detail): a fovea from the rig's mount, and the upright
// disparity images at the coarse resolution, the geometry output_geometry() gives (the autopilot's
// contour tables are built for it).
TEST(StereoFrontEnd, TheDenseDetailGivesAFoveaAndHalfScaleOutput) {
  perception::StereoOptions o;
  o.dense.num_disparities = 32;
  o.dense_detail.enabled = true;
  o.dense_detail.band.min_range_m = 4.0;
  CameraRig transposed = rig(240, 320, true);  // a 320 x 240 upright camera, its pair stored transposed
  transposed.mount.height_m = 1.5;
  transposed.mount.pitch_rad = 0.2;
  StereoFrontEnd fe(transposed, Perception::kDense, o, 10.0);
  EXPECT_FALSE(fe.fovea(0.0).empty());
  const perception::RectifiedStereo out_geometry = fe.output_geometry();
  EXPECT_EQ(out_geometry.width_px, 160);  // upright, half scale
  EXPECT_EQ(out_geometry.height_px, 120);
  EXPECT_DOUBLE_EQ(out_geometry.fx_px, 100.0);
  cv::Mat l, r;
  shifted_pair(240, 320, 8, l, r, 7);
  const auto out = fe.process(l, r, 0.0, 3.0);
  ASSERT_TRUE(out.disparity);
  EXPECT_EQ(out.disparity->geometry, out_geometry);
  EXPECT_EQ(out.disparity->disparity.size(), cv::Size(160, 120));
  EXPECT_NEAR(median_disparity(*out.disparity), 4.0, 0.25);  // 8 px at the full resolution
  // Without the detail: the pair's own resolution.
  o.dense_detail.enabled = false;
  EXPECT_EQ(StereoFrontEnd(transposed, Perception::kDense, o, 10.0).output_geometry(),
            perception::transposed(transposed.geometry));
}

}  // namespace
}  // namespace sleipnir::control
