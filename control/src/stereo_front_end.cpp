#include "sleipnir/control/stereo_front_end.hpp"

#include <utility>

#include "sleipnir/core/error.hpp"

namespace sleipnir::control {

const std::vector<std::pair<std::string, Perception>>& perception_words() {
  static const std::vector<std::pair<std::string, Perception>> words{
      {"dense", Perception::kDense}, {"sparse", Perception::kSparse}, {"none", Perception::kNone}};
  return words;
}

const char* to_string(Perception p) {
  for (const auto& [word, value] : perception_words())
    if (value == p) return word.c_str();
  return "?";
}

Perception parse_perception(const std::string& word, const std::string& source) {
  for (const auto& [w, value] : perception_words())
    if (w == word) return value;
  throw core::InputError(source, "", "'" + word + "' is not dense, sparse or none");
}

std::optional<perception::StereoMethod> stereo_method(Perception p) {
  switch (p) {
    case Perception::kDense: return perception::StereoMethod::kDense;
    case Perception::kSparse: return perception::StereoMethod::kSparse;
    case Perception::kNone: return std::nullopt;
  }
  return std::nullopt;
}

perception::DisparityImage untranspose(const perception::DisparityImage& t) {
  perception::DisparityImage up;
  cv::transpose(t.disparity, up.disparity);
  if (!t.confidence.empty()) cv::transpose(t.confidence, up.confidence);
  up.geometry = t.geometry;
  std::swap(up.geometry.width_px, up.geometry.height_px);
  std::swap(up.geometry.fx_px, up.geometry.fy_px);
  std::swap(up.geometry.cx_px, up.geometry.cy_px);
  up.t_s = t.t_s;
  return up;
}

StereoFrontEnd::StereoFrontEnd(const CameraRig& rig, Perception perception, const perception::StereoOptions& stereo,
                               double black_mean_max)
    : rig_(rig), black_mean_max_(black_mean_max), fovea_(stereo.fovea) {
  if (const auto method = stereo_method(perception)) matcher_ = perception::StereoMatcher::create(*method, stereo);
}

StereoFrontEnd::~StereoFrontEnd() = default;
StereoFrontEnd::StereoFrontEnd(StereoFrontEnd&&) noexcept = default;
StereoFrontEnd& StereoFrontEnd::operator=(StereoFrontEnd&&) noexcept = default;

FrameResult StereoFrontEnd::process(const cv::Mat& left, const cv::Mat& right, double t_s, double speed_mps) {
  FrameResult r;
  r.t_s = t_s;
  r.left = left;
  r.right = right;
  // A frozen or black frame is no frame: the supervisor's camera watchdog ages, nothing is matched.
  r.health = assess_frame(left, last_left_, black_mean_max_);
  if (r.health == FrameHealth::kGood && assess_frame(right, {}, black_mean_max_) == FrameHealth::kBlack) {
    r.health = FrameHealth::kBlack;
  }
  left.copyTo(last_left_);
  if (r.health != FrameHealth::kGood) return r;

  if (!matcher_) return r;
  perception::StereoContext context;
  context.speed_mps = speed_mps;
  context.fovea_px = fovea(speed_mps);
  perception::StereoOutput out;  // its own images: the result outlives this call, on another thread
  matcher_->compute(left, right, rig_.geometry, out, context);
  ++matched_;
  out.disparity.t_s = t_s;
  r.disparity = rig_.transposed ? untranspose(out.disparity) : std::move(out.disparity);
  return r;
}

cv::Rect StereoFrontEnd::fovea(double speed_mps) const {
  if (!matcher_ || matcher_->method() != perception::StereoMethod::kSparse || !fovea_.enabled) return {};
  perception::RectifiedStereo upright = rig_.geometry;
  if (rig_.transposed) {
    std::swap(upright.width_px, upright.height_px);
    std::swap(upright.fx_px, upright.fy_px);
    std::swap(upright.cx_px, upright.cy_px);
  }
  const cv::Rect f = perception::fovea_rect(upright, rig_.mount, speed_mps, fovea_);
  return rig_.transposed ? cv::Rect(f.y, f.x, f.height, f.width) : f;
}

}  // namespace sleipnir::control
