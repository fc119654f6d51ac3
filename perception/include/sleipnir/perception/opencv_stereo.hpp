#pragma once
// OpenCV's own matchers as the peers every benchmark and accuracy table compares against:
// StereoBM (Konolige's block matching, the SRI Small Vision System the paper's robot used) and
// StereoSGBM (Hirschmueller's semi-global matching), with the settings of
// ../shared/data/stereo/REFERENCE.md. They run behind perception::StereoMatcher ("bm", "sgbm").

#include "sleipnir/core/params.hpp"

namespace sleipnir::perception {

struct OpenCvStereoOptions {
  int num_disparities = 64;  // rounded up to a multiple of 16, as OpenCV requires
  int bm_block_px = 15;
  int sgbm_block_px = 5;
  int sgbm_p1 = 200;
  int sgbm_p2 = 800;
  int sgbm_uniqueness_pct = 10;

  static const core::ParamTable<OpenCvStereoOptions>& params();
  /// num_disparities rounded up to 16.
  int rounded_disparities() const { return (num_disparities + 15) / 16 * 16; }
};

}  // namespace sleipnir::perception
