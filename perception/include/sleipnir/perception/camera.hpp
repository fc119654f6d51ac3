#pragma once
// A pinhole camera with lens distortion in OpenCV's model (k1, k2, p1, p2, k3), read from and
// written to OpenCV's calibration YAML (camera_matrix, distortion_coefficients, image_width/height).

#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace sleipnir::perception {

struct PinholeCamera {
  int width_px = 0;
  int height_px = 0;
  cv::Matx33d camera_matrix = cv::Matx33d::eye();           // [fx 0 cx; 0 fy cy; 0 0 1], px
  cv::Vec<double, 5> distortion = cv::Vec<double, 5>::all(0.0);  // k1 k2 p1 p2 k3

  double fx_px() const { return camera_matrix(0, 0); }
  double fy_px() const { return camera_matrix(1, 1); }
  double cx_px() const { return camera_matrix(0, 2); }
  double cy_px() const { return camera_matrix(1, 2); }

  /// The distorted pixel of a point in the camera frame (x right, y down, z forward, z > 0).
  cv::Point2d project(const Eigen::Vector3d& point_m) const;
  /// The unit-depth ray (x/z, y/z) of a distorted pixel (undistorted iteratively by OpenCV).
  cv::Point2d normalised(const cv::Point2d& pixel) const;

  /// Reads `camera_matrix` and `distortion_coefficients` (plus image_width/height) under an
  /// optional key prefix ("left_" for rig files). Throws core::InputError naming file and key.
  static PinholeCamera load(const std::string& path, const std::string& prefix = "");
  static PinholeCamera read(const cv::FileStorage& fs, const std::string& path, const std::string& prefix);
  void write(cv::FileStorage& fs, const std::string& prefix) const;
};

}  // namespace sleipnir::perception
