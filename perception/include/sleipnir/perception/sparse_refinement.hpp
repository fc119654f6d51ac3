#pragma once
// Past the paper: the isolated match's disparity is only as good as the edge model (the paper's
// Table 2). Each match is refined along the epipolar line: zero-mean normalised correlation of a
// small window around the edge, searched a few pixels about the isolated disparity, a parabola
// through the peak for the subpixel part, a check back from the other view, and, for L and C
// fields, the edge positions re-measured by receptive fields centred on the edge in both views.
// With a uniqueness margin the window that gives the answer is also correlated over the whole
// disparity range: where another peak comes within the margin of the chosen one (a repeating
// texture, a bookshelf), the match is dropped as ambiguous, as StereoBM's uniqueness ratio does.

#include <string>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/receptive_field.hpp"

#include <opencv2/core.hpp>

namespace sleipnir::perception {

struct RefinementOptions {
  bool enabled = false;
  int radius_px = 0;
  int half_width_px = 4;
  int half_height_px = 3;
  double min_correlation = 0.8;
  double left_right_tolerance_px = 1.0;
  bool edge_subpixel = true;
  std::string subpixel = "gradient";
  bool side_windows = true;
  bool side_windows_reject = false;
  int side_shift_px = 2;
  double uniqueness_margin = 0.0;

  static const core::ParamTable<RefinementOptions>& params();
};

/// Status of one refinement (a hot-loop result, no exceptions).
enum class RefineStatus { kOk, kOutside, kFlat, kWeak, kAtSearchEdge, kInconsistent, kAmbiguous };

struct RefinedDisparity {
  RefineStatus status = RefineStatus::kOutside;
  float disparity_px = 0.0f;
  float correlation = 0.0f;
  int x_shift_px = 0;  // where the point lies relative to the edge (0, or onto the occluding side)
};

/// Zero-mean normalised cross-correlation of the (2 hw + 1) x (2 hh + 1) windows of `a` at
/// (ax, ay) and `b` at (bx, by) (CV_32FC1, windows inside the images). 0 for a flat window.
float window_correlation(const cv::Mat& a, int ax, int ay, const cv::Mat& b, int bx, int by, int hw, int hh);

/// The most windows window_correlations() compares at once.
inline constexpr int kMaxWindowsAlongRow = 2 * 64 + 3;

/// window_correlation() of the window of `a` at (ax, y) with each of `count` windows of `b` on the
/// same row y, centred at bx_first + step k (step +1 or -1, k < count <= kMaxWindowsAlongRow), into
/// out[k]: the same values bit for bit (the same sums in the same order), the windows of b summed
/// side by side so that the loop over them vectorises.
void window_correlations(const cv::Mat& a, int ax, const cv::Mat& b, int bx_first, int step, int count, int y, int hw,
                         int hh, float* out);

/// The correlation curve of the window of `a` at (ax, y) against the windows of `b` centred at
/// (ax + step d, y) (step -1 or +1) for every d in [d_first, d_last] (windows inside the images,
/// d_first <= d_last; hw and hh at most 15), into out[d - d_first]. The same correlation as window_correlation() up to rounding: the cross terms
/// use the zero-mean window of a and are summed for all shifts side by side, the window sums of b
/// slide along the row.
void correlation_curve(const cv::Mat& a, int ax, const cv::Mat& b, int y, int hw, int hh, int d_first, int d_last,
                       int step, float* out);

/// The highest other peak of a correlation curve c[0..count): the chosen peak is the one reached by
/// climbing from `at`, its flanks run down from it while the curve does not rise (a plateau is part
/// of the peak), and the answer is the largest value beyond them (another peak, or an end of the
/// range the curve rises to). -1 when there is none.
float competing_peak(const float* c, int count, int at);

/// Refines the disparity of the reference-view point (x_px, y_px) of `left` against `right`
/// about `initial_px`. `edge_x_px` is the subpixel edge position when the point is an L or C
/// edge (NaN otherwise) and `bank` the fields used to re-measure it (may be null).
RefinedDisparity refine_disparity(const cv::Mat& left, const cv::Mat& right, int x_px, int y_px, float initial_px,
                                  float edge_x_px, double max_disparity_px, int radius_px,
                                  const RefinementOptions& options, const ReceptiveFieldBank* bank);

}  // namespace sleipnir::perception
