#include "sleipnir/perception/receptive_field.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "sleipnir/perception/sparse_features.hpp"

namespace sleipnir::perception {
namespace {

// A step edge rendered by supersampling each pixel (256 samples across the edge), quantised to
// 8 bits as a camera would: `lo` left of / above the edge, `hi` beyond it.
cv::Mat step_image(int size, double edge_px, double lo, double hi, bool vertical_edge) {
  std::vector<std::uint8_t> profile(static_cast<std::size_t>(size));
  for (int a = 0; a < size; ++a) {
    int bright = 0;
    for (int k = 0; k < 256; ++k) bright += (a - 0.5 + (k + 0.5) / 256.0) > edge_px;
    profile[std::size_t(a)] = cv::saturate_cast<std::uint8_t>(lo + (hi - lo) * bright / 256.0);
  }
  cv::Mat img(size, size, CV_8UC1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) img.at<std::uint8_t>(y, x) = profile[std::size_t(vertical_edge ? x : y)];
  cv::Mat f;
  img.convertTo(f, CV_32F);
  return f;
}

TEST(ReceptiveField, EvenFiltersHaveZeroDcAndOddFiltersAreAntisymmetric) {
  for (int d : {7, 11, 21, 31}) {
    const ReceptiveFieldBank bank(d);
    EXPECT_NEAR(cv::sum(bank.kernel(1))[0], 0.0, 1e-5) << "even normal, D = " << d;
    EXPECT_NEAR(cv::sum(bank.kernel(3))[0], 0.0, 1e-5) << "even along, D = " << d;
    EXPECT_NEAR(cv::sum(bank.kernel(0))[0], 0.0, 1e-5);
    cv::Mat flipped;
    cv::flip(bank.kernel(0), flipped, 1);
    EXPECT_LT(cv::norm(flipped + bank.kernel(0), cv::NORM_INF), 1e-6) << "odd normal is odd in x";
    // A flat image gives no response at all.
    cv::Mat flat(64, 64, CV_32FC1, cv::Scalar(117));
    const auto r = bank.respond(flat, 32, 32);
    EXPECT_NEAR(r.odd_normal, 0.0, 1e-3);
    EXPECT_NEAR(r.even_normal, 0.0, 1e-3);
    EXPECT_NEAR(r.odd_along, 0.0, 1e-3);
    EXPECT_NEAR(r.even_along, 0.0, 1e-3);
  }
}

TEST(ReceptiveField, OrientationSelectivity) {
  const ReceptiveFieldBank bank(21);
  FeatureOptions o;
  // An edge perpendicular to the epipolar line (vertical in the image) drives the normal pair only.
  const cv::Mat v = step_image(64, 32.3, 40, 200, true);
  const auto rv = bank.respond(v, 32, 32);
  EXPECT_GT(std::fabs(rv.odd_normal), 100.0);
  EXPECT_NEAR(rv.odd_along, 0.0, 1e-3);
  const auto fv = classify_field(bank.edge_normal(rv), bank.edge_along(rv), o.min_contrast, o.two_d_ratio, 8.0);
  EXPECT_EQ(fv.type, FeatureType::kPlusL);
  // The same edge turned parallel to the epipolar line drives the along pair only.
  const cv::Mat h = step_image(64, 31.6, 200, 40, false);
  const auto rh = bank.respond(h, 32, 32);
  EXPECT_NEAR(rh.odd_normal, 0.0, 1e-3);
  EXPECT_GT(std::fabs(rh.odd_along), 100.0);
  const auto fh = classify_field(bank.edge_normal(rh), bank.edge_along(rh), o.min_contrast, o.two_d_ratio, 8.0);
  EXPECT_EQ(fh.type, FeatureType::kMinusP);
  // A diagonal edge has both components: a two-dimensional feature.
  cv::Mat d(64, 64, CV_32FC1);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) d.at<float>(y, x) = (x + y > 64) ? 210.0f : 30.0f;
  const auto rd = bank.respond(d, 32, 32);
  const auto fd = classify_field(bank.edge_normal(rd), bank.edge_along(rd), o.min_contrast, o.two_d_ratio, 8.0);
  EXPECT_EQ(fd.type, FeatureType::kPlusC);
}

struct PhaseCase {
  int diameter_px;
  double contrast;
};

class PhaseToOffset : public ::testing::TestWithParam<PhaseCase> {};

// The subpixel goal: edge offset error at most 0.05 px RMS over offsets, contrasts and both polarities.
TEST_P(PhaseToOffset, LocatesSyntheticStepEdgesToSubpixel) {
  const auto [diameter, contrast] = GetParam();
  const ReceptiveFieldBank bank(diameter);
  double sum_sq = 0.0, contrast_err_max = 0.0;
  int n = 0;
  const double reach = std::min(0.35 * diameter, bank.table().trusted_offset_px());
  for (int polarity_sign : {+1, -1}) {
    for (double offset = -reach; offset <= reach; offset += 0.137) {
      const double lo = polarity_sign > 0 ? 128 - contrast / 2 : 128 + contrast / 2;
      const double hi = polarity_sign > 0 ? 128 + contrast / 2 : 128 - contrast / 2;
      for (bool vertical : {true, false}) {
        const cv::Mat img = step_image(64, 32.0 + offset, lo, hi, vertical);
        const auto r = bank.respond(img, 32, 32);
        const EdgeEstimate e = vertical ? bank.edge_normal(r) : bank.edge_along(r);
        ASSERT_TRUE(e.valid) << "offset " << offset;
        sum_sq += (e.offset_px - offset) * (e.offset_px - offset);
        contrast_err_max = std::max(contrast_err_max, std::fabs(e.contrast - polarity_sign * contrast));
        ++n;
      }
    }
  }
  const double rms = std::sqrt(sum_sq / n);
  EXPECT_LT(rms, 0.05) << "D = " << diameter << ", contrast " << contrast;
  EXPECT_LT(contrast_err_max, 0.05 * contrast + 2.0);
}

INSTANTIATE_TEST_SUITE_P(DiametersAndContrasts, PhaseToOffset,
                         ::testing::Values(PhaseCase{21, 160}, PhaseCase{21, 40}, PhaseCase{11, 120},
                                           PhaseCase{11, 30}, PhaseCase{7, 100}, PhaseCase{31, 80}),
                         [](const auto& p) {
                           return "D" + std::to_string(p.param.diameter_px) + "_contrast" +
                                  std::to_string(int(p.param.contrast));
                         });

TEST(PhaseOffsetTable, IsOddAndMonotonic) {
  const ReceptiveFieldBank bank(21);
  const auto& t = bank.table();
  EXPECT_GT(t.trusted_offset_px(), 5.0);
  double prev = -1e9;
  for (double s = -t.trusted_offset_px() + 0.01; s < t.trusted_offset_px(); s += 0.25) {
    double o, e;
    t.unit_response(s, o, e);
    const auto est = t.estimate(float(o), float(e));
    ASSERT_TRUE(est.valid);
    EXPECT_NEAR(est.offset_px, s, 1e-3);
    EXPECT_NEAR(est.contrast, 1.0, 1e-3);
    EXPECT_GT(est.offset_px, prev);
    prev = est.offset_px;
    const auto neg = t.estimate(float(-o), float(-e));  // the other polarity
    EXPECT_NEAR(neg.offset_px, s, 1e-3);
    EXPECT_NEAR(neg.contrast, -1.0, 1e-3);
  }
  EXPECT_FALSE(t.estimate(0.0f, 0.0f).valid);
}

// The lookup finds the right pair of samples everywhere: every half sample (the table samples every
// 1/64 px) from one end of the trusted range to the other, the ends included, for each diameter.
TEST(PhaseOffsetTable, InvertsEveryIntervalToTheEnds) {
  for (const int diameter : {7, 11, 21, 31}) {
    SCOPED_TRACE(diameter);
    const ReceptiveFieldBank bank(diameter);
    const auto& t = bank.table();
    const double end = t.trusted_offset_px();
    int checked = 0;
    for (int k = -int(std::lround(end * 128)); k <= int(std::lround(end * 128)); ++k) {
      const double s = std::clamp(k / 128.0, -end, end);
      double o, e;
      t.unit_response(s, o, e);
      const auto est = t.estimate(float(o), float(e));
      ASSERT_TRUE(est.valid) << s;
      ASSERT_NEAR(est.offset_px, s, 2e-3) << s;
      ++checked;
    }
    EXPECT_GT(checked, 256);
  }
}

}  // namespace
}  // namespace sleipnir::perception
