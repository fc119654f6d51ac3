#pragma once
// A histogram of values on a metre (or any) axis: bars of equal width, counts on the left axis,
// the percentiles marked as labelled lines and a limit (a collision at 0 m clearance, the
// corridor's edge) as a red line. The campaign report draws its distributions with it.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sleipnir::report {

struct HistogramMark {
  double value = 0.0;
  std::string label;
  bool limit = false;  // red (a limit) rather than grey (a percentile)
};

struct HistogramOptions {
  std::string title;
  std::string x_label;  // with its unit, e.g. "closest approach (m)"
  int bins = 0;         // 0: bars of a round width, about sqrt(n) of them (5 to 40)
  int width_px = 900, height_px = 420;
  std::vector<HistogramMark> marks;
};

/// Renders the histogram of the finite `values` as a BGR image (a frame that says "no values"
/// when there are none).
cv::Mat histogram_picture(const std::vector<double>& values, const HistogramOptions& options);

}  // namespace sleipnir::report
