#include "sleipnir/perception/sparse_detail.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/dense_detail.hpp"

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

int count_in(const SparseStereoResult& r, const cv::Rect& f, bool in) {
  int n = 0;
  for (const auto& m : r.matches) n += f.contains(cv::Point(int(m.x_px), int(m.y_px))) == in;
  return n;
}

TEST(VariableDetail, FoveaIsFinerAndBothGridsCoarsenAtSpeed) {
  cv::Mat left, right;
  textured_pair(left, right);
  SparseStereoOptions base = SparseStereoOptions::accurate();
  base.matching.max_disparity_px = 24;
  FoveaOptions o;
  const VariableDetailStereo vd(base, o);
  const cv::Rect f(100, 100, 200, 150);
  const auto slow = vd.compute(left, right, RectifiedStereo{}, f, 0.0);
  const auto fast = vd.compute(left, right, RectifiedStereo{}, f, o.fast_speed_mps + 1.0);
  const double fovea_area = f.area(), outer_area = double(left.total()) - f.area();
  EXPECT_GT(count_in(slow, f, true) / fovea_area, 4.0 * count_in(slow, f, false) / outer_area) << "denser in the fovea";
  EXPECT_LT(count_in(fast, f, true), count_in(slow, f, true)) << "the fovea coarsens at speed";
  EXPECT_LT(count_in(fast, f, false), count_in(slow, f, false)) << "the periphery coarsens at speed";
  int good = 0, fovea_points = 0;
  for (const auto& m : slow.matches) {
    if (!f.contains(cv::Point(int(m.x_px), int(m.y_px)))) continue;
    ++fovea_points;
    good += std::fabs(m.disparity_px - 11.0f) < 0.5f;
  }
  EXPECT_GT(fovea_points, 1000);
  EXPECT_GT(good, fovea_points * 95 / 100);
  // No fovea: the periphery's grid alone.
  const auto none = vd.compute(left, right, RectifiedStereo{}, cv::Rect(), 0.0);
  EXPECT_LT(none.matches.size(), slow.matches.size());
}

TEST(VariableDetail, SerialAndParallelAgree) {
  cv::Mat left, right;
  textured_pair(left, right);
  SparseStereoOptions base = SparseStereoOptions::accurate();
  base.matching.max_disparity_px = 24;
  FoveaOptions o;
  o.parallel = true;
  const cv::Rect f(80, 60, 220, 180);
  const auto a = VariableDetailStereo(base, o).compute(left, right, RectifiedStereo{}, f, 0.0);
  o.parallel = false;
  const auto b = VariableDetailStereo(base, o).compute(left, right, RectifiedStereo{}, f, 0.0);
  ASSERT_EQ(a.matches.size(), b.matches.size());
  for (std::size_t k = 0; k < a.matches.size(); ++k) EXPECT_FLOAT_EQ(a.matches[k].disparity_px, b.matches[k].disparity_px);
}

TEST(Fovea, StoppingDistanceIsReactionThenBraking) {
  FoveaBand o;
  o.reaction_time_s = 0.5;
  o.decel_mps2 = 2.0;
  EXPECT_DOUBLE_EQ(stopping_distance_m(0.0, o), 0.0);
  EXPECT_DOUBLE_EQ(stopping_distance_m(4.0, o), 4.0 * 0.5 + 16.0 / 4.0);
  EXPECT_DOUBLE_EQ(stopping_distance_m(-3.0, o), 0.0);  // reversing: no distance ahead
  const FoveaRanges still = fovea_ranges(0.0, o);
  EXPECT_DOUBLE_EQ(still.near_m, o.min_range_m);
  EXPECT_DOUBLE_EQ(still.far_m, o.min_range_m + o.depth_m);
  const FoveaRanges fast = fovea_ranges(8.0, o);
  EXPECT_DOUBLE_EQ(fast.near_m, 8.0 * 0.5 + 64.0 / 4.0);
  EXPECT_DOUBLE_EQ(fast.far_m, fast.near_m + 8.0 * o.look_ahead_s);
}

TEST(Fovea, MovesOutAndShrinksInTheImageWithSpeed) {
  RectifiedStereo g;
  g.width_px = 640;
  g.height_px = 512;
  g.fx_px = g.fy_px = 500.0;
  g.cx_px = 320.0;
  g.cy_px = 256.0;
  g.baseline_m = 0.3;
  CameraMount mount;  // 1.5 m up, 0.15 rad down
  const FoveaBand o;
  const cv::Rect still = fovea_rect(g, mount, 0.0, o);
  const cv::Rect fast = fovea_rect(g, mount, 8.0, o);
  ASSERT_FALSE(still.empty());
  ASSERT_FALSE(fast.empty());
  EXPECT_LT(fast.br().y, still.br().y) << "its near edge (the image's lower edge of the box) moves up, away";
  EXPECT_LT(fast.width, still.width) << "the same width across the path is narrower farther out";
  // The ground at the near edge, straight ahead, projects onto the box's lower edge.
  const double near = fovea_ranges(0.0, o).near_m;
  const double depth = near * std::cos(mount.pitch_rad) + mount.height_m * std::sin(mount.pitch_rad);
  const double v = g.cy_px + g.fy_px * (mount.height_m * std::cos(mount.pitch_rad) - near * std::sin(mount.pitch_rad)) / depth;
  EXPECT_NEAR(std::min(v, double(g.height_px)), double(still.br().y), 2.0);
  // Looking up at the sky the ground band leaves the view.
  mount.pitch_rad = -1.4;
  EXPECT_TRUE(fovea_rect(g, mount, 0.0, o).empty());
}

TEST(Fovea, RefusesBadOptions) {
  FoveaOptions o;
  o.fovea_spacing_px = 0;
  EXPECT_ANY_THROW(VariableDetailStereo(SparseStereoOptions::accurate(), o));
  o = {};
  o.band.decel_mps2 = 0.0;  // the band's rows are the table's own
  try {
    VariableDetailStereo(SparseStereoOptions::accurate(), o);
    FAIL() << "no braking";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("decel_mps2"), std::string::npos) << e.what();
  }
}

// The band's keys sit at each detail section's own level, with each owner's defaults.
TEST(Fovea, BandKeysAreFlatInBothDetailSections) {
  const auto cfg = core::ConfigFile::parse(
      "perception:\n  fovea:\n    depth_m: 20\n    fovea_spacing_px: 4\n"
      "  dense_detail:\n    min_range_m: 6\n    margin_px: 3\n",
      "detail.yaml");
  const auto sparse = cfg.section<FoveaOptions>("perception.fovea");
  EXPECT_DOUBLE_EQ(sparse.band.depth_m, 20.0);
  EXPECT_DOUBLE_EQ(sparse.band.min_range_m, FoveaBand{}.min_range_m);
  EXPECT_EQ(sparse.fovea_spacing_px, 4);
  const auto dense = cfg.section<DenseDetailOptions>("perception.dense_detail");
  EXPECT_DOUBLE_EQ(dense.band.min_range_m, 6.0);
  EXPECT_DOUBLE_EQ(dense.band.depth_m, 27.0) << "the dense detail's own default";
  EXPECT_DOUBLE_EQ(dense.margin_px, 3.0);
  EXPECT_EQ(FoveaOptions::params().to_json(sparse)["depth_m"], 20.0) << "written back flat";
  try {
    core::ConfigFile::parse("perception:\n  dense_detail:\n    band:\n      depth_m: 3\n", "detail.yaml")
        .section<DenseDetailOptions>("perception.dense_detail");
    FAIL() << "'band' is no key of the file";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("perception.dense_detail.band"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sleipnir::perception
