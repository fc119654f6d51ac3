#include "sleipnir/perception/dense_stereo.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/stereo_metrics.hpp"
#include "test_data.hpp"

namespace sleipnir::perception {
namespace {

RectifiedStereo small_rig(int w, int h) {
  RectifiedStereo g;
  g.width_px = w;
  g.height_px = h;
  g.fx_px = g.fy_px = 400.0;
  g.cx_px = w / 2.0;
  g.cy_px = h / 2.0;
  g.baseline_m = 0.3;
  return g;
}

// Right view of a fronto-parallel plane at disparity d: right(x) = left(x + d), bilinear.
cv::Mat shift_left(const cv::Mat& img, double d) {
  cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -d, 0, 1, 0);
  cv::Mat out;
  cv::warpAffine(img, out, m, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

cv::Mat random_texture(int w, int h, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat small(h / 2, w / 2, CV_8U);
  rng.fill(small, cv::RNG::UNIFORM, 0, 256);
  cv::Mat img;
  cv::resize(small, img, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);  // texture with some spatial extent
  return img;
}

float median_of(const cv::Mat& m, const cv::Mat& mask) {
  std::vector<float> v;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      if (mask.at<unsigned char>(y, x) && std::isfinite(m.at<float>(y, x))) v.push_back(m.at<float>(y, x));
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

class DenseStereoCosts : public ::testing::TestWithParam<CorrelationCost> {};

TEST_P(DenseStereoCosts, RecoversSubpixelPlaneDisparity) {
  const cv::Mat left = random_texture(160, 80, 7);
  const double truth = 6.4;
  const cv::Mat right = shift_left(left, truth);
  DenseStereoOptions o;
  o.cost = GetParam();
  o.num_disparities = 16;
  DenseStereoMatcher m(o);
  DisparityImage out;
  const auto stats = m.compute(left, right, small_rig(160, 80), out);
  ASSERT_GT(stats.valid, 0.7 * (160 - 24 - 4) * (80 - 8));
  double sum_err = 0;
  int n = 0, gross = 0;
  for (int y = 0; y < out.disparity.rows; ++y)
    for (int x = 0; x < out.disparity.cols; ++x) {
      const float d = out.disparity.at<float>(y, x);
      if (!std::isfinite(d)) continue;
      sum_err += std::abs(d - truth);
      gross += std::abs(d - truth) > 1.0;
      ++n;
    }
  EXPECT_LT(sum_err / n, 0.15) << "mean subpixel error";
  EXPECT_EQ(gross, 0);
}

INSTANTIATE_TEST_SUITE_P(SadAndZncc, DenseStereoCosts, ::testing::Values(CorrelationCost::kSad, CorrelationCost::kZncc),
                         [](const auto& p) { return std::string(p.param == CorrelationCost::kSad ? "sad" : "zncc"); });

TEST(DenseStereo, ConfidenceIsLowOnRepeatedTextureAndBlandAreas) {
  // Three vertical bands: random texture, stripes with an 8 px period, flat grey.
  const int w = 240, h = 60;
  cv::Mat left = random_texture(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 80; x < 160; ++x) left.at<unsigned char>(y, x) = (x / 4) % 2 ? 200 : 40;
  left(cv::Rect(160, 0, 80, h)).setTo(128);
  const cv::Mat right = shift_left(left, 3.0);
  DenseStereoOptions o;
  o.cost = CorrelationCost::kZncc;
  o.num_disparities = 16;
  o.min_confidence = 0.0;
  DenseStereoMatcher m(o);
  DisparityImage out;
  const auto stats = m.compute(left, right, small_rig(w, h), out);

  auto band = [&](int x0, int x1) {
    cv::Mat mask = cv::Mat::zeros(h, w, CV_8U);
    mask(cv::Rect(x0, 8, x1 - x0, h - 16)).setTo(255);
    return mask;
  };
  const float textured = median_of(out.confidence, band(30, 70));
  const float repeated = median_of(out.confidence, band(100, 140));
  const float bland = median_of(out.confidence, band(180, 230));
  EXPECT_GT(textured, 0.2f);
  EXPECT_LT(repeated, 0.5f * textured) << "two equal peaks 8 px apart";
  EXPECT_LT(repeated, 0.05f);
  EXPECT_EQ(bland, 0.0f);
  EXPECT_GT(stats.bland, 40 * 40);
  // Bland pixels get no disparity.
  for (int y = 8; y < h - 8; ++y) EXPECT_TRUE(std::isnan(out.disparity.at<float>(y, 200)));
}

TEST(DenseStereo, LeftRightCheckRemovesOccludedPixels) {
  // A textured square at disparity 12 over a background at disparity 2: the background left of
  // the square's left edge is half-occluded in the right view.
  const int w = 200, h = 80;
  const cv::Mat bg = random_texture(w, h, 11), fg = random_texture(w, h, 12);
  cv::Mat left = bg.clone(), right = shift_left(bg, 2.0);
  const cv::Rect sq(90, 20, 50, 40);
  fg(sq).copyTo(left(sq));
  fg(sq).copyTo(right(sq - cv::Point(12, 0)));
  DenseStereoOptions o;
  o.num_disparities = 16;
  DisparityImage with, without;
  DenseStereoMatcher(o).compute(left, right, small_rig(w, h), with);
  o.lr_max_diff_px = -1;
  o.min_confidence = 0.0;
  const auto s_without = DenseStereoMatcher(o).compute(left, right, small_rig(w, h), without);
  EXPECT_EQ(s_without.left_right, 0);
  // Occluded strip: columns 80..89 (background seen in left only), rows inside the square.
  int wrong_with = 0, wrong_without = 0;
  for (int y = 28; y < 52; ++y)
    for (int x = 80; x < 88; ++x) {
      const float a = with.disparity.at<float>(y, x), b = without.disparity.at<float>(y, x);
      wrong_with += std::isfinite(a) && std::abs(a - 2.0f) > 1.0f;
      wrong_without += std::isfinite(b) && std::abs(b - 2.0f) > 1.0f;
    }
  EXPECT_GT(wrong_without, 20);
  EXPECT_LT(wrong_with, wrong_without / 4);
}

TEST(DenseStereo, RefusesMismatchedInputsNamingThem) {
  DenseStereoMatcher m;
  DisparityImage out;
  try {
    m.compute(cv::Mat::zeros(10, 20, CV_8U), cv::Mat::zeros(10, 21, CV_8U), small_rig(20, 10), out);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.position(), "right");
  }
  EXPECT_THROW(m.compute(cv::Mat::zeros(10, 20, CV_32F), cv::Mat::zeros(10, 20, CV_32F), small_rig(20, 10), out),
               core::InputError);
  DenseStereoOptions bad;
  bad.window_px = 8;
  EXPECT_THROW(DenseStereoMatcher{bad}, core::InputError);
}

TEST(DenseStereo, TsukubaAgainstGroundTruth) {
  SLEIPNIR_REQUIRE_SHARED_DATA(dir, "stereo/tsukuba");
  const cv::Mat left = cv::imread((dir / "left.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread((dir / "right.png").string(), cv::IMREAD_GRAYSCALE);
  cv::Mat gt;
  cv::imread((dir / "disp_gt.png").string(), cv::IMREAD_GRAYSCALE).convertTo(gt, CV_32F, 1.0 / 16.0);
  const cv::Mat mask = cv::imread((dir / "nonocc.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left.empty() || right.empty() || gt.empty() || mask.empty());
  DenseStereoOptions o;
  o.num_disparities = 16;
  DisparityImage out;
  DenseStereoMatcher(o).compute(left, right, small_rig(left.cols, left.rows), out);
  const auto s = evaluate_dense(out.disparity, gt, mask);
  EXPECT_GT(s.density, 0.6);
  EXPECT_LT(s.bad2, 0.06);
  // Confidence predicts errors: the wrong matches (before rejection) have lower confidence.
  o.min_confidence = 0.0;
  o.lr_max_diff_px = -1;
  DisparityImage raw;
  DenseStereoMatcher(o).compute(left, right, small_rig(left.cols, left.rows), raw);
  double conf_good = 0, conf_bad = 0;
  int n_good = 0, n_bad = 0;
  for (int y = 0; y < gt.rows; ++y)
    for (int x = 0; x < gt.cols; ++x) {
      const float d = raw.disparity.at<float>(y, x);
      if (!mask.at<unsigned char>(y, x) || !std::isfinite(d)) continue;
      const bool bad = std::abs(d - gt.at<float>(y, x)) > 2.0f;
      (bad ? conf_bad : conf_good) += raw.confidence.at<float>(y, x);
      ++(bad ? n_bad : n_good);
    }
  ASSERT_GT(n_bad, 100);
  EXPECT_LT(conf_bad / n_bad, 0.6 * conf_good / n_good);
}

}  // namespace
}  // namespace sleipnir::perception
