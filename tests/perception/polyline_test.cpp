#include "sleipnir/perception/polyline.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sleipnir/perception/sparse_stereo.hpp"

namespace sleipnir::perception {
namespace {

SparseStereoOptions synthetic_options() {
  SparseStereoOptions o = SparseStereoOptions::accurate();
  o.matching.max_disparity_px = 24;
  return o;
}

// A bright rectangle on a dark ground, the right view shifted left by `d` px.
void rectangle_pair(double d, cv::Mat& left, cv::Mat& right) {
  left = cv::Mat(150, 220, CV_8UC1, cv::Scalar(40));
  right = left.clone();
  cv::rectangle(left, cv::Rect(70, 40, 90, 70), cv::Scalar(200), cv::FILLED);
  cv::rectangle(right, cv::Rect(70 - int(d), 40, 90, 70), cv::Scalar(200), cv::FILLED);
}

TEST(Polylines, RectangleGivesItsSidesAtOneDisparity) {
  cv::Mat left, right;
  rectangle_pair(8, left, right);
  const SparseStereo matcher(synthetic_options());
  const auto res = matcher.compute(left, right, RectifiedStereo{});
  // The two sides across the epipolar line: long polylines at x = 70 (+) and x = 160 (-), all at d = 8.
  int sides = 0;
  for (const auto& p : res.polylines) {
    if (p.run != PolylineRun::kAcross || p.vertices.size() < 12) continue;
    const double x = p.vertices[p.vertices.size() / 2].x_px;
    const bool at_left_side = std::fabs(x - 69.5) < 1.0, at_right_side = std::fabs(x - 159.5) < 1.0;
    ASSERT_TRUE(at_left_side || at_right_side) << "a long across polyline at x = " << x;
    EXPECT_EQ(p.polarity, at_left_side ? 1 : -1);
    for (const auto& v : p.vertices) {
      ASSERT_TRUE(std::isfinite(v.disparity_px));
      EXPECT_NEAR(v.disparity_px, 8.0, 0.25);
    }
    ++sides;
  }
  EXPECT_EQ(sides, 2);
  // The top and bottom run along the epipolar line and carry no stereo of their own.
  int along = 0;
  for (const auto& p : res.polylines) along += p.run == PolylineRun::kAlong && p.vertices.size() >= 12;
  EXPECT_EQ(along, 2);
}

TEST(Polylines, DepthStepSplitsTheEdge) {
  // Two stacked blocks whose left sides line up in the left view; the upper is far (d = 4), the
  // lower near (d = 12): the edge at x = 70 must become two polylines, one per depth.
  cv::Mat left(160, 220, CV_8UC1, cv::Scalar(40)), right = left.clone();
  cv::rectangle(left, cv::Rect(70, 30, 90, 50), cv::Scalar(200), cv::FILLED);
  cv::rectangle(left, cv::Rect(70, 80, 90, 50), cv::Scalar(130), cv::FILLED);
  cv::rectangle(right, cv::Rect(66, 30, 90, 50), cv::Scalar(200), cv::FILLED);
  cv::rectangle(right, cv::Rect(58, 80, 90, 50), cv::Scalar(130), cv::FILLED);
  const auto res = SparseStereo(synthetic_options()).compute(left, right, RectifiedStereo{});
  bool far_line = false, near_line = false;
  for (const auto& p : res.polylines) {
    if (p.run != PolylineRun::kAcross || p.vertices.size() < 6) continue;
    if (std::fabs(p.vertices.front().x_px - 69.5) > 1.5) continue;
    float lo = 1e9f, hi = -1e9f;
    for (const auto& v : p.vertices) {
      if (!v.measured) continue;
      lo = std::min(lo, v.disparity_px);
      hi = std::max(hi, v.disparity_px);
    }
    EXPECT_LE(hi - lo, 2.0f) << "one polyline holds both depths";
    far_line = far_line || std::fabs(hi - 4.0f) < 0.5f;
    near_line = near_line || std::fabs(lo - 12.0f) < 0.5f;
  }
  EXPECT_TRUE(far_line);
  EXPECT_TRUE(near_line);
}

TEST(Polylines, MatchedPolylinesPairOneToOne) {
  cv::Mat left, right;
  rectangle_pair(10, left, right);
  const auto res = SparseStereo(synthetic_options()).compute(left, right, RectifiedStereo{});
  std::vector<int> claimed(res.right_polylines.size(), 0);
  int matched = 0;
  for (std::size_t i = 0; i < res.polylines.size(); ++i) {
    const int j = res.polylines[i].partner;
    if (j < 0) continue;
    ++matched;
    ++claimed[std::size_t(j)];
    EXPECT_EQ(res.right_polylines[std::size_t(j)].partner, int(i));
  }
  EXPECT_GE(matched, 2);
  for (int c : claimed) EXPECT_LE(c, 1);
}

TEST(Polylines, FillInterpolatesAlongTheChain) {
  Polyline p;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (float d : {nan, 4.0f, nan, nan, 10.0f, nan}) {
    PolylineVertex v;
    v.disparity_px = d;
    v.measured = std::isfinite(d);
    p.vertices.push_back(v);
  }
  fill_disparities(p);
  const float expected[] = {4.0f, 4.0f, 6.0f, 8.0f, 10.0f, 10.0f};
  for (std::size_t k = 0; k < 6; ++k) EXPECT_FLOAT_EQ(p.vertices[k].disparity_px, expected[k]) << k;
  Polyline none;
  none.vertices.resize(3);
  fill_disparities(none);
  EXPECT_FALSE(none.has_disparity()) << "no known point: stays unknown (purple)";
}

TEST(Polylines, SimplifyDropsPointsOnAStraightLine) {
  // A straight run with one corner: only the ends and the corner survive.
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k <= 5; ++k) pts.emplace_back(k * 0.1, 0.0, 5.0);
  for (int k = 1; k <= 5; ++k) pts.emplace_back(0.5, k * 0.1, 5.0);
  const auto s = simplify_polyline(pts, 0.01);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_TRUE(s[1].isApprox(Eigen::Vector3d(0.5, 0.0, 5.0)));
  EXPECT_EQ(simplify_polyline(pts, -1.0).size(), pts.size()) << "a negative tolerance keeps every point";
}

TEST(Polylines, MetresFollowZEqualsFBOverD) {
  Polyline p;
  for (int k = 0; k < 4; ++k) {
    PolylineVertex v;
    v.x_px = 100.0f;
    v.y_px = 50.0f + 10.0f * k;
    v.disparity_px = 20.0f;
    p.vertices.push_back(v);
  }
  RectifiedStereo g;
  g.fx_px = g.fy_px = 800;
  g.cx_px = 100;
  g.cy_px = 50;
  g.baseline_m = 0.5;
  const auto m = polylines_to_metres({p}, g, 0.001);
  ASSERT_EQ(m.size(), 1u);
  ASSERT_EQ(m[0].vertices_m.size(), 2u) << "a straight vertical line keeps its ends";
  EXPECT_NEAR(m[0].vertices_m[0].z(), 800 * 0.5 / 20, 1e-9);
  EXPECT_NEAR(m[0].vertices_m[1].y(), 30.0 * 20.0 / 800, 1e-9);
}

}  // namespace
}  // namespace sleipnir::perception
