#pragma once
// The types every stereo producer and consumer agree on: the rectified pair's geometry, the
// camera's mounting on the vehicle, and the disparity image (DESIGN.md: float pixels of the
// reference view, NaN where unknown, Z = f * B / d).
//
// For the mirror box, the rectified pair is the transposed, unmirrored upper (reference, "left")
// and lower ("right") views, so that epipolar lines are image rows for both rigs.

#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace sleipnir::perception {

/// A rectified stereo pair: both views share these intrinsics; epipolar lines are rows;
/// the right camera sits baseline_m along +x of the left (reference) camera.
struct RectifiedStereo {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0;  // focal length along rows (the disparity direction)
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  double baseline_m = 0.0;

  bool operator==(const RectifiedStereo&) const = default;

  /// Depth along the optical axis for disparity d (px); infinity for d <= 0.
  double depth_m(double disparity_px) const {
    return disparity_px > 0.0 ? fx_px * baseline_m / disparity_px : std::numeric_limits<double>::infinity();
  }
  /// Disparity (px) of a point at depth z (m).
  double disparity_px(double depth_m) const { return fx_px * baseline_m / depth_m; }
  /// The 3-D point in the reference camera frame (x right, y down, z forward) for pixel (u, v) and disparity d.
  Eigen::Vector3d point_m(double u_px, double v_px, double disparity_px) const {
    const double z = depth_m(disparity_px);
    return {(u_px - cx_px) * z / fx_px, (v_px - cy_px) * z / fy_px, z};
  }
};

/// The geometry of the transposed pair (the mirror box's pair turned upright, or back).
inline RectifiedStereo transposed(RectifiedStereo g) {
  std::swap(g.width_px, g.height_px);
  std::swap(g.fx_px, g.fy_px);
  std::swap(g.cx_px, g.cy_px);
  return g;
}

/// Where the reference camera sits on the vehicle, in the body frame (x forward, y left, z up,
/// origin on the ground below the rear axle centre).
struct CameraMount {
  double x_m = 1.0;         // forward of the origin
  double y_m = 0.0;         // left of the origin
  double height_m = 1.5;    // above the ground
  double pitch_rad = 0.15;  // optical axis below the horizon (positive looks down)
  double yaw_rad = 0.0;     // optical axis left of body x
  double roll_rad = 0.0;
};

/// A disparity image of the reference view with optional per-pixel confidence.
struct DisparityImage {
  cv::Mat disparity;   // CV_32FC1, pixels, NaN where unknown
  cv::Mat confidence;  // CV_32FC1 in [0, 1], or empty when the matcher gives none
  RectifiedStereo geometry;
  double t_s = 0.0;    // capture time on the stack's clock

  static float unknown() { return std::numeric_limits<float>::quiet_NaN(); }
};

}  // namespace sleipnir::perception
