#pragma once
// The polar histogram straight from a range image (Marti, section 5): each image column is a polar
// sector of the camera's view; each obstacle contour cell adds its disparity to its column
// (ContourMap::column_weight), so nearer obstacles count more. One PolarObstacle per column that
// holds obstacle cells, at the column's azimuth and the range of its nearest obstacle cell; the
// sectors outside the camera's field of view are unknown.

#include <vector>

#include "sleipnir/core/params.hpp"
#include "sleipnir/navigation/polar_histogram.hpp"
#include "sleipnir/navigation/vfh.hpp"
#include "sleipnir/perception/contour_map.hpp"

namespace sleipnir::navigation {

/// The VFH+ settings for a single image's column histogram: finer sectors (the paper's 0.5 degree)
/// and thresholds in summed disparity (px), the unit of the column weights.
struct ImageVfhOptions {
  int sectors = 720;
  double threshold_low_px = 400.0;
  double threshold_high_px = 1000.0;

  static const core::ParamTable<ImageVfhOptions>& params();
  /// `base` (vehicle size, turning, cost weights) with this histogram's sectors and thresholds.
  VfhOptions apply(VfhOptions base) const;
};

/// Column obstacles in the body frame (direction = azimuth, left positive), magnitude in px.
void image_polar_obstacles(const perception::ContourMap& map, const perception::CuttingSurfaceTables& tables,
                           std::vector<PolarObstacle>& out);

/// Marks the sectors between the leftmost and the rightmost column's azimuth known, the rest unknown.
void mark_field_of_view(const perception::CuttingSurfaceTables& tables, PolarHistogram& histogram);

}  // namespace sleipnir::navigation
