#include "sleipnir/report/sparse_stereo_plot.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "sleipnir/report/depth_plot.hpp"

namespace sleipnir::report {

using namespace perception;

namespace {
cv::Mat dimmed_bgr(const cv::Mat& image, double gain) {
  cv::Mat grey, bgr;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else image.convertTo(grey, CV_8U);
  grey.convertTo(grey, CV_8U, gain);
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}
}  // namespace

cv::Mat draw_segments(const cv::Mat& image, const FeatureMap& fm, int diameter_px) {
  cv::Mat out = dimmed_bgr(image, 0.5);
  const float half = 0.35f * float(diameter_px);
  const cv::Scalar plus(60, 230, 60), minus(0, 140, 255);
  for (int r = 0; r < fm.grid.rows; ++r) {
    for (int c = 0; c < fm.grid.cols; ++c) {
      const FieldFeature& f = fm.at(r, c);
      if (f.type == FeatureType::kNone) continue;
      const float x = fm.edge_x(r, c), y = fm.edge_y(r, c);
      if (has_stereo_component(f.type))
        cv::line(out, cv::Point2f(x, y - half), cv::Point2f(x, y + half), f.contrast_l > 0 ? plus : minus, 1, cv::LINE_AA);
      if (has_parallel_component(f.type))
        cv::line(out, cv::Point2f(x - half, y), cv::Point2f(x + half, y), f.contrast_p > 0 ? plus : minus, 1, cv::LINE_AA);
    }
  }
  return out;
}

cv::Mat draw_polylines_by_range(const cv::Mat& image, const SparseStereoResult& result, double max_d) {
  cv::Mat out = dimmed_bgr(image, 0.35);
  for (const auto& p : result.polylines) {
    for (std::size_t k = 0; k + 1 < p.vertices.size(); ++k) {
      const auto& a = p.vertices[k];
      const auto& b = p.vertices[k + 1];
      const float d = std::isfinite(a.disparity_px) && std::isfinite(b.disparity_px)
                          ? 0.5f * (a.disparity_px + b.disparity_px)
                          : std::numeric_limits<float>::quiet_NaN();
      const cv::Vec3b c = disparity_colour(d, max_d);
      cv::line(out, cv::Point2f(a.x_px, a.y_px), cv::Point2f(b.x_px, b.y_px), cv::Scalar(c[0], c[1], c[2]), 2, cv::LINE_AA);
    }
  }
  for (const auto& m : result.matches) {
    const cv::Vec3b c = disparity_colour(m.disparity_px, max_d);
    cv::circle(out, cv::Point2f(m.x_px, m.y_px), 1, cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
  }
  return out;
}

}  // namespace sleipnir::report
