#pragma once
// Pictures of the sparse result, as in the paper's figures: the line segments fitted in each
// field over the image (Fig. 2), and the polylines coloured by range, purple where a polyline has
// no disparity (Fig. 3).

#include <opencv2/core.hpp>

#include "sleipnir/perception/sparse_stereo.hpp"

namespace sleipnir::perception {

/// Fig. 2: each field's segment over the (dimmed) image: L across the epipolar line through its
/// edge, P along it, C both; green for "+" polarity, orange for "-".
cv::Mat draw_segments(const cv::Mat& image, const FeatureMap& features, int diameter_px);

/// The colour of a disparity on Fig. 3's scale: red near (max_disparity_px), through yellow and
/// green, to blue far (0); purple for unknown (NaN).
cv::Vec3b range_colour(float disparity_px, double max_disparity_px);

/// Fig. 3: the reference view's polylines (and matched points) coloured by range.
cv::Mat draw_polylines_by_range(const cv::Mat& image, const SparseStereoResult& result, double max_disparity_px);

/// A dense disparity image coloured on the same scale (for the dense matchers), unknown black.
cv::Mat colour_disparity(const cv::Mat& disparity, double max_disparity_px);

}  // namespace sleipnir::perception
