#include "sleipnir/perception/rig_input.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/perception/calibration.hpp"
#include "sleipnir/perception/mirror_box.hpp"
#include "rig_file.hpp"

namespace sleipnir::perception {

const core::ParamTable<RigOptions>& RigOptions::params() {
  using O = RigOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(file), "rig calibration (rig: mirror_box or two_cameras), relative to the project")
      .nest(SLEIPNIR_PARAM(mount))
      .add(SLEIPNIR_PARAM(scale), "", 0.1, 1.0, "the rectified pair is resized by this before matching (0.5: the trials' resolution)");
  return t;
}

struct RigInput::Remap {
  explicit Remap(const StereoRig& rig) : rectifier(rig) {}
  /// The calibrated mirror box: maps from the raw frame straight to the transposed rectified pair.
  Remap(const MirrorBox& box) : rectifier(*box.calibration) {
    const StereoRig& rig = *box.calibration;
    const int w = box.frame_width_px, h = box.frame_height_px;
    const cv::Size half(w, h / 2);
    for (int c = 0; c < 2; ++c) {
      const bool upper = c == 0;
      cv::Mat mx, my;  // upright rectified pixel -> unmirrored half-view pixel (undistort + rectify)
      cv::initUndistortRectifyMap(cv::Mat(upper ? rig.left.camera_matrix : rig.right.camera_matrix),
                                  cv::Mat(upper ? rig.left.distortion : rig.right.distortion),
                                  upper ? rig.rect_left : rig.rect_right, upper ? rig.proj_left : rig.proj_right, half,
                                  CV_32FC1, mx, my);
      cv::Mat tx, ty;  // transposed: rows are the vertical epipolar lines
      cv::transpose(mx, tx);
      cv::transpose(my, ty);
      // Unmirror: upper (x, y) is frame (W-1-x, y); lower (x, y) is frame (W-1-x, H-1-y).
      tx = float(w - 1) - tx;
      if (!upper) ty = float(h - 1) - ty;
      frame_x[c] = tx;
      frame_y[c] = ty;
    }
  }
  Rectifier rectifier;  // two cameras
  cv::Mat frame_x[2], frame_y[2];  // mirror box: [0] reference (upper), [1] other (lower)
};

RigInput::RigInput() = default;
RigInput::~RigInput() = default;
RigInput::RigInput(RigInput&&) noexcept = default;
RigInput& RigInput::operator=(RigInput&&) noexcept = default;

namespace {

// Pixel centres: x_scaled + 0.5 = (x + 0.5) * scale.
void scale_geometry(RectifiedStereo& g, double scale) {
  if (scale == 1.0) return;
  g.width_px = std::max(16, int(std::lround(g.width_px * scale)));
  g.height_px = std::max(16, int(std::lround(g.height_px * scale)));
  g.fx_px *= scale;
  g.fy_px *= scale;
  g.cx_px = (g.cx_px + 0.5) * scale - 0.5;
  g.cy_px = (g.cy_px + 0.5) * scale - 0.5;
}

}  // namespace

RigInput RigInput::from_mirror_box(const MirrorBox& box, const RigOptions& o) {
  RigOptions::params().validate(o, "perception.rig");
  RigInput r;
  r.mount_ = o.mount;
  r.mirror_box_ = true;
  r.geometry_ = box.rectified();
  r.capture_size_ = {box.frame_width_px, box.frame_height_px};
  if (box.calibration) r.remap_ = std::make_unique<Remap>(box);
  r.scale_ = o.scale;
  scale_geometry(r.geometry_, o.scale);
  return r;
}

RigInput RigInput::load(const RigOptions& o) {
  RigOptions::params().validate(o, "perception.rig");
  const std::string path = core::resolve_project_file(o.file).string();
  const std::string kind = std::string(detail::open_rig_storage(path)["rig"]);
  if (kind == "mirror_box") return from_mirror_box(MirrorBox::load(path), o);
  if (kind != "two_cameras")
    throw core::InputError(path, "rig", "expected 'rig: mirror_box' or 'rig: two_cameras', not '" + kind + "'");
  RigInput r;
  r.mount_ = o.mount;
  const StereoRig rig = StereoRig::load(path);
  r.mirror_box_ = false;
  r.geometry_ = rig.rectified;
  r.capture_size_ = {rig.left.width_px, rig.left.height_px};
  r.remap_ = std::make_unique<Remap>(rig);
  r.scale_ = o.scale;
  scale_geometry(r.geometry_, o.scale);
  return r;
}

void RigInput::rectify(const cv::Mat& image, const cv::Mat& second, cv::Mat& reference, cv::Mat& other,
                       const std::string& source) const {
  if (image.size() != capture_size_ || (!second.empty() && second.size() != capture_size_)) {
    throw core::InputError(source, "", "a " + std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                                           " capture, but the rig is calibrated for " + std::to_string(capture_size_.width) +
                                           " x " + std::to_string(capture_size_.height));
  }
  if (mirror_box_) {
    if (!second.empty()) throw core::InputError(source, "", "the mirror box gives one frame, not a pair");
    if (remap_) {  // calibrated: unmirror, undistort, rectify and transpose in one remap per view
      cv::remap(image, reference, remap_->frame_x[0], remap_->frame_y[0], cv::INTER_LINEAR, cv::BORDER_CONSTANT);
      cv::remap(image, other, remap_->frame_x[1], remap_->frame_y[1], cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    } else {
      auto pair = split_mirror_frame(image, source);
      reference = std::move(pair.reference);
      other = std::move(pair.other);
    }
  } else {
    if (second.empty()) throw core::InputError(source, "", "a two-camera rig needs a left and a right image");
    remap_->rectifier.apply(image, second, reference, other);
  }
  if (scale_ != 1.0) {
    const cv::Size size(geometry_.width_px, geometry_.height_px);
    cv::resize(reference, reference, size, 0.0, 0.0, cv::INTER_AREA);
    cv::resize(other, other, size, 0.0, 0.0, cv::INTER_AREA);
  }
}

}  // namespace sleipnir::perception
