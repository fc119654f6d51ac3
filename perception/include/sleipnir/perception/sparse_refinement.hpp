#pragma once
// Past the paper: the isolated match's disparity is only as good as the edge model (the paper's
// Table 2). Each match is refined along the epipolar line: zero-mean normalised correlation of a
// small window around the edge, searched a few pixels about the isolated disparity, a parabola
// through the peak for the subpixel part, a check back from the other view, and, for L and C
// fields, the edge positions re-measured by receptive fields centred on the edge in both views.

#include <string>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/receptive_field.hpp"

#include <opencv2/core.hpp>

namespace sleipnir::perception {

struct RefinementOptions {
  bool enabled = false;            // off in the paper's configuration
  int radius_px = 0;               // search +- this about the isolated disparity; 0 = the grid spacing
  int half_width_px = 4;           // correlation window half width (along the epipolar line)
  int half_height_px = 3;          // correlation window half height
  double min_correlation = 0.8;    // weaker peaks are dropped
  double left_right_tolerance_px = 1.0;  // the search back from the other view must land this close
  bool edge_subpixel = true;       // re-measure the edges with fields centred on them
  std::string subpixel = "gradient";  // parabola through the correlation peak, or gradient (Gauss-Newton)
  bool side_windows = true;        // also match windows on either side of the edge (depth steps)
  bool side_windows_reject = false;  // drop the match where the sides disagree, instead of keeping the nearer
  int side_shift_px = 2;           // at a depth step the point moves this far onto the nearer side

  static const core::ParamTable<RefinementOptions>& params();
};

/// Status of one refinement (a hot-loop result, no exceptions).
enum class RefineStatus { kOk, kOutside, kFlat, kWeak, kAtSearchEdge, kInconsistent };

struct RefinedDisparity {
  RefineStatus status = RefineStatus::kOutside;
  float disparity_px = 0.0f;
  float correlation = 0.0f;
  int x_shift_px = 0;  // where the point lies relative to the edge (0, or onto the occluding side)
};

/// Zero-mean normalised cross-correlation of the (2 hw + 1) x (2 hh + 1) windows of `a` at
/// (ax, ay) and `b` at (bx, by) (CV_32FC1, windows inside the images). 0 for a flat window.
float window_correlation(const cv::Mat& a, int ax, int ay, const cv::Mat& b, int bx, int by, int hw, int hh);

/// Refines the disparity of the reference-view point (x_px, y_px) of `left` against `right`
/// about `initial_px`. `edge_x_px` is the subpixel edge position when the point is an L or C
/// edge (NaN otherwise) and `bank` the fields used to re-measure it (may be null).
RefinedDisparity refine_disparity(const cv::Mat& left, const cv::Mat& right, int x_px, int y_px, float initial_px,
                                  float edge_x_px, double max_disparity_px, int radius_px,
                                  const RefinementOptions& options, const ReceptiveFieldBank* bank);

}  // namespace sleipnir::perception
