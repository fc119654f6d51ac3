#pragma once
// Pictures of the sparse result, as in the paper's figures: the line segments fitted in each
// field over the image (Fig. 2), and the polylines coloured by range, purple where a polyline has
// no disparity (Fig. 3).

#include <opencv2/core.hpp>

#include "sleipnir/perception/sparse_stereo.hpp"

namespace sleipnir::report {

/// Fig. 2: each field's segment over the (dimmed) image: L across the epipolar line through its
/// edge, P along it, C both; green for "+" polarity, orange for "-".
cv::Mat draw_segments(const cv::Mat& image, const perception::FeatureMap& features, int diameter_px);

/// Fig. 3: the reference view's polylines (and matched points) coloured by range on the depth
/// pictures' scale (report/depth_plot.hpp), purple where a polyline has no disparity.
cv::Mat draw_polylines_by_range(const cv::Mat& image, const perception::SparseStereoResult& result,
                                double max_disparity_px);

}  // namespace sleipnir::report
