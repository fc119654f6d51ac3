#pragma once
// Stereo calibration of a two-camera rig from chessboard pairs (OpenCV's calibrateCamera and
// stereoCalibrate), and rectification so that epipolar lines become image rows (or, for a
// vertical baseline, |T.y| > |T.x| as in the mirror box, image columns: OpenCV's stereoRectify
// then aligns the baseline with y and P2(1, 3) carries it).
// Each camera is calibrated alone first (calibrateCamera), then stereoCalibrate refines both
// cameras' intrinsics together with their relative pose (CALIB_USE_INTRINSIC_GUESS): one view's
// focal length a fraction of a percent off, frozen, puts the other camera centimetres along the
// optical axis, and stereoRectify then turns both views by degrees to align with that baseline.

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/perception/camera.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

struct ChessboardOptions {
  int inner_cols = 9;       // inner corners along a row
  int inner_rows = 6;
  double square_m = 0.025;  // side of a square
};

/// A calibrated and rectified rig.
struct StereoRig {
  PinholeCamera left, right;
  cv::Matx33d rotation = cv::Matx33d::eye();  // right camera's orientation relative to the left (x_r = R x_l + T)
  cv::Vec3d translation_m{0, 0, 0};
  cv::Mat rect_left, rect_right, proj_left, proj_right;  // stereoRectify's R1, R2, P1, P2
  RectifiedStereo rectified;

  /// Writes an OpenCV YAML rig file (`rig: two_cameras`, left_/right_ camera blocks, R, T).
  void save(const std::string& path) const;
  /// Reads a rig file and computes the rectification. Throws core::InputError naming file and key.
  static StereoRig load(const std::string& path);
  /// Computes the rectification (R1, R2, P1, P2 and `rectified`) from the calibration.
  void rectify();
  /// True when the baseline is vertical (|T.y| > |T.x|): the rectified pair's disparity is along y.
  bool vertical() const { return std::abs(translation_m[1]) > std::abs(translation_m[0]); }
};

/// What calibrate_stereo measured.
struct CalibrationReport {
  int pairs_found = 0;         // pairs where the board was found in both images
  std::vector<std::string> skipped;  // images where it was not
  double left_rms_px = 0.0;    // single-camera reprojection RMS
  double right_rms_px = 0.0;
  double stereo_rms_px = 0.0;  // stereoCalibrate's RMS over both views
};

/// One capture of the board by both cameras, with the names bad input is reported under.
struct CalibrationView {
  cv::Mat left, right;  // CV_8UC1
  std::string left_source, right_source;
};

/// Calibrates a rig from images in memory (the mirror box's unmirrored halves: left = upper).
/// Throws core::InputError naming the first source when fewer than 3 views show the whole board,
/// or a view whose size differs from the first's. `fix_k3` holds k3 at 0 (CALIB_FIX_K3): for a short
/// view such as the mirror box's W x H/2 halves, where k2 and k3 are not separable and a free k3
/// trades against k2 (the fit is as good, the coefficients are not the lens's).
StereoRig calibrate_stereo_views(const std::vector<CalibrationView>& views, const ChessboardOptions& board,
                                 CalibrationReport& report, bool fix_k3 = false);

/// Calibrates a rig from (left, right) image paths. Throws core::InputError naming an unreadable
/// image, or when fewer than 3 pairs show the whole board.
StereoRig calibrate_stereo(const std::vector<std::pair<std::string, std::string>>& pairs, const ChessboardOptions& board,
                           CalibrationReport& report);

/// Remaps raw images of the rig to the rectified pair.
class Rectifier {
 public:
  explicit Rectifier(const StereoRig& rig);
  void apply(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out, cv::Mat& right_out) const;

 private:
  cv::Mat lx_, ly_, rx_, ry_;
};

}  // namespace sleipnir::perception
