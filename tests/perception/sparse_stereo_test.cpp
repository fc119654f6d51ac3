#include "sleipnir/perception/sparse_stereo.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/sparse_refinement.hpp"
#include "sleipnir/perception/stereo_metrics.hpp"
#include "test_data.hpp"

namespace sleipnir::perception {
namespace {

// A textured scene of anti-aliased vertical stripes (random widths and grey levels, a new
// sequence every 12 rows), sampled exactly at x - shift: a subpixel-shifted view.
cv::Mat stripes(int w, int h, double shift_px, unsigned seed, double min_width = 3.0, double max_width = 11.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> width(min_width, max_width), grey(30.0, 220.0);
  cv::Mat img(h, w, CV_8UC1);
  for (int band = 0; band * 12 < h; ++band) {
    std::vector<double> edges{-20.0};
    std::vector<double> level{grey(rng)};
    while (edges.back() < w + 40) {
      edges.push_back(edges.back() + width(rng));
      level.push_back(grey(rng));
    }
    for (int x = 0; x < w; ++x) {
      // Area-sample pixel [x - 0.5, x + 0.5] of the scene moved right by `shift`.
      const double a = x - 0.5 - shift_px, b = x + 0.5 - shift_px;
      double v = 0.0;
      for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
        const double lo = std::max(a, edges[k]), hi = std::min(b, edges[k + 1]);
        if (hi > lo) v += (hi - lo) * level[k + 1];
      }
      for (int y = band * 12; y < std::min(h, band * 12 + 12); ++y) img.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(v);
    }
  }
  return img;
}

// The subpixel goal: disparity error at most 0.1 px RMS on synthetic shifted pairs.
TEST(SparseStereo, SubpixelDisparityOnShiftedPairs) {
  SparseStereoOptions o = SparseStereoOptions::accurate();
  o.matching.max_disparity_px = 24;
  const SparseStereo matcher(o);
  double sq = 0.0;
  int n = 0;
  for (double d : {3.25, 5.5, 7.8, 10.1, 13.65}) {
    const cv::Mat left = stripes(200, 96, 0.0, 7), right = stripes(200, 96, -d, 7);
    const auto res = matcher.compute(left, right, RectifiedStereo{});
    ASSERT_GT(res.matches.size(), 100u) << "d = " << d;
    int gross = 0;
    for (const auto& m : res.matches) {
      if (m.x_px < d + 8) continue;  // its match lies beyond the right view's border
      const double e = m.disparity_px - d;
      if (std::fabs(e) > 1.0) {
        ++gross;
        continue;
      }
      sq += e * e;
      ++n;
    }
    EXPECT_LT(gross, int(res.matches.size()) / 50) << "d = " << d;
  }
  const double rms = std::sqrt(sq / n);
  EXPECT_LT(rms, 0.1);
  RecordProperty("rms_px", std::to_string(rms));
}

// The refinement's batched correlations are window_correlation's values bit for bit, both ways
// along the row, for every window size the options allow and windows on the image's edges.
TEST(SparseStereo, BatchedWindowCorrelationsAreTheSingleOnesExactly) {
  cv::Mat a8 = stripes(160, 40, 0.0, 3), b8 = stripes(160, 40, 2.3, 3);
  cv::Mat a, b;
  a8.convertTo(a, CV_32F);
  b8.convertTo(b, CV_32F);
  a.at<float>(20, 80) = 255.0f;  // and a window that is not stripes
  std::mt19937 rng(11);
  int compared = 0, nonzero = 0;
  for (int n = 0; n < 400; ++n) {
    const int hw = 1 + int(rng() % 15), hh = int(rng() % 16);
    if (2 * hh + 1 > a.rows || 2 * hw + 1 > 60) continue;
    const int y = hh + int(rng() % unsigned(a.rows - 2 * hh));
    const int ax = hw + int(rng() % unsigned(a.cols - 2 * hw));
    const int step = n % 2 == 0 ? 1 : -1;
    // Windows of b from bx_first, all inside the image.
    const int room = step > 0 ? a.cols - 1 - hw - (hw + 0) : a.cols - 1 - hw - hw;
    const int count = 1 + int(rng() % unsigned(std::min(room, kMaxWindowsAlongRow)));
    const int bx_first = step > 0 ? hw + int(rng() % unsigned(a.cols - 2 * hw - count + 1))
                                  : hw + count - 1 + int(rng() % unsigned(a.cols - 2 * hw - count + 1));
    std::vector<float> batch(std::size_t(count) + 1, -7.0f);
    window_correlations(a, ax, b, bx_first, step, count, y, hw, hh, batch.data());
    for (int k = 0; k < count; ++k) {
      const float single = window_correlation(a, ax, y, b, bx_first + step * k, y, hw, hh);
      ASSERT_EQ(std::bit_cast<std::uint32_t>(batch[std::size_t(k)]), std::bit_cast<std::uint32_t>(single))
          << "hw " << hw << " hh " << hh << " window " << k << ": " << batch[std::size_t(k)] << " vs " << single;
      ++compared;
      nonzero += single != 0.0f;
    }
    EXPECT_EQ(batch[std::size_t(count)], -7.0f) << "wrote past count";
  }
  EXPECT_GT(compared, 5000);
  EXPECT_GT(nonzero, compared / 2);
}

// The whole-range curve (the uniqueness test's) is window_correlation() for every shift, both ways,
// to float's rounding of the cross terms.
TEST(SparseStereo, CorrelationCurveIsTheWindowCorrelationAtEveryShift) {
  cv::Mat a8 = stripes(300, 40, 0.0, 4), b8 = stripes(300, 40, 4.6, 4);
  cv::Mat a, b;
  a8.convertTo(a, CV_32F);
  b8.convertTo(b, CV_32F);
  b(cv::Rect(100, 0, 30, 40)).setTo(90.0f);  // flat windows of b: 0
  std::mt19937 rng(5);
  int compared = 0, zero = 0;
  for (int n = 0; n < 200; ++n) {
    const int hw = 1 + int(rng() % 8), hh = int(rng() % 8);
    const int y = hh + int(rng() % unsigned(a.rows - 2 * hh));
    const int ax = hw + int(rng() % unsigned(a.cols - 2 * hw));
    const int step = n % 2 == 0 ? -1 : 1;
    const int room = step < 0 ? ax - hw : a.cols - 1 - hw - ax;  // the largest shift inside b
    if (room < 1) continue;
    const int d_first = int(rng() % unsigned(room)), d_last = d_first + int(rng() % unsigned(room - d_first + 1));
    std::vector<float> curve(std::size_t(d_last - d_first + 2), -7.0f);
    correlation_curve(a, ax, b, y, hw, hh, d_first, d_last, step, curve.data());
    for (int d = d_first; d <= d_last; ++d) {
      const float single = window_correlation(a, ax, y, b, ax + step * d, y, hw, hh);
      ASSERT_NEAR(curve[std::size_t(d - d_first)], single, 5e-5f) << "hw " << hw << " hh " << hh << " d " << d;
      ++compared;
      zero += single == 0.0f;
    }
    EXPECT_EQ(curve.back(), -7.0f) << "wrote past d_last";
  }
  EXPECT_GT(compared, 5000);
  EXPECT_GT(zero, 0) << "the flat windows were compared";
}

TEST(SparseStereo, CompetingPeakIsTheHighestValueBeyondThePeaksFlanks) {
  const float two[] = {0.1f, 0.5f, 0.9f, 0.5f, 0.2f, 0.6f, 0.3f};
  EXPECT_FLOAT_EQ(competing_peak(two, 7, 2), 0.6f);
  EXPECT_FLOAT_EQ(competing_peak(two, 7, 1), 0.6f) << "climbs from a shoulder to its peak";
  EXPECT_FLOAT_EQ(competing_peak(two, 7, 5), 0.9f);
  const float end[] = {0.8f, 0.3f, 0.95f, 0.4f};
  EXPECT_FLOAT_EQ(competing_peak(end, 4, 2), 0.8f) << "a curve rising to the end of the range";
  const float one[] = {0.1f, 0.3f, 0.9f, 0.9f, 0.2f};
  EXPECT_FLOAT_EQ(competing_peak(one, 5, 2), -1.0f) << "a plateau is one peak";
  const float shelf[] = {0.9f, 0.5f, 0.5f, 0.1f, 0.4f};
  EXPECT_FLOAT_EQ(competing_peak(shelf, 5, 0), 0.4f) << "a flat stretch on the flank is no peak";
  const float rising[] = {0.1f, 0.2f, 0.4f, 0.8f};
  EXPECT_FLOAT_EQ(competing_peak(rising, 4, 3), -1.0f);
  EXPECT_FLOAT_EQ(competing_peak(rising, 1, 0), -1.0f);
}

// A texture that repeats along the row every 8 px matches equally well 8 px off: the uniqueness
// margin drops those matches and keeps the ones on random texture beside it.
TEST(SparseStereo, UniquenessDropsMatchesOnARepeatingTexture) {
  const int w = 320, h = 120, period = 8, d = 6;
  cv::Mat scene(h, w + d, CV_8UC1);
  cv::RNG rng(21);
  rng.fill(scene, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(scene, scene, cv::Size(0, 0), 1.5);
  for (int y = 0; y < h; ++y) {  // the right half: a period-8 pattern
    for (int x = (w + d) / 2; x < w + d; ++x) scene.at<std::uint8_t>(y, x) = x % period < 3 ? 200 : 60;
  }
  cv::GaussianBlur(scene, scene, cv::Size(3, 3), 0.8);
  // The right view sees the scene from column d: a point at x in the left view is at x - d in the right.
  const cv::Mat left = scene(cv::Rect(0, 0, w, h)).clone(), right = scene(cv::Rect(d, 0, w, h)).clone();
  SparseStereoOptions o = SparseStereoOptions::accurate();
  o.matching.max_disparity_px = 40;
  const auto count = [&](double margin, SparseStereoStats& st) {
    o.refinement.uniqueness_margin = margin;
    const auto res = SparseStereo(o).compute(left, right, RectifiedStereo{}, &st);
    struct { int random = 0, random_right = 0, periodic = 0; } n;
    for (const auto& m : res.matches) {
      if (m.x_px < 40 || m.x_px > w - 20 || std::fabs(m.x_px - w / 2) < 20) continue;  // away from the borders
      if (m.x_px < w / 2) {
        ++n.random;
        n.random_right += std::fabs(m.disparity_px - d) < 1.0;
      } else {
        ++n.periodic;
      }
    }
    return n;
  };
  SparseStereoStats off_stats, on_stats;
  const auto off = count(0.0, off_stats), on = count(0.05, on_stats);
  ASSERT_GT(off.periodic, 50) << "without the margin the repeating texture is matched";
  EXPECT_LT(on.periodic, off.periodic / 10) << off.periodic << " -> " << on.periodic;
  EXPECT_GT(on_stats.ambiguous, 0);
  EXPECT_EQ(off_stats.ambiguous, 0);
  ASSERT_GT(off.random, 100);
  EXPECT_GT(on.random, off.random * 9 / 10) << "random texture is unique";
  EXPECT_GT(on.random_right, on.random * 95 / 100);
}

TEST(SparseStereo, PaperConfigurationFindsTheShiftOnAStripedPair) {
  SparseStereoOptions o = SparseStereoOptions::paper();
  o.matching.max_disparity_px = 40;
  const SparseStereo matcher(o);
  // Edges far apart, as the half-plane model of a 21 px field assumes.
  const cv::Mat left = stripes(320, 160, 0.0, 3, 24.0, 60.0), right = stripes(320, 160, -17.3, 3, 24.0, 60.0);
  const auto res = matcher.compute(left, right, RectifiedStereo{});
  ASSERT_GT(res.matches.size(), 20u);
  int close = 0;
  for (const auto& m : res.matches) close += std::fabs(m.disparity_px - 17.3) < 1.0;
  EXPECT_GT(close, int(res.matches.size()) / 2) << "most edge-based disparities within 1 px";
}

TEST(SparseStereo, ThreadsGiveTheSameResult) {
  SparseStereoOptions o = SparseStereoOptions::accurate();
  o.matching.max_disparity_px = 24;
  const cv::Mat left = stripes(240, 120, 0.0, 5), right = stripes(240, 120, -9.4, 5);
  const auto one = SparseStereo(o).compute(left, right, RectifiedStereo{});
  o.threads = 3;
  const auto three = SparseStereo(o).compute(left, right, RectifiedStereo{});
  ASSERT_EQ(one.matches.size(), three.matches.size());
  for (std::size_t k = 0; k < one.matches.size(); ++k) {
    EXPECT_EQ(one.matches[k].field, three.matches[k].field);
    EXPECT_FLOAT_EQ(one.matches[k].disparity_px, three.matches[k].disparity_px);
  }
}

TEST(SparseStereo, CoarseToFineSearchesOnlyNearTheCoarseDisparities) {
  SparseStereoOptions o = SparseStereoOptions::accurate();
  o.matching.max_disparity_px = 40;
  const cv::Mat left = stripes(320, 160, 0.0, 11), right = stripes(320, 160, -14.4, 11);
  const auto plain = SparseStereo(o).compute(left, right, RectifiedStereo{});
  o.coarse_to_fine = true;
  const auto c2f = SparseStereo(o).compute(left, right, RectifiedStereo{});
  ASSERT_GT(c2f.matches.size(), 200u);
  int good = 0;
  for (const auto& m : c2f.matches) good += m.x_px > 30 && std::fabs(m.disparity_px - 14.4) < 0.5;
  EXPECT_GT(good, int(c2f.matches.size()) * 9 / 10);
  // The prefilter restricts every window search to the coarse range about 14.4 px (plus its
  // margin and the coarse grid's step), never the whole 0-40 px.
  for (std::size_t i = 0; i < c2f.isolated.left.size(); ++i) {
    const FieldMatch& m = c2f.isolated.left[i];
    if (!m.matched) continue;
    EXPECT_LE(m.shift * c2f.left_features.grid.spacing_x_px, 32) << i;
  }
  EXPECT_LE(c2f.matches.size(), plain.matches.size() + plain.matches.size() / 10);
}

TEST(SparseStereo, RasterisedDisparityHoldsThePointsAndNaNElsewhere) {
  SparseStereoOptions o = SparseStereoOptions::accurate();
  o.matching.max_disparity_px = 24;
  const SparseStereo matcher(o);
  const cv::Mat left = stripes(200, 96, 0.0, 9), right = stripes(200, 96, -6.0, 9);
  RectifiedStereo g;
  g.fx_px = 500;
  g.fy_px = 500;
  g.cx_px = 100;
  g.cy_px = 48;
  g.baseline_m = 0.3;
  const auto res = matcher.compute(left, right, g);
  const DisparityImage di = matcher.rasterize(res, left.cols, left.rows, 12.5);
  EXPECT_EQ(di.disparity.type(), CV_32FC1);
  EXPECT_DOUBLE_EQ(di.t_s, 12.5);
  int known = 0;
  for (int y = 0; y < di.disparity.rows; ++y)
    for (int x = 0; x < di.disparity.cols; ++x) known += std::isfinite(di.disparity.at<float>(y, x));
  EXPECT_GT(known, 50);
  EXPECT_LT(known, left.rows * left.cols / 4) << "sparse: most pixels stay NaN";
  // 3-D: Z = f B / d for every match.
  for (const auto& m : res.matches) EXPECT_NEAR(m.point_m.z(), 500 * 0.3 / m.disparity_px, 1e-6);
}

TEST(SparseStereo, RefusesMismatchedSizesAndBadOptions) {
  const SparseStereoOptions defaults = SparseStereoOptions::paper();
  const SparseStereo matcher(defaults);
  EXPECT_THROW(matcher.compute(cv::Mat(100, 100, CV_8UC1), cv::Mat(100, 90, CV_8UC1), RectifiedStereo{}), core::InputError);
  SparseStereoOptions bad;
  bad.features.diameter_px = 3;
  try {
    SparseStereo s(bad);
    FAIL() << "expected an error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("diameter_px"), std::string::npos) << e.what();
  }
}

struct SharedPair {
  const char* name;
  double scale;
  int max_disparity;
  bool mask;
  double bad1_floor;  // just above what the accurate preset achieves (the goal, SGBM's rate on the same
                      // pixels, is not met: BENCHMARKS.md)
  int min_points;     // teddy and KITTI: issue 13's goals
};

class SharedPairs : public ::testing::TestWithParam<SharedPair> {};

// Accuracy floors on the published ground truth: bad > 1 px over the matched points (nonocc
// mask where there is one). SGBM's pixel rates (stereo/REFERENCE.md): tsukuba 3.3 %, venus 0.8 %,
// teddy 6.8 %, KITTI 20.8 %.
TEST_P(SharedPairs, AccurateMatchesMeetTheirFloors) {
  const SharedPair c = GetParam();
  const std::string dir = std::string("stereo/") + c.name + "/";
  SLEIPNIR_REQUIRE_SHARED_DATA(left_path, dir + "left.png");
  const auto right_path = testing::shared_data(dir + "right.png");
  const auto gt_path = testing::shared_data(dir + "disp_gt.png");
  const cv::Mat left = cv::imread(left_path.string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(right_path.string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat gt = load_ground_truth(gt_path.string(), c.scale);
  const cv::Mat mask = c.mask ? load_mask(testing::shared_data(dir + "nonocc.png").string(), left.size()) : cv::Mat();
  SparseStereoOptions o = SparseStereoOptions::accurate();
  o.matching.max_disparity_px = c.max_disparity;
  o.build_polylines = false;
  const auto res = SparseStereo(o).compute(left, right, RectifiedStereo{});
  std::vector<cv::Point3f> pts;
  for (const auto& m : res.matches) pts.emplace_back(m.x_px, m.y_px, m.disparity_px);
  const DisparityErrors e = evaluate_points(pts, gt, mask);
  EXPECT_GE(int(res.matches.size()), c.min_points);
  EXPECT_LE(e.bad1, c.bad1_floor) << c.name << ": bad>1 " << e.bad1 << " over " << e.scored << " points";
  EXPECT_LE(e.median_abs_err_px, 0.5);
}

INSTANTIATE_TEST_SUITE_P(Middlebury_KITTI, SharedPairs,
                         ::testing::Values(SharedPair{"tsukuba", 16, 16, true, 0.016, 2100},
                                           SharedPair{"venus", 8, 20, true, 0.006, 2600},
                                           SharedPair{"teddy", 4, 60, true, 0.042, 1500},
                                           SharedPair{"kitti2015_000000", 256, 128, false, 0.11, 3000}),
                         [](const auto& p) { return std::string(p.param.name).substr(0, 7); });

}  // namespace
}  // namespace sleipnir::perception

namespace sleipnir::perception {
namespace {

TEST(SparseStereoConfig, ShippedFileIsTheAccuratePreset) {
  const auto cfg = core::ConfigFile::load((testing::project_root() / "config" / "stereo.yaml").string());
  const auto o = cfg.section<SparseStereoOptions>("perception.sparse_stereo");
  auto shipped = SparseStereoOptions::params().to_json(o);
  auto preset = SparseStereoOptions::params().to_json(SparseStereoOptions::accurate());
  shipped["matching"].erase("max_disparity_px");  // the command sets it from --max-disparity
  preset["matching"].erase("max_disparity_px");
  EXPECT_EQ(shipped, preset) << shipped.dump(1);
}

TEST(SparseStereoConfig, StackFileHoldsThePaperDefaults) {
  const auto cfg = core::ConfigFile::load((testing::project_root() / "config" / "sleipnir.yaml").string());
  const auto o = cfg.section<SparseStereoOptions>("perception.sparse_stereo");
  EXPECT_EQ(SparseStereoOptions::params().to_json(o), SparseStereoOptions::params().to_json(SparseStereoOptions::paper()));
}

TEST(SparseStereoConfig, BadValueNamesFileLineAndKey) {
  try {
    core::ConfigFile::parse("perception:\n  sparse_stereo:\n    features:\n      diameter_px: 2\n", "stereo.yaml")
        .section<SparseStereoOptions>("perception.sparse_stereo");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("stereo.yaml:4: 'perception.sparse_stereo.features.diameter_px' = 2", 0), 0u)
        << e.what();
  }
}

}  // namespace
}  // namespace sleipnir::perception
