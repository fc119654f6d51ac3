#include "sleipnir/report/polar_histogram_plot.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace sleipnir::report {

cv::Mat polar_histogram_picture(const std::vector<double>& values, const std::vector<unsigned char>& masked,
                                double heading_rad, double chosen_rad, bool chosen, double target_rad, int size) {
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Point c(size / 2, size / 2);
  const double r0 = size * 0.12, r1 = size * 0.45;
  double peak = 1.0;
  for (double v : values) peak = std::max(peak, v);
  const double top = std::log10(1.0 + peak);
  // Screen angle of an ENU direction: the vehicle's heading points up.
  auto screen = [&](double enu_rad, double r) {
    const double a = enu_rad - heading_rad + std::numbers::pi / 2;
    return cv::Point(int(std::lround(c.x + r * std::cos(a))), int(std::lround(c.y - r * std::sin(a))));
  };
  const int n = int(values.size());
  for (int k = 0; k < n; ++k) {
    const double w = 2 * std::numbers::pi / n;
    const double len = r0 + (r1 - r0) * std::log10(1.0 + std::max(0.0, values[k])) / top;
    const bool blocked = !masked.empty() && masked[std::size_t(k)] != 0;
    std::vector<cv::Point> wedge{screen(k * w - w / 2, r0), screen(k * w - w / 2, len), screen(k * w + w / 2, len),
                                 screen(k * w + w / 2, r0)};
    cv::fillConvexPoly(img, wedge, blocked ? cv::Scalar(90, 90, 230) : cv::Scalar(120, 200, 120), cv::LINE_AA);
  }
  cv::circle(img, c, int(r0), cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
  cv::circle(img, c, int(r1), cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  cv::arrowedLine(img, c, screen(target_rad, r1), cv::Scalar(0, 190, 255), 2, cv::LINE_AA, 0, 0.06);
  if (chosen) cv::arrowedLine(img, c, screen(chosen_rad, r1 * 0.9), cv::Scalar(0, 0, 0), 3, cv::LINE_AA, 0, 0.08);
  cv::putText(img, "forward", {c.x - 30, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  cv::putText(img, "black: chosen  orange: corridor target", {8, size - 26}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
              cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  cv::putText(img, "red: blocked sectors  green: free (log scale)", {8, size - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
              cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  return img;
}

}  // namespace sleipnir::report
