#include "sleipnir/report/vfh_figure.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "sleipnir/core/units.hpp"

namespace sleipnir::report {

cv::Mat render_contour_map(const perception::ContourMap& map, const cv::Mat& range_bands, int band_count) {
  cv::Mat scaled(range_bands.size(), CV_8UC1);
  for (int v = 0; v < range_bands.rows; ++v)
    for (int u = 0; u < range_bands.cols; ++u) {
      const int b = range_bands.at<std::uint8_t>(v, u);
      scaled.at<std::uint8_t>(v, u) = b == 255 ? 0 : std::uint8_t(255 - 200 * b / std::max(1, band_count - 1));
    }
  cv::Mat out;
  cv::applyColorMap(scaled, out, cv::COLORMAP_SUMMER);  // near bands bright, as the paper's green range image
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) {
      const auto c = perception::ContourClass(map.classes.at<std::uint8_t>(v, u));
      auto& px = out.at<cv::Vec3b>(v, u);
      if (c == perception::ContourClass::kUnknown) px = {0, 0, 0};
      if (c == perception::ContourClass::kObstacle) px = {0, 0, 255};
      if (c == perception::ContourClass::kOverhead) px = {255, 80, 0};
    }
  return out;
}

cv::Mat vfh_figure(const perception::ContourMap& map, const cv::Mat& bands, int band_count,
               const perception::CuttingSurfaceTables& tables, const navigation::PolarHistogram& h,
               const navigation::VfhResult& r, const navigation::VfhOptions& vo, double speed_mps, double max_speed_mps) {
  const int w = tables.width(), ht = tables.height();
  const cv::Mat contour = render_contour_map(map, bands, band_count);
  cv::Mat obstacles(ht, w, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < ht; ++v)
    for (int u = 0; u < w; ++u)
      if (map.classes.at<std::uint8_t>(v, u) == std::uint8_t(perception::ContourClass::kObstacle))
        obstacles.at<cv::Vec3b>(v, u) = {255, 255, 255};
  cv::Mat hist(ht, w, CV_8UC3, cv::Scalar(30, 30, 30));
  // Logarithmic value axis: the thresholds and the peaks both stay readable.
  double peak = 10.0 * vo.threshold_high;
  for (double v : h.values()) peak = std::max(peak, v);
  const double top = std::log10(1.0 + peak);
  auto y_of = [&](double value) {
    return int(ht - 1 - std::min(1.0, std::log10(1.0 + std::max(0.0, value)) / top) * (ht - 40));
  };
  for (int u = 0; u < w; ++u) {
    const int k = h.sector_of(tables.column_azimuth_rad(u));
    const bool blocked = r.masked.empty() ? true : r.masked[std::size_t(k)] != 0;
    const cv::Scalar colour = blocked ? cv::Scalar(60, 60, 200) : cv::Scalar(60, 180, 60);
    cv::line(hist, {u, ht - 1}, {u, y_of(h.value(k))}, colour);
  }
  cv::line(hist, {0, y_of(vo.threshold_high)}, {w - 1, y_of(vo.threshold_high)}, cv::Scalar(0, 200, 255));
  cv::line(hist, {0, y_of(vo.threshold_low)}, {w - 1, y_of(vo.threshold_low)}, cv::Scalar(0, 120, 160));
  if (r.found) {
    // The chosen direction as a vertical line at its image column; the speed as a horizontal line.
    int best_u = 0;
    double best = 1e9;
    for (int u = 0; u < w; ++u) {
      const double e = std::abs(core::wrap_angle_rad(tables.column_azimuth_rad(u) - r.direction_rad));
      if (e < best) {
        best = e;
        best_u = u;
      }
    }
    cv::line(hist, {best_u, 0}, {best_u, ht - 1}, cv::Scalar(255, 255, 255), 2);
  }
  const int speed_y = int(ht - 1 - std::clamp(speed_mps / max_speed_mps, 0.0, 1.0) * (ht - 20));
  cv::line(hist, {0, speed_y}, {w - 1, speed_y}, cv::Scalar(255, 255, 0), 2);
  cv::Mat out;
  cv::hconcat(std::vector<cv::Mat>{contour, obstacles, hist}, out);
  const auto label = [&](const std::string& s, int x) {
    cv::putText(out, s, {x + 8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  };
  label("contour (range bands, obstacles red)", 0);
  label("obstacle contour", w);
  label(r.found ? fmt::format("polar histogram: heading {:+.1f} deg, {:.1f} m/s", core::rad_to_deg(r.direction_rad), speed_mps)
                : std::string("polar histogram: no valley, stop"),
        2 * w);
  return out;
}

}  // namespace sleipnir::report
