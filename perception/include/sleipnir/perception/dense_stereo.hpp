#pragma once
// Dense area-correlation stereo with a per-pixel confidence map (Marti, "Stereo Vision for Mobile
// Robotics", section 2.1): a fixed window in the left image is compared against a window shifted by
// integer disparities along the same row of the right image; the disparity is the best peak of that
// correlation curve, refined to subpixel by a parabola through the peak and its two neighbours.
// The confidence coefficient is the height difference between the best peak and the competing one
// (the next-best local extremum of the curve): two peaks of nearly the same height, as on repeated
// texture, give a confidence near 0. Bland (textureless) windows and matches that fail the
// left-right check are left unknown (NaN).
//
// OpenCV's StereoBM is the SRI Small Vision System matcher the paper's robot used; it gives no
// confidence map, which is what this matcher adds. bench/dense_stereo_bench.cpp compares both.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

struct DenseStereoOptions {
  std::string cost = "zncc";
  int min_disparity_px = 0;
  int num_disparities = 64;
  int window_px = 9;
  double texture_min_grey = 3.0;
  double min_confidence = 0.02;
  bool left_strip = true;
  int lr_max_diff_px = 1;
  bool subpixel = true;
  int band_rows = 64;

  static const core::ParamTable<DenseStereoOptions>& params();
  /// Throws core::InputError naming `source` when a value is inconsistent (even window, ...).
  void validate(const std::string& source = "dense_stereo") const;
};

/// What happened to the pixels of one computation.
struct DenseStereoStats {
  int valid = 0;           // pixels that got a disparity
  int bland = 0;           // rejected: window texture below texture_min_grey
  int low_confidence = 0;  // rejected: confidence below min_confidence
  int left_right = 0;      // rejected: left-right check
  int unsearched = 0;      // border and the left strip where the full disparity range does not fit
};

class DenseStereoMatcher {
 public:
  explicit DenseStereoMatcher(DenseStereoOptions options = {});

  /// Matches a rectified pair (CV_8UC1 or CV_8UC3, same size). Fills `out.disparity` (CV_32FC1 px,
  /// NaN unknown) and `out.confidence` (CV_32FC1 in [0, 1], 0 where no curve was computed); sets
  /// `out.geometry` to `geometry`. Throws core::InputError for images of the wrong type or size.
  DenseStereoStats compute(const cv::Mat& left, const cv::Mat& right, const RectifiedStereo& geometry,
                           DisparityImage& out);

  const DenseStereoOptions& options() const { return options_; }

 private:
  DenseStereoOptions options_;
  // Scratch buffers reused between calls.
  std::vector<float> volume_;
  cv::Mat left_f_, right_f_, mean_l_, mean_r_, sd_l_, sd_r_, product_, cost_slice_;
};

/// Confidence coefficient from the costs (lower is better) of the best and the competing peak,
/// normalised to [0, 1]: for ZNCC costs (1 - rho, in [0, 2]) it is (c2 - c1) / 2, i.e. half the
/// correlation difference; for SAD it is (c2 - c1) / c2.
float correlation_confidence(float best_cost, float competing_cost, bool zncc);

/// Subpixel offset in [-0.5, 0.5] of the minimum of the parabola through (-1, cm), (0, c0), (1, cp).
float parabola_offset(float cm, float c0, float cp);

/// Bad-pixel rate of `disparity` against ground truth `gt` (both px) over `mask` (non-zero = evaluated):
/// density = share of evaluated pixels with a disparity; bad = share of those off by more than threshold.
struct DisparityScore {
  double density = 0.0;
  double bad_1px = 0.0, bad_2px = 0.0, bad_3px = 0.0;
  int evaluated = 0;
};
DisparityScore score_disparity(const cv::Mat& disparity, const cv::Mat& gt, const cv::Mat& mask);

}  // namespace sleipnir::perception
