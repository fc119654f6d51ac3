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

StereoFrontEnd::StereoFrontEnd(const CameraRig& rig, Perception perception,
                               const perception::DenseStereoOptions& dense, const perception::SparseStereoOptions& sparse,
                               double black_mean_max)
    : rig_(rig), black_mean_max_(black_mean_max) {
  if (perception == Perception::kDense) dense_ = std::make_unique<perception::DenseStereoMatcher>(dense);
  if (perception == Perception::kSparse) sparse_ = std::make_unique<perception::SparseStereo>(sparse);
}

StereoFrontEnd::~StereoFrontEnd() = default;
StereoFrontEnd::StereoFrontEnd(StereoFrontEnd&&) noexcept = default;
StereoFrontEnd& StereoFrontEnd::operator=(StereoFrontEnd&&) noexcept = default;

FrameResult StereoFrontEnd::process(const cv::Mat& left, const cv::Mat& right, double t_s) {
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

  perception::DisparityImage d;
  if (dense_) {
    dense_->compute(left, right, rig_.geometry, d);
  } else if (sparse_) {
    const auto s = sparse_->compute(left, right, rig_.geometry);
    d = sparse_->rasterize(s, left.cols, left.rows, t_s);
    d.geometry = rig_.geometry;
  } else {
    return r;
  }
  d.t_s = t_s;
  r.disparity = rig_.transposed ? untranspose(d) : std::move(d);
  return r;
}

}  // namespace sleipnir::control
