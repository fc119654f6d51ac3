#pragma once
// Speed-adaptive detail for the dense matcher (issue 13; Folsom 2007 sec. IV proposes it for his
// grid of fields, sparse_detail.hpp builds it there). The whole pair is matched at a coarse
// resolution (half the sensor's, by default), and matched again at the full resolution only in the
// fovea: the part of the view where an obstacle can be met at the current speed and where the
// coarse pass's ranges are too coarse. That is the ground band from min_range_m (or the stopping
// distance, if farther) out to depth_m beyond it (or look_ahead_s of travel, if farther), across the
// path, up to an obstacle's height. The fine pass searches only the disparities of that band (its
// nearest and farthest depths, with a margin), so it costs a fraction of a full-resolution frame.
//
// The output is at the coarse resolution (output_geometry), where the contour map and the
// obstacle grid then work; inside the fovea each coarse pixel takes the fine pass's disparity of
// its block of fine pixels, scaled to coarse pixels, when the block's fine matches agree. Where the
// coarse pass saw something nearer than the band (a disparity above the fine search's), or the fine
// pass found its best match at an end of its search (the match may lie beyond it), the coarse value
// stays: a near obstacle is never replaced by a far mismatch.
//
// Why the full resolution only there: on the full 1280 x 1024 mirror-box frame half resolution
// matches at a quarter of the cost, and its ranges are within a few per cent out to about 10 m; past
// it, a trash can is smaller than the window and 0.5 px of disparity is 10 % of the range at 30 m
// (BENCHMARKS.md, "Table 2 (sim)").

#include <string>

#include <opencv2/core.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/dense_stereo.hpp"
#include "sleipnir/perception/sparse_detail.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

struct DenseDetailOptions {
  bool enabled = false;
  int coarse_factor = 2;  // the coarse pass at 1 / factor of the pair's resolution
  // The fovea, farther out than the sparse matcher's: the coarse pass's ranges are good to about
  // 8 m, and 27 m beyond that is where a can is still a few fine pixels wide.
  FoveaBand band{.min_range_m = 8.0, .depth_m = 27.0};
  double margin_px = 2.0;  // the fine search reaches this far (fine pixels) past the band's disparities

  static const core::ParamTable<DenseDetailOptions>& params();
  /// Throws core::InputError naming `source` for inconsistent values.
  void validate(const std::string& source = "perception.dense_detail") const;
};

/// The geometry of a pair binned by `factor` (whole blocks of factor x factor pixels; a last
/// partial row or column is dropped): x_binned + 0.5 = (x + 0.5) / factor.
RectifiedStereo binned_geometry(const RectifiedStereo& geometry, int factor);

/// The dense matcher's options for the coarse pass: the window and the disparity range of `full`
/// (options for the pair at its own resolution) divided by `factor`, the window kept odd.
DenseStereoOptions coarse_options(const DenseStereoOptions& full, int factor);

/// What one frame's detail did.
struct DenseDetailStats {
  DenseStereoStats coarse, fine;
  cv::Rect fine_px;           // the fovea matched at the full resolution (empty: none)
  int fine_min_disparity_px = 0, fine_max_disparity_px = 0;  // its search, fine pixels
  int replaced = 0;           // coarse pixels that took the fine pass's disparity
};

class DenseDetailStereo {
 public:
  /// `full`: the dense matcher's options for the pair at its own resolution (window, disparity
  /// range, checks); the fine pass searches a part of that range. Throws core::InputError for
  /// invalid options.
  DenseDetailStereo(const DenseStereoOptions& full, const DenseDetailOptions& detail);

  /// Matches the pair at the coarse resolution and, inside `fovea_px` (the pair's pixels), at the
  /// full one over the disparities of depths [min_depth_m, max_depth_m] (both positive; else no fine
  /// pass). `out` is at output_geometry(geometry).
  DenseDetailStats compute(const cv::Mat& left, const cv::Mat& right, const RectifiedStereo& geometry,
                           const cv::Rect& fovea_px, double min_depth_m, double max_depth_m,
                           DisparityImage& out) const;

  RectifiedStereo output_geometry(const RectifiedStereo& geometry) const {
    return binned_geometry(geometry, detail_.coarse_factor);
  }
  const DenseStereoOptions& full_options() const { return full_; }
  const DenseDetailOptions& detail_options() const { return detail_; }

 private:
  DenseStereoOptions full_;
  DenseDetailOptions detail_;
  DenseStereoMatcher coarse_;
};

}  // namespace sleipnir::perception
