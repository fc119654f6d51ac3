#pragma once
// The mirror box (Folsom 2007, section I.C): one camera and mirrors give a virtual stereo pair in
// one frame. Convention shared with the renderer: a W x H mono frame; rows [0, H/2) hold the upper
// virtual camera's view, rows [H/2, H) the lower one's; both are mirrored left to right and the
// lower one is also upside down. The virtual cameras share intrinsics (per half, in unmirrored
// pixels), have parallel optical axes and sit a baseline apart vertically, upper above lower, so
// a scene point has y_upper >= y_lower and the vertical disparity d = y_upper - y_lower >= 0.
// The rectified pair is the transpose of each unmirrored view: reference ("left") = transposed
// upper, "right" = transposed lower; then d = x_left - x_right along rows and Z = f * B / d.
//
// A rig file may carry a calibration of the two unmirrored half-views as OpenCV's stereo
// calibration gives it (`sleipnir stereo calibrate --mirror-box`): upper_ and lower_ camera
// blocks (camera_matrix, distortion_coefficients, image size W x H/2), and R, T of the lower view
// relative to the upper (x_lower = R x_upper + T, T about (0, -B, 0)). The rectified pair is then
// stereoRectify's (vertical baseline: disparity along the half-view's y), transposed. Without one,
// the nominal ideal rig above (parallel, undistorted, principal point as given).

#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sleipnir/perception/calibration.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

/// The unmirrored views of a frame (W x H/2 each, upright, not transposed).
struct MirrorViews {
  cv::Mat upper, lower;
};

/// The rectified, transposed pair of a frame (H/2 x W each: rows are the epipolar lines).
struct MirrorPair {
  cv::Mat reference;  // transposed upper view
  cv::Mat other;      // transposed lower view
};

/// Splits a frame into its two views and undoes the mirrors. Throws core::InputError naming
/// `source` when the frame is empty or its height is odd.
MirrorViews unmirror_frame(const cv::Mat& frame, const std::string& source = "mirror-box frame");
/// Splits, unmirrors and transposes: the pair for the row-wise matcher.
MirrorPair split_mirror_frame(const cv::Mat& frame, const std::string& source = "mirror-box frame");
/// The inverse of unmirror_frame: the frame the mirror box records for two upright views of the same size.
cv::Mat compose_mirror_frame(const cv::Mat& upper, const cv::Mat& lower);

/// The mirror box's virtual cameras.
struct MirrorBox {
  int frame_width_px = 1280;
  int frame_height_px = 1024;
  double fx_px = 1000.0;  // per half, unmirrored pixels
  double fy_px = 1000.0;
  double cx_px = 640.0;
  double cy_px = 256.0;
  double baseline_m = 0.3;  // upper camera above the lower
  /// The calibrated half-views (left = upper, right = lower, rectified), when the file has one.
  std::optional<StereoRig> calibration;

  /// The geometry of the transposed pair (rows = the vertical epipolar lines).
  RectifiedStereo rectified() const;
  /// A point of the transposed reference frame (x' down, y' right, z forward) in the upper
  /// camera's frame (x right, y down, z forward).
  static Eigen::Vector3d to_camera(const Eigen::Vector3d& transposed) { return {transposed.y(), transposed.x(), transposed.z()}; }
  /// Reads an OpenCV FileStorage YAML rig (`rig: mirror_box`, with or without the calibration
  /// blocks); throws core::InputError naming the file and key (a calibration's half-view size
  /// must be frame_width x frame_height / 2, its baseline vertical).
  static MirrorBox load(const std::string& path);
  /// The rig file's text (doubles to the last bit: load() gives back the very same rig).
  std::string to_yaml() const;
  /// Writes to_yaml() to `path`; throws core::IoError naming it when it cannot.
  void save(const std::string& path) const;
};

}  // namespace sleipnir::perception
