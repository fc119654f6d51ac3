#include "sleipnir/perception/dense_detail.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/stereo_matcher.hpp"

namespace sleipnir::perception {
namespace {

RectifiedStereo rig(int w, int h) {
  RectifiedStereo g;
  g.width_px = w;
  g.height_px = h;
  g.fx_px = g.fy_px = 600.0;
  g.cx_px = w / 2.0;
  g.cy_px = h / 2.0;
  g.baseline_m = 0.3;
  return g;
}

cv::Mat random_texture(int w, int h, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat small(h / 2, w / 2, CV_8U);
  rng.fill(small, cv::RNG::UNIFORM, 0, 256);
  cv::Mat img;
  cv::resize(small, img, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
  return img;
}

// A slanted plane of texture `back` (disparity a + b x in the left view) behind a square of
// texture `front` at `near_px`: the left view and the right one, where x_right = x_left - d.
void plane_and_square(const cv::Mat& back, const cv::Mat& front, float a, float b, const cv::Rect& square,
                      int near_px, cv::Mat& left, cv::Mat& right) {
  left = back.clone();
  front(square).copyTo(left(square));
  cv::Mat map_x(back.size(), CV_32F), map_y(back.size(), CV_32F);
  for (int y = 0; y < back.rows; ++y)
    for (int x = 0; x < back.cols; ++x) {
      map_x.at<float>(y, x) = (float(x) + a) / (1.0f - b);  // x_left of the plane seen at x_right
      map_y.at<float>(y, x) = float(y);
    }
  cv::remap(back, right, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  front(square).copyTo(right(square - cv::Point(near_px, 0)));
}

bool same(float a, float b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

TEST(DenseDetail, CoarseOptionsAndGeometryAreThePairsBinned) {
  DenseStereoOptions full;
  full.num_disparities = 128;
  full.window_px = 17;
  const DenseStereoOptions c = coarse_options(full, 2);
  EXPECT_EQ(c.min_disparity_px, 0);
  EXPECT_EQ(c.num_disparities, 64);
  EXPECT_EQ(c.window_px, 9);  // the same angle of view, odd
  full.min_disparity_px = 3;
  full.num_disparities = 61;  // 3 to 63
  full.window_px = 9;
  const DenseStereoOptions c2 = coarse_options(full, 2);
  EXPECT_EQ(c2.min_disparity_px, 1);
  EXPECT_EQ(c2.min_disparity_px + c2.num_disparities - 1, 31);  // 63 / 2, whole pixels
  EXPECT_EQ(c2.window_px, 5);

  // A point's pixel in the binned geometry is its block's: (u + 0.5) / 2 - 0.5, and its depth
  // from the binned disparity is the full one's.
  const RectifiedStereo g = rig(641, 480), b = binned_geometry(g, 2);
  EXPECT_EQ(b.width_px, 320);  // the last odd column dropped
  EXPECT_EQ(b.height_px, 240);
  const Eigen::Vector3d p(0.7, -0.3, 9.0);
  const double u = g.cx_px + g.fx_px * p.x() / p.z(), ub = b.cx_px + b.fx_px * p.x() / p.z();
  EXPECT_NEAR(ub, (u + 0.5) / 2.0 - 0.5, 1e-9);
  EXPECT_NEAR(b.depth_m(g.disparity_px(9.0) / 2.0), 9.0, 1e-9);
}

// A slanted plane (disparity 9 to 15 px across the image) behind a near square (60 px). The fovea
// searches 7 to 22 px: where it matched, the output is the full resolution's disparity binned (within
// 0.1 px of the full-resolution matcher's on the same pixels), closer to the truth than the coarse pass
// alone; around the near square, within a fine window's reach, the coarse pass's value stays.
TEST(DenseDetail, TheFoveaTakesTheFullResolutionsDisparitiesButNeverOverANearObject) {
  const int w = 480, h = 320;
  cv::Mat truth(h, w, CV_32F);
  const cv::Rect square(250, 120, 60, 60);
  const float a = 9.0f, b = 6.0f / float(w);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) truth.at<float>(y, x) = square.contains({x, y}) ? 60.0f : a + b * float(x);
  cv::Mat left, right;
  plane_and_square(random_texture(w, h, 11), random_texture(w, h, 12), a, b, square, 60, left, right);
  // The plane hidden behind the square in the right view (and a window around): left out of the error figures.
  const cv::Rect hidden(square.x - 60 - 16, square.y - 16, square.width + 60 + 32, square.height + 32);
  DenseStereoOptions full;
  full.num_disparities = 80;
  full.window_px = 9;
  DenseDetailOptions detail;
  detail.enabled = true;
  detail.margin_px = 1.0;
  const DenseDetailStereo dd(full, detail);
  const RectifiedStereo g = rig(w, h);
  const cv::Rect fovea(60, 40, 360, 240);
  const double near_m = g.depth_m(21.0), far_m = g.depth_m(8.0);  // searched: 7 to 22 px

  DisparityImage coarse, out, fine;
  const DenseDetailStats none = dd.compute(left, right, g, {}, near_m, far_m, coarse);
  EXPECT_TRUE(none.fine_px.empty());
  EXPECT_EQ(none.replaced, 0);
  const DenseDetailStats s = dd.compute(left, right, g, fovea, near_m, far_m, out);
  EXPECT_EQ(s.fine_px, fovea);
  EXPECT_EQ(s.fine_min_disparity_px, 7);
  EXPECT_EQ(s.fine_max_disparity_px, 22);
  ASSERT_EQ(out.disparity.size(), cv::Size(w / 2, h / 2));
  EXPECT_EQ(out.geometry, binned_geometry(g, 2));
  DenseStereoMatcher(full).compute(left, right, g, fine);

  // The ring of full pixels around the square where a fine window reaches into it.
  const int reach = full.window_px / 2;
  const cv::Rect ring(square.x - reach, square.y - reach, square.width + 2 * reach, square.height + 2 * reach);
  int replaced = 0, compared = 0, agree = 0, in_ring = 0, both = 0;
  double err_detail = 0.0, err_coarse = 0.0;
  for (int v = 0; v < out.disparity.rows; ++v) {
    for (int u = 0; u < out.disparity.cols; ++u) {
      const float d = out.disparity.at<float>(v, u), dc = coarse.disparity.at<float>(v, u);
      const cv::Rect block(2 * u, 2 * v, 2, 2);
      if ((block & fovea) != block) {
        EXPECT_TRUE(same(d, dc)) << "outside the fovea the coarse pass alone, at " << u << "," << v;
        continue;
      }
      if (same(d, dc)) continue;
      ++replaced;
      // The full-resolution matcher's on the block (the mean of its matches).
      float sum = 0.0f, t = 0.0f;
      int n = 0;
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          const float f = fine.disparity.at<float>(2 * v + j, 2 * u + i);
          if (std::isfinite(f)) sum += f, ++n;
          t += truth.at<float>(2 * v + j, 2 * u + i) / 4.0f;
        }
      if ((block & ring) == block) {  // a fine value on or beside the square only where it is the plane's
        ++in_ring;
        EXPECT_TRUE((block & square).empty()) << "the square took a far value, at " << u << "," << v;
        EXPECT_NEAR(2.0f * d, t, 1.0f) << "a mismatch beside the near square, at " << u << "," << v;
      }
      if (n > 0) {
        ++compared;
        agree += std::abs(2.0f * d - sum / float(n)) <= 0.1f;
      }
      if (std::isfinite(dc) && (block & hidden).empty()) {
        ++both;
        err_detail += std::abs(2.0f * d - t);
        err_coarse += std::abs(2.0f * dc - t);
      }
    }
  }
  EXPECT_EQ(replaced, s.replaced);
  EXPECT_GT(replaced, 15000);  // of about 21000 blocks in the fovea
  EXPECT_GT(agree, compared * 95 / 100) << "the full resolution's disparities, binned";
  EXPECT_LT(in_ring, 20) << "around the near square the coarse values stay";
  ASSERT_GT(both, 10000);
  EXPECT_LT(err_detail, 0.7 * err_coarse) << "finer than the coarse pass's on the same pixels";
  // The near square itself: the coarse pass's 30 px (60 at full resolution).
  const cv::Point centre(square.x / 2 + square.width / 4, square.y / 2 + square.height / 4);
  EXPECT_NEAR(out.disparity.at<float>(centre), 30.0f, 0.5f);
}

TEST(DenseDetail, ThroughTheMatcherInterface) {
  StereoOptions o;
  o.dense.num_disparities = 48;
  o.dense_detail.enabled = true;
  const auto m = StereoMatcher::create(StereoMethod::kDense, o);
  const RectifiedStereo g = rig(320, 240);
  EXPECT_EQ(m->output_geometry(g), binned_geometry(g, 2));
  ASSERT_NE(m->fovea_band(), nullptr);
  CameraMount mount;
  mount.height_m = 1.5;
  mount.pitch_rad = 0.15;
  const StereoContext c = stereo_context(*m, g, false, mount, 0.0);
  ASSERT_FALSE(c.fovea_px.empty());
  EXPECT_GT(c.fovea_min_depth_m, 0.9 * o.dense_detail.band.min_range_m);
  EXPECT_LT(c.fovea_max_depth_m, 1.1 * (o.dense_detail.band.min_range_m + o.dense_detail.band.depth_m));
  // Transposed (the mirror box's pair): the same fovea, transposed.
  const StereoContext t = stereo_context(*m, transposed(g), true, mount, 0.0);
  EXPECT_EQ(t.fovea_px, cv::Rect(c.fovea_px.y, c.fovea_px.x, c.fovea_px.height, c.fovea_px.width));
  // At speed the fovea starts at the stopping distance, farther out: higher in the image.
  const StereoContext fast = stereo_context(*m, g, false, mount, 12.0);
  EXPECT_GT(fast.fovea_min_depth_m, c.fovea_min_depth_m);
  EXPECT_LT(fast.fovea_px.br().y, c.fovea_px.br().y);

  cv::Mat left, right;
  plane_and_square(random_texture(320, 240, 3), random_texture(320, 240, 4), 8.0f, 0.0f, cv::Rect(0, 0, 1, 1), 0,
                   left, right);
  StereoOutput out;
  m->compute(left, right, g, out, c);
  EXPECT_EQ(out.disparity.disparity.size(), cv::Size(160, 120));
  EXPECT_EQ(out.disparity.geometry, m->output_geometry(g));
  EXPECT_GT(out.matched, 160 * 120 / 2);
  // Without detail: the pair's own geometry and no fovea.
  o.dense_detail.enabled = false;
  const auto plain = StereoMatcher::create(StereoMethod::kDense, o);
  EXPECT_EQ(plain->output_geometry(g), g);
  EXPECT_EQ(plain->fovea_band(), nullptr);
  EXPECT_TRUE(stereo_context(*plain, g, false, mount, 0.0).fovea_px.empty());
}

TEST(DenseDetail, RefusesBadOptions) {
  DenseDetailOptions o;
  o.coarse_factor = 1;
  EXPECT_THROW(DenseDetailStereo({}, o), core::InputError);
  o.coarse_factor = 2;
  o.band.min_range_m = -1.0;
  try {
    DenseDetailStereo({}, o);
    FAIL() << "a negative range";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("min_range_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sleipnir::perception
