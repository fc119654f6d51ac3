#pragma once
// Non-pixel sparse stereo (T. C. Folsom, "Non-pixel Robot Stereo", CIISP 2007), end to end:
// receptive-field line segments in both rectified views (II.A), isolated stereo with Table 1 and
// eq. (1) (II.B), polylines grown, matched and filled (II.C, II.D), one 3-D representation in
// metres (II.E); past the paper, each match refined along the epipolar line, and the work split
// between cores by bands of the grid. The result is sparse (points and polylines) and can be
// rasterised into the DisparityImage that the range-image consumers read.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/polyline.hpp"
#include "sleipnir/perception/receptive_field.hpp"
#include "sleipnir/perception/sparse_features.hpp"
#include "sleipnir/perception/sparse_match.hpp"
#include "sleipnir/perception/sparse_refinement.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

struct SparseStereoOptions {
  FeatureOptions features;
  IsolatedStereoOptions matching;
  RefinementOptions refinement;
  PolylineOptions polylines;
  bool build_polylines = true;
  bool keep_rough = false;
  bool coarse_to_fine = false;
  int coarse_diameter_px = 21;
  int coarse_spacing_px = 16;
  double coarse_margin_px = 6.0;
  int threads = 1;
  std::string raster = "points";
  int raster_radius_px = 0;

  static const core::ParamTable<SparseStereoOptions>& params();
  /// The paper's configuration: D = 21, spacing 16, decimated 2x, no refinement (its Table 2 accuracy).
  /// It departs from the paper in dropping the rough matches (keep_rough = false: a window match
  /// without a partner segment, whose disparity is only the window's shift, a multiple of the grid
  /// step), which the paper keeps ("we still have a rough idea of the disparity from the window
  /// match"); set keep_rough for the paper's behaviour. The window's orientation and shift step
  /// differ from the paper's too (sparse_match.hpp), and the polyline steps (polyline.hpp).
  static SparseStereoOptions paper();
  /// Past the paper: small fields on a fine grid, refined matches (the accuracy goals).
  static SparseStereoOptions accurate();
};

/// One matched point of the reference view.
struct SparseMatch {
  float x_px = 0.0f;         // edge position in the reference image
  float y_px = 0.0f;
  float disparity_px = 0.0f;
  float confidence = 0.0f;   // [0, 1]: correlation of the refined match, a fixed share for unrefined ones
  FeatureType type = FeatureType::kNone;
  int field = -1;            // index in the reference grid
  int partner_field = -1;    // index in the other view's grid, -1 when the disparity is the window's
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();  // reference camera frame, metres
};

struct SparseStereoResult {
  FeatureMap left_features, right_features;
  IsolatedStereo isolated;
  std::vector<SparseMatch> matches;
  std::vector<Polyline> polylines;        // reference view, disparities filled
  std::vector<Polyline> right_polylines;  // the other view
  std::vector<Polyline3d> polylines_m;
  RectifiedStereo geometry;
};

/// Counts of each refinement outcome (for reports and tuning).
struct SparseStereoStats {
  int features_left = 0, stereo_features_left = 0, isolated_matches = 0, mutual = 0, refined = 0, weak = 0,
      inconsistent = 0, at_search_edge = 0, ambiguous = 0;
};

class SparseStereo {
 public:
  /// Builds the filter bank and its phase table once. Throws core::InputError on invalid options.
  explicit SparseStereo(SparseStereoOptions options = {});

  /// Matches a rectified pair (8-bit grey or colour, or CV_32FC1; same size). `geometry` turns
  /// disparities into metres (its size may be left 0).
  SparseStereoResult compute(const cv::Mat& left, const cv::Mat& right, const RectifiedStereo& geometry,
                             SparseStereoStats* stats = nullptr) const;

  /// The rasterised disparity image of the reference view (NaN where unknown).
  DisparityImage rasterize(const SparseStereoResult& result, int width_px, int height_px, double t_s = 0.0) const;

  const SparseStereoOptions& options() const { return options_; }
  const ReceptiveFieldBank& bank() const { return bank_; }

 private:
  SparseStereoOptions options_;
  ReceptiveFieldBank bank_;
  ReceptiveFieldBank fine_bank_;  // for the edge re-measurement during refinement
  std::shared_ptr<const SparseStereo> coarse_;  // the coarse-to-fine prefilter, when enabled
};

/// Runs `fn(begin, end)` over [0, n) split into `threads` contiguous bands (inline when 1).
void parallel_bands(int n, int threads, const std::function<void(int, int)>& fn);

}  // namespace sleipnir::perception
