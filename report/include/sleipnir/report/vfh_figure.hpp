#pragma once
// Marti's pictures of the obstacle pipeline: the contour map (Fig. 5 / 9(a)) and Fig. 9(c), the
// contour, the obstacle cells and the polar histogram built from the image columns with the
// chosen direction and speed.

#include <opencv2/core.hpp>

#include "sleipnir/navigation/polar_histogram.hpp"
#include "sleipnir/navigation/vfh.hpp"
#include "sleipnir/perception/contour_map.hpp"
#include "sleipnir/perception/cutting_surface.hpp"

namespace sleipnir::report {

/// Colour-coded range bands with obstacle cells in red and overhead cells in blue (BGR, the
/// disparity image's size); unknown black.
cv::Mat render_contour_map(const perception::ContourMap& map, const cv::Mat& range_bands, int band_count);

/// Fig. 9(c): contour, obstacles, polar histogram (log scale, blocked red, free green, thresholds
/// orange) with the chosen direction (white) and speed (cyan, on a scale up to max_speed_mps).
cv::Mat vfh_figure(const perception::ContourMap& map, const cv::Mat& bands, int band_count,
                   const perception::CuttingSurfaceTables& tables, const navigation::PolarHistogram& h,
                   const navigation::VfhResult& r, const navigation::VfhOptions& vo, double speed_mps,
                   double max_speed_mps);

}  // namespace sleipnir::report
