#include "sleipnir/perception/rig_input.hpp"

#include <algorithm>
#include <cmath>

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
  Rectifier rectifier;
};

RigInput::RigInput() = default;
RigInput::~RigInput() = default;
RigInput::RigInput(RigInput&&) noexcept = default;
RigInput& RigInput::operator=(RigInput&&) noexcept = default;

RigInput RigInput::load(const RigOptions& o) {
  RigOptions::params().validate(o, "perception.rig");
  const std::string path = core::resolve_project_file(o.file).string();
  const std::string kind = std::string(detail::open_rig_storage(path)["rig"]);
  RigInput r;
  r.mount_ = o.mount;
  if (kind == "mirror_box") {
    const MirrorBox box = MirrorBox::load(path);
    r.mirror_box_ = true;
    r.geometry_ = box.rectified();
    r.capture_size_ = {box.frame_width_px, box.frame_height_px};
  } else if (kind == "two_cameras") {
    const StereoRig rig = StereoRig::load(path);
    r.mirror_box_ = false;
    r.geometry_ = rig.rectified;
    r.capture_size_ = {rig.left.width_px, rig.left.height_px};
    r.remap_ = std::make_unique<Remap>(rig);
  } else {
    throw core::InputError(path, "rig", "expected 'rig: mirror_box' or 'rig: two_cameras', not '" + kind + "'");
  }
  r.scale_ = o.scale;
  if (o.scale != 1.0) {
    // Pixel centres: x_scaled + 0.5 = (x + 0.5) * scale.
    auto& g = r.geometry_;
    g.width_px = std::max(16, int(std::lround(g.width_px * o.scale)));
    g.height_px = std::max(16, int(std::lround(g.height_px * o.scale)));
    g.fx_px *= o.scale;
    g.fy_px *= o.scale;
    g.cx_px = (g.cx_px + 0.5) * o.scale - 0.5;
    g.cy_px = (g.cy_px + 0.5) * o.scale - 0.5;
  }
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
    auto pair = split_mirror_frame(image, source);
    reference = std::move(pair.reference);
    other = std::move(pair.other);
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
