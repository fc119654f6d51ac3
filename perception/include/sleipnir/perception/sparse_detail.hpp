#pragma once
// Past the paper, from its conclusions (Folsom 2007, sec. IV, never built by him): the grid need not
// be uniform, and its detail can follow the vehicle's speed. The fovea is the part of the image
// where a collision is possible at the current speed: the ground ahead from the stopping distance
// (nearer, braking can no longer prevent it: "objects that are too close can be ignored", sec. III)
// out to where the vehicle will be a few seconds later, across the path, up to an obstacle's
// height. It is matched with fine fields; the periphery with the paper's coarse ones. With speed
// the fovea moves out (it starts at the stopping distance) and both grids coarsen, as the paper
// proposes, to keep the frame rate. Fovea and periphery run on separate threads when asked (the
// paper's centre / periphery split between processors).

#include <memory>

#include <opencv2/core.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/sparse_stereo.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

/// Where the fovea lies: the ground band ahead from the stopping distance (at least min_range_m)
/// out to depth_m or look_ahead_s of travel beyond it, half_width_m either side of the path, up to
/// height_m. The sparse matcher's detail (FoveaOptions) and the dense one's (dense_detail.hpp) each
/// own one; their tables include its rows at their own level, so the YAML keys stay flat.
struct FoveaBand {
  double reaction_time_s = 0.3;
  double decel_mps2 = 1.5;
  double min_range_m = 3.0;
  double depth_m = 12.0;
  double look_ahead_s = 3.0;
  double half_width_m = 3.0;
  double height_m = 1.5;

  static const core::ParamTable<FoveaBand>& params();
};

struct FoveaOptions {
  bool enabled = false;
  FoveaBand band;
  int fovea_diameter_px = 9;
  int fovea_spacing_px = 3;
  int periphery_diameter_px = 21;
  int periphery_spacing_px = 13;
  double fast_speed_mps = 6.0;
  int fast_fovea_diameter_px = 11;
  int fast_fovea_spacing_px = 4;
  int fast_periphery_diameter_px = 31;
  int fast_periphery_spacing_px = 19;
  bool parallel = false;

  static const core::ParamTable<FoveaOptions>& params();
};

/// Distance to stop from `speed_mps`: the reaction time at speed, then braking at decel_mps2.
double stopping_distance_m(double speed_mps, const FoveaBand& band);

/// The ground ranges ahead the fovea covers at this speed: from the stopping distance (at least
/// min_range_m) to depth_m or look_ahead_s of travel beyond it, whichever is farther.
struct FoveaRanges {
  double near_m = 0.0, far_m = 0.0;
};
FoveaRanges fovea_ranges(double speed_mps, const FoveaBand& band);

/// The fovea in pixels of the upright reference view: the bounding box of the ground band
/// [near, far] x [-half_width, +half_width] and of that band raised by height_m, projected through
/// the camera `geometry` at `mount` (pitch down, height above the ground), clipped to the image.
/// Empty when the band lies outside the view.
cv::Rect fovea_rect(const RectifiedStereo& geometry, const CameraMount& mount, double speed_mps,
                    const FoveaBand& band);
/// fovea_rect's box with the nearest and farthest depth (along the optical axis, m) of the band's
/// corners, which bound the depth of every point of the band (the dense matcher's fine search).
struct FoveaView {
  cv::Rect rect_px;
  double min_depth_m = 0.0, max_depth_m = 0.0;
};
FoveaView fovea_view(const RectifiedStereo& geometry, const CameraMount& mount, double speed_mps,
                     const FoveaBand& band);

/// Sparse stereo with detail that varies across the image and with the vehicle's speed.
class VariableDetailStereo {
 public:
  /// `base` supplies the matching, refinement and polyline settings; the grids come from `fovea`.
  /// Throws core::InputError for invalid options.
  VariableDetailStereo(const SparseStereoOptions& base, const FoveaOptions& fovea);
  ~VariableDetailStereo();

  /// Matches the pair with fine fields inside `fovea_px` and coarse ones elsewhere, each coarser at
  /// speed; fovea matches replace the periphery's inside the fovea. The result's feature maps and
  /// isolated matches are the periphery's; points and polylines are merged.
  SparseStereoResult compute(const cv::Mat& left, const cv::Mat& right, const RectifiedStereo& geometry,
                             const cv::Rect& fovea_px, double speed_mps) const;

 private:
  FoveaOptions options_;
  double max_disparity_px_;
  std::unique_ptr<SparseStereo> fovea_, periphery_, fast_fovea_, fast_periphery_;
};

}  // namespace sleipnir::perception
