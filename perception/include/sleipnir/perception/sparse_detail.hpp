#pragma once
// Past the paper, from its conclusions (Folsom 2007, IV): the grid need not be uniform. The
// region ahead where a collision is possible (the fovea) is matched with small fields on a fine
// grid, the periphery with the paper's coarse fields, coarser still at speed; fovea and periphery
// run on separate cores (the paper's centre / periphery split between processors).

#include <array>
#include <memory>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/sparse_stereo.hpp"

namespace sleipnir::perception {

struct DetailOptions {
  double fovea_left = 0.25;
  double fovea_right = 0.75;
  double fovea_top = 0.35;
  double fovea_bottom = 0.95;
  int fovea_diameter_px = 9;
  int fovea_spacing_px = 3;
  int periphery_diameter_px = 21;
  int periphery_spacing_px = 13;
  int fast_diameter_px = 31;
  int fast_spacing_px = 19;
  double fast_speed_mps = 6.0;
  bool parallel = true;

  static const core::ParamTable<DetailOptions>& params();
};

/// Sparse stereo with detail that varies across the image and with the vehicle's speed.
class VariableDetailStereo {
 public:
  /// `base` supplies the matching, refinement and polyline settings; the grids come from `detail`.
  VariableDetailStereo(const SparseStereoOptions& base, const DetailOptions& detail);

  /// Matches the pair; fovea matches replace the periphery's inside the fovea. The result's
  /// feature maps and isolated matches are the periphery's; points and polylines are merged.
  SparseStereoResult compute(const cv::Mat& left, const cv::Mat& right, const RectifiedStereo& geometry,
                             double speed_mps) const;
  /// The fovea in pixels for an image of this size.
  cv::Rect fovea(cv::Size image) const;

 private:
  DetailOptions detail_;
  double max_disparity_px_;
  std::unique_ptr<SparseStereo> fovea_, periphery_, fast_;
};

}  // namespace sleipnir::perception
