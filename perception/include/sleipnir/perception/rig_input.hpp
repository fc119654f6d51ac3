#pragma once
// The vehicle's stereo rig from its calibration file, as the stack needs it: the geometry of the
// rectified pair, the camera's mounting, and how one capture becomes that pair.
//   - `rig: mirror_box` (config/rig_mirror_box.yaml): one sensor frame, split into the upper and
//     lower views, unmirrored and transposed (rows are the vertical epipolar lines); with a
//     calibration in the file (mirror_box.hpp), one cv::remap per view built at load takes the raw
//     frame straight to the undistorted, stereoRectify-rectified, transposed pair, and geometry()
//     comes from P1 and P2;
//   - `rig: two_cameras` (written by `sleipnir stereo calibrate`): a left and a right image,
//     remapped by the calibration's rectification.
// `scale` below 1 matches a smaller pair than the sensor gives (the site-visit trials run the
// 1280 x 1024 mirror box at 0.5: dense matching in about a quarter of the time), the geometry
// scaled with it.

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/contour_rig.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

struct MirrorBox;

struct RigOptions {
  std::string file = "config/rig_mirror_box.yaml";
  RigMountParams mount;
  double scale = 1.0;

  static const core::ParamTable<RigOptions>& params();
};

class RigInput {
 public:
  /// Reads the rig file (mirror_box or two_cameras); throws core::InputError naming the file.
  static RigInput load(const RigOptions& options);
  /// The rig of a mirror box in memory (a calibration just made); `options.file` is not read.
  static RigInput from_mirror_box(const MirrorBox& box, const RigOptions& options);
  ~RigInput();
  RigInput(RigInput&&) noexcept;
  RigInput& operator=(RigInput&&) noexcept;

  bool mirror_box() const { return mirror_box_; }
  /// The geometry of the pair rectify() gives (transposed for the mirror box; scaled).
  const RectifiedStereo& geometry() const { return geometry_; }
  bool transposed() const { return mirror_box_; }
  const CameraMount& mount() const { return mount_; }
  /// The capture's size the rig was calibrated for (the sensor frame, or each camera's).
  cv::Size capture_size() const { return capture_size_; }

  /// The rectified pair of one capture: the mirror box's frame (second empty) or a left and right
  /// image, resized by `scale` (area averaging). Throws core::InputError naming `source` for a
  /// capture of the wrong kind or size.
  void rectify(const cv::Mat& image, const cv::Mat& second, cv::Mat& reference, cv::Mat& other,
               const std::string& source) const;

 private:
  RigInput();
  struct Remap;
  bool mirror_box_ = true;
  RectifiedStereo geometry_;
  CameraMount mount_;
  cv::Size capture_size_;
  double scale_ = 1.0;
  std::unique_ptr<Remap> remap_;  // two cameras, or a calibrated mirror box
};

}  // namespace sleipnir::perception
