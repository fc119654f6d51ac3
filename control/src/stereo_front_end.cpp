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
  up.geometry = perception::transposed(t.geometry);
  up.t_s = t.t_s;
  return up;
}

StereoFrontEnd::StereoFrontEnd(const CameraRig& rig, Perception perception, const perception::StereoOptions& stereo,
                               double black_mean_max)
    : rig_(rig), black_mean_max_(black_mean_max) {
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
  const perception::StereoContext context =
      perception::stereo_context(*matcher_, rig_.geometry, rig_.transposed, rig_.mount, speed_mps);
  perception::StereoOutput out;  // its own images: the result outlives this call, on another thread
  matcher_->compute(left, right, rig_.geometry, out, context);
  ++matched_;
  out.disparity.t_s = t_s;
  r.disparity = rig_.transposed ? untranspose(out.disparity) : std::move(out.disparity);
  return r;
}

cv::Rect StereoFrontEnd::fovea(double speed_mps) const {
  if (!matcher_) return {};
  return perception::stereo_context(*matcher_, rig_.geometry, rig_.transposed, rig_.mount, speed_mps).fovea_px;
}

perception::RectifiedStereo StereoFrontEnd::output_geometry() const {
  const perception::RectifiedStereo out = matcher_ ? matcher_->output_geometry(rig_.geometry) : rig_.geometry;
  return rig_.transposed ? perception::transposed(out) : out;
}

}  // namespace sleipnir::control
