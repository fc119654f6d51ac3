#include "sleipnir/perception/stereo_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgcodecs.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/image_file.hpp"

namespace sleipnir::perception {

cv::Mat load_ground_truth(const std::string& path, double scale, std::int64_t max_pixels) {
  if (!(scale > 0.0)) throw core::InputError(path, "", "ground-truth scale must be positive");
  const cv::Mat raw = read_image(path, cv::IMREAD_UNCHANGED, max_pixels, "ground-truth image");
  if (raw.channels() != 1 || (raw.depth() != CV_8U && raw.depth() != CV_16U))
    throw core::InputError(path, "", "ground truth must be a single-channel 8- or 16-bit PNG");
  cv::Mat f;
  raw.convertTo(f, CV_32F, 1.0 / scale);
  f.setTo(std::numeric_limits<float>::quiet_NaN(), raw == 0);
  return f;
}

cv::Mat load_mask(const std::string& path, cv::Size expected, std::int64_t max_pixels) {
  const cv::Mat m = read_image(path, cv::IMREAD_GRAYSCALE, max_pixels, "mask image");
  if (m.size() != expected)
    throw core::InputError(path, "", "mask is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                                         ", the images are " + std::to_string(expected.width) + "x" +
                                         std::to_string(expected.height));
  return m;
}

namespace {
DisparityErrors summarise(std::vector<float>& err, int evaluated) {
  DisparityErrors e;
  e.evaluated = evaluated;
  e.scored = int(err.size());
  if (err.empty()) return e;
  double sq = 0.0;
  int b1 = 0, b2 = 0, b3 = 0;
  for (float v : err) {
    b1 += v > 1.0f;
    b2 += v > 2.0f;
    b3 += v > 3.0f;
    sq += double(v) * v;
  }
  const double n = double(err.size());
  e.bad1 = b1 / n;
  e.bad2 = b2 / n;
  e.bad3 = b3 / n;
  e.rms_err_px = std::sqrt(sq / n);
  std::nth_element(err.begin(), err.begin() + std::ptrdiff_t(err.size() / 2), err.end());
  e.median_abs_err_px = err[err.size() / 2];
  e.density = evaluated > 0 ? n / evaluated : 0.0;
  return e;
}

bool evaluated_at(const cv::Mat& gt, const cv::Mat& mask, int x, int y) {
  if (!std::isfinite(gt.at<float>(y, x))) return false;
  return mask.empty() || mask.at<std::uint8_t>(y, x) == 255;
}
}  // namespace

DisparityErrors evaluate_dense(const cv::Mat& disparity, const cv::Mat& gt, const cv::Mat& mask) {
  std::vector<float> err;
  int evaluated = 0;
  for (int y = 0; y < gt.rows; ++y) {
    for (int x = 0; x < gt.cols; ++x) {
      if (!evaluated_at(gt, mask, x, y)) continue;
      ++evaluated;
      const float d = disparity.at<float>(y, x);
      if (std::isfinite(d)) err.push_back(std::fabs(d - gt.at<float>(y, x)));
    }
  }
  return summarise(err, evaluated);
}

DisparityErrors evaluate_points(const std::vector<cv::Point3f>& points, const cv::Mat& gt, const cv::Mat& mask) {
  int evaluated = 0;
  for (int y = 0; y < gt.rows; ++y)
    for (int x = 0; x < gt.cols; ++x) evaluated += evaluated_at(gt, mask, x, y);
  std::vector<float> err;
  for (const auto& p : points) {
    const int x = int(std::lround(p.x)), y = int(std::lround(p.y));
    if (x < 0 || y < 0 || x >= gt.cols || y >= gt.rows || !evaluated_at(gt, mask, x, y)) continue;
    err.push_back(std::fabs(p.z - gt.at<float>(y, x)));
  }
  return summarise(err, evaluated);
}

SamePixelErrors evaluate_same_pixels(const std::vector<cv::Point3f>& points, const cv::Mat& peer,
                                     const cv::Mat& gt, const cv::Mat& mask) {
  std::vector<cv::Point3f> own, theirs;
  for (const auto& p : points) {
    const int x = int(std::lround(p.x)), y = int(std::lround(p.y));
    if (x < 0 || y < 0 || x >= peer.cols || y >= peer.rows) continue;
    const float d = peer.at<float>(y, x);
    if (!std::isfinite(d)) continue;
    own.push_back(p);
    theirs.emplace_back(float(x), float(y), d);
  }
  return {evaluate_points(own, gt, mask), evaluate_points(theirs, gt, mask)};
}

}  // namespace sleipnir::perception
