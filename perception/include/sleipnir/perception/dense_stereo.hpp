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
// How it is computed (dense_stereo.cpp): window sums run down the columns and along the rows
// (each output row adds one image row and drops one, as OpenCV's StereoBM does), so a pixel costs
// the same whatever the window; per pixel only its correlation curve is kept, long enough for the
// peak, the competing peak and the parabola, and the right view's best match is tracked along the
// way for the left-right check. Bands of rows run on OpenCV's threads (cv::parallel_for_); the
// sums are exact in float, so the output is the same for any number of threads and any band
// height. OpenCV's StereoBM is the SRI Small Vision System matcher the paper's robot used; it
// gives no confidence map, which is what this matcher adds. bench/dense_stereo_bench.cpp compares both.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

/// How two windows are compared: mean absolute difference, or zero-mean normalised
/// cross-correlation (insensitive to gain and offset between the views).
enum class CorrelationCost : std::uint8_t { kSad, kZncc };
/// "sad", "zncc".
const std::vector<std::pair<std::string, CorrelationCost>>& correlation_cost_words();

struct DenseStereoOptions {
  CorrelationCost cost = CorrelationCost::kZncc;
  int min_disparity_px = 0;
  int num_disparities = 64;
  int window_px = 9;
  double texture_min_grey = 3.0;
  double min_confidence = 0.02;
  bool left_strip = true;
  int lr_max_diff_px = 1;
  bool subpixel = true;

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
  /// Throws core::InputError for invalid options.
  explicit DenseStereoMatcher(DenseStereoOptions options = {});

  /// Matches a rectified pair (CV_8UC1 or CV_8UC3, same size). Fills `out.disparity` (CV_32FC1 px,
  /// NaN unknown) and `out.confidence` (CV_32FC1 in [0, 1], 0 where no curve was computed); sets
  /// `out.geometry` to `geometry`. Throws core::InputError for images of the wrong type or size,
  /// naming "left" or "right". Safe to call from several threads at once.
  DenseStereoStats compute(const cv::Mat& left, const cv::Mat& right, const RectifiedStereo& geometry,
                           DisparityImage& out) const;

  const DenseStereoOptions& options() const { return options_; }

 private:
  DenseStereoOptions options_;
};

/// Confidence coefficient from the costs (lower is better) of the best and the competing peak,
/// normalised to [0, 1]: for ZNCC costs (1 - rho, in [0, 2]) it is (c2 - c1) / 2, i.e. half the
/// correlation difference; for SAD it is (c2 - c1) / c2.
float correlation_confidence(float best_cost, float competing_cost, CorrelationCost cost);

/// Subpixel offset in [-0.5, 0.5] of the minimum of the parabola through (-1, cm), (0, c0), (1, cp).
float parabola_offset(float cm, float c0, float cp);

}  // namespace sleipnir::perception
