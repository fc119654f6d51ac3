#pragma once
// Depth pictures: a disparity image in false colour (red near, through yellow and green, to blue
// far; JET), beside the reference view it belongs to, as in Folsom's Fig. 3 and the trials' report.

#include <opencv2/core.hpp>

#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::report {

/// The colour (BGR) of one disparity on the scale up to `max_disparity_px` (red); `unknown` for NaN.
cv::Vec3b disparity_colour(float disparity_px, double max_disparity_px, cv::Vec3b unknown = {90, 0, 90});

/// A float disparity image (NaN unknown) in false colour; `unknown` where it has none.
cv::Mat colour_disparity(const cv::Mat& disparity, double max_disparity_px, cv::Vec3b unknown = {0, 0, 0});

/// The reference view beside its false-colour disparity (scaled to the largest disparity, unknown
/// purple), with a legend. `transposed`: the view arrives transposed (the mirror box's) and is
/// turned upright to match the upright disparity.
cv::Mat depth_picture(const cv::Mat& reference_view, const perception::DisparityImage& disparity, bool transposed);

}  // namespace sleipnir::report
