#include "sleipnir/perception/sparse_detail.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace sleipnir::perception {
namespace {

// A smooth random texture and the same scene 11 px further left in the right view.
void textured_pair(cv::Mat& left, cv::Mat& right) {
  cv::Mat big(300, 460, CV_8UC1);
  cv::RNG rng(4);
  rng.fill(big, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(big, big, cv::Size(0, 0), 1.5);
  cv::normalize(big, big, 0, 255, cv::NORM_MINMAX);
  left = big(cv::Rect(20, 0, 400, 300)).clone();
  right = big(cv::Rect(31, 0, 400, 300)).clone();  // x_right = x_left - 11
}

TEST(VariableDetail, FoveaIsFinerAndCoarsensNothingButThePeripheryAtSpeed) {
  cv::Mat left, right;
  textured_pair(left, right);
  SparseStereoOptions base = SparseStereoOptions::accurate();
  base.matching.max_disparity_px = 24;
  DetailOptions d;
  const VariableDetailStereo vd(base, d);
  const cv::Rect f = vd.fovea(left.size());
  const auto count = [&](const SparseStereoResult& r, bool in) {
    int n = 0;
    for (const auto& m : r.matches) n += f.contains(cv::Point(int(m.x_px), int(m.y_px))) == in;
    return n;
  };
  const auto slow = vd.compute(left, right, RectifiedStereo{}, 0.0);
  const auto fast = vd.compute(left, right, RectifiedStereo{}, 10.0);
  const double fovea_area = f.area(), outer_area = double(left.total()) - f.area();
  EXPECT_GT(count(slow, true) / fovea_area, 4.0 * count(slow, false) / outer_area) << "denser in the fovea";
  EXPECT_EQ(count(slow, true), count(fast, true)) << "speed leaves the fovea alone";
  EXPECT_LT(count(fast, false), count(slow, false)) << "the periphery coarsens at speed";
  int good = 0, fovea_points = 0;
  for (const auto& m : slow.matches) {
    if (!f.contains(cv::Point(int(m.x_px), int(m.y_px)))) continue;
    ++fovea_points;
    good += std::fabs(m.disparity_px - 11.0f) < 0.5f;
  }
  EXPECT_GT(good, fovea_points * 95 / 100);
}

TEST(VariableDetail, SerialAndParallelAgree) {
  cv::Mat left, right;
  textured_pair(left, right);
  SparseStereoOptions base = SparseStereoOptions::accurate();
  base.matching.max_disparity_px = 24;
  DetailOptions d;
  const auto a = VariableDetailStereo(base, d).compute(left, right, RectifiedStereo{}, 0.0);
  d.parallel = false;
  const auto b = VariableDetailStereo(base, d).compute(left, right, RectifiedStereo{}, 0.0);
  ASSERT_EQ(a.matches.size(), b.matches.size());
  for (std::size_t k = 0; k < a.matches.size(); ++k) EXPECT_FLOAT_EQ(a.matches[k].disparity_px, b.matches[k].disparity_px);
}

}  // namespace
}  // namespace sleipnir::perception
