#include "sleipnir/perception/stereo_matcher.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/stereo_metrics.hpp"
#include "test_data.hpp"

namespace sleipnir::perception {
namespace {

// A shared pair with stereo/REFERENCE.md's disparity range and ground-truth scale.
struct SharedPair {
  std::string name;
  double gt_scale;
  int num_disparities;
};
const SharedPair kTsukuba{"tsukuba", 16.0, 16}, kVenus{"venus", 8.0, 32}, kTeddy{"teddy", 4.0, 64},
    kKitti{"kitti2015_000000", 256.0, 128};

struct Loaded {
  cv::Mat left, right, gt, mask;
};

Loaded load_pair(const std::filesystem::path& dir, const SharedPair& p) {
  Loaded l;
  l.left = cv::imread((dir / "left.png").string(), cv::IMREAD_GRAYSCALE);
  l.right = cv::imread((dir / "right.png").string(), cv::IMREAD_GRAYSCALE);
  l.gt = load_ground_truth((dir / "disp_gt.png").string(), p.gt_scale);
  if (std::filesystem::exists(dir / "nonocc.png")) l.mask = load_mask((dir / "nonocc.png").string(), l.left.size());
  return l;
}

StereoOptions options_for(const SharedPair& p) {
  StereoOptions o;
  o.dense.num_disparities = p.num_disparities;
  o.opencv.num_disparities = p.num_disparities;
  o.sparse = SparseStereoOptions::accurate();
  o.sparse.matching.max_disparity_px = p.num_disparities;
  return o;
}

// One matcher on one pair, scored over pixels (dense) or its points (sparse).
DisparityErrors score(StereoMethod method, const Loaded& l, const StereoOptions& o, StereoOutput& out) {
  cv::setNumThreads(1);
  StereoMatcher::create(method, o)->compute(l.left, l.right, RectifiedStereo{}, out);
  if (method != StereoMethod::kSparse) return evaluate_dense(out.disparity.disparity, l.gt, l.mask);
  std::vector<cv::Point3f> pts;
  for (const auto& m : out.sparse.matches) pts.emplace_back(m.x_px, m.y_px, m.disparity_px);
  return evaluate_points(pts, l.gt, l.mask);
}

TEST(StereoMatcher, CreatedByWord) {
  for (const auto& [word, method] : stereo_method_words()) {
    const auto m = StereoMatcher::create(word);
    ASSERT_TRUE(m);
    EXPECT_EQ(m->method(), method);
    EXPECT_EQ(std::string(to_string(method)), word);
  }
  try {
    StereoMatcher::create("census", {}, "--method");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--method"), std::string::npos) << e.what();
  }
  StereoOptions bad;
  bad.opencv.bm_block_px = 8;
  EXPECT_THROW(StereoMatcher::create(StereoMethod::kBm, bad), core::InputError);
  bad = {};
  bad.dense.window_px = 4;
  EXPECT_THROW(StereoMatcher::create(StereoMethod::kDense, bad), core::InputError);
}

// Bad input is refused by every matcher alike, naming the image or the range.
TEST(StereoMatcher, EveryMatcherRefusesBadPairsNamingTheCulprit) {
  const cv::Mat a(60, 100, CV_8UC1, cv::Scalar(100)), b(60, 101, CV_8UC1, cv::Scalar(100));
  const auto position = [](StereoMatcher& m, const cv::Mat& l, const cv::Mat& r) {
    StereoOutput out;
    try {
      m.compute(l, r, RectifiedStereo{}, out);
    } catch (const core::InputError& e) {
      return e.position();
    }
    return std::string("accepted");
  };
  for (const auto& [word, method] : stereo_method_words()) {
    SCOPED_TRACE(word);
    StereoOptions o;
    o.dense.num_disparities = 32;
    o.opencv.num_disparities = 32;
    o.sparse.matching.max_disparity_px = 32;
    const auto m = StereoMatcher::create(method, o);
    EXPECT_EQ(position(*m, a, b), "right");
    EXPECT_EQ(position(*m, cv::Mat(), a), "left");
    EXPECT_EQ(position(*m, a, cv::Mat()), "right");
    EXPECT_EQ(position(*m, cv::Mat(60, 100, CV_32FC1, cv::Scalar(1)), cv::Mat(60, 100, CV_32FC1, cv::Scalar(1))), "left");
    EXPECT_EQ(position(*m, a, cv::Mat(60, 100, CV_8UC3, cv::Scalar(1, 2, 3))), "right");
    const cv::Mat narrow(60, 30, CV_8UC1, cv::Scalar(10));
    EXPECT_EQ(position(*m, narrow, narrow), "max_disparity");
  }
}

// Floors at the goals: dense (ZNCC, the shipped settings) no worse than before issue 13's rewrite,
// measured with the old matcher on these pairs (bad>1 tsukuba 6.60 %, venus 3.50 %, teddy 10.13 %,
// KITTI 27.55 %; density 69.5, 64.6, 65.9, 48.4 %), except teddy's bad>1, 10.40 % now at 1.7 points
// more density (its floor 10.5 %); OpenCV's peers as stereo/REFERENCE.md gives them.
struct Floor {
  const SharedPair* pair;
  StereoMethod method;
  double min_density, max_bad1;
};

TEST(StereoMatcher, DenseMatchersAgainstGroundTruthOnTheSharedPairs) {
  const Floor floors[] = {
      {&kTsukuba, StereoMethod::kDense, 0.69, 0.0661}, {&kVenus, StereoMethod::kDense, 0.645, 0.0351},
      {&kTeddy, StereoMethod::kDense, 0.655, 0.105},   {&kKitti, StereoMethod::kDense, 0.48, 0.2756},
      {&kTsukuba, StereoMethod::kBm, 0.91, 0.047},     {&kTeddy, StereoMethod::kBm, 0.75, 0.076},
      {&kTsukuba, StereoMethod::kSgbm, 0.98, 0.034},   {&kTeddy, StereoMethod::kSgbm, 0.88, 0.078},
  };
  for (const Floor& f : floors) {
    SCOPED_TRACE(f.pair->name + " " + to_string(f.method));
    SLEIPNIR_REQUIRE_SHARED_DATA(dir, "stereo/" + f.pair->name);
    const Loaded l = load_pair(dir, *f.pair);
    StereoOutput out;
    const auto e = score(f.method, l, options_for(*f.pair), out);
    EXPECT_GT(e.density, f.min_density);
    EXPECT_LT(e.bad1, f.max_bad1);
  }
}

// The sparse matcher (accurate preset) over its own points, and its point counts (issue 13's goals:
// at least 1500 points on teddy, 3000 on KITTI).
TEST(StereoMatcher, SparseAgainstGroundTruthOverItsPoints) {
  const struct {
    const SharedPair* pair;
    int min_points;
    double max_bad1;
  } floors[] = {{&kTsukuba, 2000, 0.03}, {&kTeddy, 1500, 0.05}, {&kKitti, 3000, 0.13}};
  for (const auto& f : floors) {
    SCOPED_TRACE(f.pair->name);
    SLEIPNIR_REQUIRE_SHARED_DATA(dir, "stereo/" + f.pair->name);
    const Loaded l = load_pair(dir, *f.pair);
    StereoOutput out;
    const auto e = score(StereoMethod::kSparse, l, options_for(*f.pair), out);
    EXPECT_GE(out.matched, f.min_points);
    EXPECT_EQ(out.matched, int(out.sparse.matches.size()));
    EXPECT_LT(e.bad1, f.max_bad1);
    // Its rasterised disparity holds the points.
    EXPECT_EQ(out.disparity.disparity.size(), l.left.size());
  }
}

// Like with like: the same-pixel comparison takes exactly the points' pixels where the peer has a disparity.
TEST(StereoMatcher, SamePixelScoringUsesTheSamePixels) {
  cv::Mat gt(10, 10, CV_32F, cv::Scalar(5.0f)), peer(10, 10, CV_32F, cv::Scalar(5.0f));
  peer.at<float>(2, 3) = std::numeric_limits<float>::quiet_NaN();  // the peer has no disparity at (3, 2)
  peer.at<float>(4, 4) = 9.0f;                                     // and a wrong one at (4, 4)
  const std::vector<cv::Point3f> pts{{3.2f, 2.1f, 5.0f}, {4.0f, 4.0f, 5.5f}, {7.0f, 7.0f, 8.0f}};
  const auto same = evaluate_same_pixels(pts, peer, gt, {});
  EXPECT_EQ(same.points.scored, 2);
  EXPECT_EQ(same.peer.scored, 2);
  EXPECT_DOUBLE_EQ(same.points.bad1, 0.5);  // (7, 7) off by 3
  EXPECT_DOUBLE_EQ(same.peer.bad1, 0.5);    // (4, 4) off by 4
}

// The dense matcher's output does not depend on the number of threads (bands of rows on OpenCV's pool).
TEST(StereoMatcher, DenseGivesTheSameDisparitiesForOneAndTwoThreads) {
  cv::Mat left(203, 257, CV_8UC1);
  cv::RNG rng(11);
  rng.fill(left, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(left, left, cv::Size(0, 0), 1.2);
  cv::Mat right;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -7.3, 0, 1, 0);
  cv::warpAffine(left, right, shift, left.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  for (const CorrelationCost cost : {CorrelationCost::kZncc, CorrelationCost::kSad}) {
    StereoOptions o;
    o.dense.cost = cost;
    o.dense.num_disparities = 24;
    const auto m = StereoMatcher::create(StereoMethod::kDense, o);
    StereoOutput one, two;
    const int before = cv::getNumThreads();
    cv::setNumThreads(1);
    m->compute(left, right, RectifiedStereo{}, one);
    cv::setNumThreads(2);
    m->compute(left, right, RectifiedStereo{}, two);
    cv::setNumThreads(before);
    ASSERT_GT(one.matched, int(left.total() / 2));
    EXPECT_EQ(one.matched, two.matched);
    // Bit for bit, NaN where NaN (memcmp of the rows).
    for (int y = 0; y < left.rows; ++y) {
      ASSERT_EQ(std::memcmp(one.disparity.disparity.ptr(y), two.disparity.disparity.ptr(y), std::size_t(left.cols) * 4), 0)
          << "row " << y;
      ASSERT_EQ(std::memcmp(one.disparity.confidence.ptr(y), two.disparity.confidence.ptr(y), std::size_t(left.cols) * 4), 0)
          << "row " << y;
    }
  }
}

}  // namespace
}  // namespace sleipnir::perception
