#pragma once
// Accuracy of a disparity result against published ground truth (Middlebury, KITTI): the share
// of evaluated positions whose error exceeds 1, 2 and 3 px, and the median error. Dense
// matchers are scored over pixels, the sparse matcher over its matched points.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/core/limits.hpp"

namespace sleipnir::perception {

/// Ground-truth disparity (CV_32FC1, NaN unknown) from a PNG read unchanged (8 or 16 bit):
/// disparity = value / scale, value 0 = unknown. Read as every image is (perception/image_file:
/// refused from its header beyond `max_pixels`); throws core::InputError naming the file.
cv::Mat load_ground_truth(const std::string& path, double scale,
                          std::int64_t max_pixels = core::InputLimits{}.max_image_pixels);
/// An evaluation mask (CV_8UC1, 255 = evaluated). Throws core::InputError naming the file.
cv::Mat load_mask(const std::string& path, cv::Size expected,
                  std::int64_t max_pixels = core::InputLimits{}.max_image_pixels);

struct DisparityErrors {
  int evaluated = 0;     // positions with known ground truth inside the mask
  int scored = 0;        // of those, positions with a disparity
  double density = 0.0;  // scored / evaluated pixels of the mask (for sparse: points per evaluated pixel)
  double bad1 = 0.0, bad2 = 0.0, bad3 = 0.0;  // shares of scored positions with |error| > 1, 2, 3 px
  double median_abs_err_px = 0.0;
  double rms_err_px = 0.0;
};

/// Scores a dense disparity image (NaN unknown) over the pixels of `mask` (255; empty = all) with ground truth.
DisparityErrors evaluate_dense(const cv::Mat& disparity, const cv::Mat& ground_truth, const cv::Mat& mask);

/// Scores points (x, y, disparity) at their nearest pixel.
DisparityErrors evaluate_points(const std::vector<cv::Point3f>& points, const cv::Mat& ground_truth, const cv::Mat& mask);

/// Like with like: a sparse matcher's points and a dense peer scored over the same pixels, the
/// nearest pixels of `points` where `peer_disparity` (NaN unknown) has a disparity too.
struct SamePixelErrors {
  DisparityErrors points;  // the points' own disparities at those pixels
  DisparityErrors peer;    // the peer's disparities at the very same pixels
};
SamePixelErrors evaluate_same_pixels(const std::vector<cv::Point3f>& points, const cv::Mat& peer_disparity,
                                     const cv::Mat& ground_truth, const cv::Mat& mask);

}  // namespace sleipnir::perception
