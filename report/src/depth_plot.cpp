#include "sleipnir/report/depth_plot.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

namespace sleipnir::report {

namespace {
const cv::Mat& jet() {
  static const cv::Mat map = [] {
    cv::Mat lut(1, 256, CV_8UC1), out;
    for (int i = 0; i < 256; ++i) lut.at<uchar>(0, i) = uchar(i);
    cv::applyColorMap(lut, out, cv::COLORMAP_JET);
    return out;
  }();
  return map;
}
}  // namespace

cv::Vec3b disparity_colour(float d, double max_d, cv::Vec3b unknown) {
  if (!std::isfinite(d)) return unknown;
  return jet().at<cv::Vec3b>(0, std::clamp(int(255.0 * double(d) / std::max(max_d, 1e-9)), 0, 255));
}

cv::Mat colour_disparity(const cv::Mat& disparity, double max_d, cv::Vec3b unknown) {
  CV_Assert(disparity.type() == CV_32FC1);
  cv::Mat out(disparity.size(), CV_8UC3);
  for (int v = 0; v < disparity.rows; ++v) {
    const float* d = disparity.ptr<float>(v);
    auto* o = out.ptr<cv::Vec3b>(v);
    for (int u = 0; u < disparity.cols; ++u) o[u] = disparity_colour(d[u], max_d, unknown);
  }
  return out;
}

cv::Mat depth_picture(const cv::Mat& reference_view, const perception::DisparityImage& disparity, bool transposed) {
  cv::Mat view = reference_view;
  if (transposed && !view.empty()) cv::transpose(reference_view, view);
  cv::Mat grey;
  if (view.empty()) {
    grey = cv::Mat(disparity.disparity.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  } else {
    if (view.channels() == 1) {
      cv::cvtColor(view, grey, cv::COLOR_GRAY2BGR);
    } else {
      grey = view.clone();
    }
  }
  double max_d = 1.0;
  for (int v = 0; v < disparity.disparity.rows; ++v) {
    const float* d = disparity.disparity.ptr<float>(v);
    for (int u = 0; u < disparity.disparity.cols; ++u)
      if (std::isfinite(d[u])) max_d = std::max(max_d, double(d[u]));
  }
  // Non-positive disparities (at or beyond infinity) count as unknown here.
  cv::Mat disp = disparity.disparity.clone();
  disp.setTo(perception::DisparityImage::unknown(), disp <= 0.0f);
  const cv::Mat colour = colour_disparity(disp, max_d, {90, 0, 90});
  if (grey.size() != colour.size()) cv::resize(grey, grey, colour.size());
  cv::Mat out;
  cv::hconcat(grey, colour, out);
  cv::putText(out, fmt::format("disparity: red near ({:.0f} px), blue far, purple unknown", max_d), {8, 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

}  // namespace sleipnir::report
