#include "sleipnir/report/histogram_plot.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "sleipnir/report/track_plot.hpp"

namespace sleipnir::report {

cv::Mat histogram_picture(const std::vector<double>& all, const HistogramOptions& o) {
  const int left = 70, right = 30, top = 50, bottom = 60;
  cv::Mat img(o.height_px, o.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar axis(60, 60, 60), grid(228, 228, 228), bar(200, 140, 60), ink(0, 0, 0);
  const auto text = [&](const std::string& s, cv::Point at, double scale, cv::Scalar colour) {
    cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
  };
  text(o.title, {left, 28}, 0.6, ink);
  std::vector<double> v;
  for (double x : all)
    if (std::isfinite(x)) v.push_back(x);
  const int pw = o.width_px - left - right, ph = o.height_px - top - bottom;
  cv::rectangle(img, {left, top}, {left + pw, top + ph}, axis, 1);
  if (v.empty()) {
    text("no values", {left + pw / 2 - 40, top + ph / 2}, 0.6, axis);
    return img;
  }
  double lo = *std::min_element(v.begin(), v.end()), hi = *std::max_element(v.begin(), v.end());
  for (const auto& m : o.marks) {
    if (m.limit) {
      lo = std::min(lo, m.value);
      hi = std::max(hi, m.value);
    }
  }
  if (hi - lo < 1e-9) {
    lo -= 0.5;
    hi += 0.5;
  }
  // Bars of a round width (1, 2 or 5 times a power of ten) starting on a multiple of it.
  const int target = o.bins > 0 ? o.bins : std::clamp(int(std::lround(std::sqrt(double(v.size())))), 5, 40);
  const double width = o.bins > 0 ? (hi - lo) / o.bins : nice_tick_step(hi - lo, target);
  if (o.bins <= 0) {
    lo = std::floor(lo / width) * width;
    hi = std::max(lo + width, std::ceil(hi / width) * width);
  }
  const int bins = std::max(1, int(std::lround((hi - lo) / width)));
  std::vector<int> counts(std::size_t(bins), 0);
  for (double x : v) ++counts[std::size_t(std::clamp(int(std::floor((x - lo) / width)), 0, bins - 1))];
  const double step = std::max(width, nice_tick_step(hi - lo, 8));
  const int peak = *std::max_element(counts.begin(), counts.end());
  const double ystep = std::max(1.0, nice_tick_step(peak, 5));
  const double ymax = std::ceil(peak / ystep) * ystep;
  auto xpx = [&](double x) { return left + int(std::lround((x - lo) / (hi - lo) * pw)); };
  auto ypx = [&](double c) { return top + ph - int(std::lround(c / ymax * ph)); };
  for (double c = 0; c <= ymax + 1e-9; c += ystep) {
    cv::line(img, {left, ypx(c)}, {left + pw, ypx(c)}, grid, 1);
    text(fmt::format("{:g}", c), {left - 45, ypx(c) + 5}, 0.45, axis);
  }
  for (int b = 0; b < bins; ++b) {
    if (counts[std::size_t(b)] == 0) continue;
    const cv::Point p0(xpx(lo + b * width) + 1, ypx(counts[std::size_t(b)])), p1(xpx(lo + (b + 1) * width) - 1, ypx(0));
    cv::rectangle(img, p0, p1, bar, cv::FILLED);
    cv::rectangle(img, p0, p1, axis, 1);
  }
  for (double x = std::ceil(lo / step - 1e-9) * step; x <= hi + step * 1e-6; x += step) {
    cv::line(img, {xpx(x), top + ph}, {xpx(x), top + ph + 5}, axis, 1);
    const auto label = fmt::format("{:g}", std::abs(x) < step * 1e-6 ? 0.0 : x);
    text(label, {xpx(x) - 4 * int(label.size()), top + ph + 22}, 0.45, axis);
  }
  text(o.x_label + fmt::format("   ({} values, {} bins)", v.size(), bins), {left + pw / 2 - 160, top + ph + 48}, 0.5, axis);
  int row = 0;
  for (const auto& m : o.marks) {
    const int x = xpx(m.value);
    const cv::Scalar c = m.limit ? cv::Scalar(0, 0, 210) : cv::Scalar(90, 90, 90);
    for (int y = top; y < top + ph; y += 8) cv::line(img, {x, y}, {x, std::min(y + 4, top + ph)}, c, m.limit ? 2 : 1);
    text(m.label, {std::min(x + 4, left + pw - 8 * int(m.label.size())), top + 16 + 16 * (row++ % 4)}, 0.42, c);
  }
  return img;
}

}  // namespace sleipnir::report
