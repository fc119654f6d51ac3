#pragma once
// The vehicle's stereo camera in simulation: a CPU ray caster that renders a World from a vehicle
// pose, as the camera at its mount would see it, with exposure and sensor noise, and gives the
// ground truth a perception test needs (disparity of the reference view, each obstacle's image box).
//
// Two layouts:
//  - "pair": two cameras, the right one baseline_m to the right (+x of the camera) of the left
//    (reference) one; each image is width_px x height_px.
//  - "mirror_box": the paper's single camera behind a mirror box (Folsom 2007, sec. I): one
//    width_px x height_px frame (1280 x 1024). Rows [0, H/2) hold the upper virtual camera's view,
//    rows [H/2, H) the lower one's. Both are mirrored left-to-right; the lower one is also upside
//    down. Unmirrored: upper = flip left-right of the top half; lower = flip left-right and
//    top-bottom of the bottom half. The virtual cameras share intrinsics (per half, W x H/2, in
//    unmirrored pixels), have parallel optical axes and sit baseline_m apart vertically, upper
//    above lower, so y_upper >= y_lower and the vertical disparity d = y_upper - y_lower >= 0.
//    The rectified pair for a row-wise matcher is the transpose of each unmirrored view:
//    reference ("left") = transposed upper, "right" = transposed lower (H/2 wide, W tall); d =
//    x_left - x_right along rows, Z = f * B / d. The ground-truth disparity and the obstacle boxes
//    are given in that transposed reference view's pixels.
//
// The mount (perception::CameraMount) places the reference camera (the left one, or the upper
// virtual camera) in the body frame. Pixel centres are at integer coordinates, the principal
// point at the image centre. Noise is counter-based: a frame depends only on the world, the pose,
// the options (seed included) and the frame index, not on the thread count.
//
// Optics (mirror box only, `optics`, see mirror_box_optics.hpp): the raw `frame` may carry a lens
// distortion and a mirror misalignment per virtual camera. Each half of the frame is then the
// ideal view, rendered with a margin so that no sample falls outside it (no black border), warped
// by one precomputed cv::remap (bilinear) and mirrored in as before. `left`, `right`, `truth`,
// `labels` and the boxes stay the IDEAL rectified views: they are the ground truth, what a perfect
// calibration and rectification of `frame` would give. With all optics zero the frame and the
// views are byte for byte those of a renderer without optics (no margin, no warp).

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"
#include "sleipnir/sim/mirror_box_optics.hpp"
#include "sleipnir/sim/world.hpp"

namespace sleipnir::sim {

/// The reference camera's mounting with its parameter table (fields of perception::CameraMount).
struct MountOptions : perception::CameraMount {
  static const core::ParamTable<MountOptions>& params();
};

struct StereoCameraOptions {
  std::string layout = "mirror_box";
  int width_px = 1280;
  int height_px = 1024;
  double focal_px = 1100.0;
  double baseline_m = 0.30;
  MountOptions mount;
  double exposure_ev = 0.0;
  double exposure_target_dn = 110.0;
  double read_noise_dn = 1.0;
  double full_well_e = 9000.0;
  int seed = 1;
  int threads = 1;
  MirrorBoxOptics optics;  // lens distortion and mirror errors of the raw frame (mirror box only)

  static const core::ParamTable<StereoCameraOptions>& params();
};

/// Where one obstacle appears in the reference view this frame.
struct ObstacleImageBox {
  int obstacle = -1;        // index into World::obstacles()
  cv::Rect box_px;          // bounding box of its visible pixels (reference view; transposed for the mirror box)
  int visible_px = 0;       // how many reference pixels see it
  double range_m = 0.0;     // horizontal distance from the reference camera to the obstacle's axis
  double median_depth_m = 0.0;  // median true depth Z of its visible pixels
};

struct StereoFrame {
  cv::Mat frame;         // mirror box: the raw sensor frame (CV_8UC1, W x H); pair: empty
  cv::Mat left, right;   // the rectified pair (CV_8UC1): reference and other view
  perception::DisparityImage truth;  // disparity of `left`, px, NaN for the sky
  cv::Mat labels;        // CV_32SC1 beside `left`: obstacle index, RaySample::kGround or kSky
  std::vector<ObstacleImageBox> boxes;  // visible obstacles only
  VehiclePose pose;      // the settled pose that was rendered
  std::uint64_t frame_index = 0;
};

class StereoRenderer {
 public:
  /// Throws core::InputError ("camera: ...") for invalid options.
  explicit StereoRenderer(StereoCameraOptions options);

  const StereoCameraOptions& options() const { return opt_; }
  /// The ideal view's margin the optics need on each side (0 without optics).
  int optics_margin_px() const { return warp_.margin_px; }
  bool mirror_box() const { return mirror_; }
  /// Geometry of the rectified pair (`left`, `right`, `truth`): transposed views for the mirror box.
  perception::RectifiedStereo geometry() const;

  /// Renders the world from `pose` (height, pitch, roll from World::settle when `settle` is true).
  /// `frame_index` selects the noise; `t_s` stamps the disparity image. Never throws: a non-finite
  /// pose renders as sky (all-NaN disparity, no boxes).
  StereoFrame render(const World& world, const VehiclePose& pose, double t_s = 0.0, std::uint64_t frame_index = 0,
                     bool settle = true) const;

 private:
  struct View;
  struct ViewTargets;
  struct BoxStats;
  void render_view(const World& world, const View& view, ViewTargets& targets, std::uint64_t noise_key) const;

  StereoCameraOptions opt_;
  bool mirror_ = true;
  int view_w_ = 0, view_h_ = 0;  // each unmirrored view
  bool optics_ = false;          // the raw frame is warped (mirror box with non-zero optics)
  OpticsWarp warp_;
  std::array<cv::Mat, 2> frame_map_x_, frame_map_y_;  // warp_'s maps mirrored as the frame's halves are
};

}  // namespace sleipnir::sim
