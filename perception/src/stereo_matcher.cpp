#include "sleipnir/perception/stereo_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"

namespace sleipnir::perception {

namespace {

constexpr const char* kSource = "stereo";

std::string size_of(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows) + " (" + std::to_string(m.channels()) + " channel" +
         (m.channels() == 1 ? "" : "s") + ")";
}

// Marti's dense area correlation; with detail enabled, coarse everywhere and at the full
// resolution in the caller's fovea.
class DenseMatcher final : public StereoMatcher {
 public:
  DenseMatcher(const DenseStereoOptions& o, const DenseDetailOptions& detail) : matcher_(o) {
    if (detail.enabled) {
      detail_ = std::make_unique<DenseDetailStereo>(o, detail);
      band_ = detail.band;
    }
  }
  void compute(const cv::Mat& left, const cv::Mat& right, const RectifiedStereo& geometry, StereoOutput& out,
               const StereoContext& context) override {
    check_stereo_pair(left, right, max_disparity_px(), kSource);
    out.sparse = {};
    if (!detail_) {
      out.matched = matcher_.compute(left, right, geometry, out.disparity).valid;
      return;
    }
    detail_->compute(left, right, geometry, context.fovea_px, context.fovea_min_depth_m, context.fovea_max_depth_m,
                     out.disparity);
    out.matched = cv::countNonZero(out.disparity.disparity == out.disparity.disparity);  // NaN != NaN
  }
  StereoMethod method() const override { return StereoMethod::kDense; }
  int max_disparity_px() const override {
    return matcher_.options().min_disparity_px + matcher_.options().num_disparities - 1;
  }
  RectifiedStereo output_geometry(const RectifiedStereo& input) const override {
    return detail_ ? detail_->output_geometry(input) : input;
  }
  const FoveaBand* fovea_band() const override { return detail_ ? &band_ : nullptr; }

 private:
  DenseStereoMatcher matcher_;
  std::unique_ptr<DenseDetailStereo> detail_;
  FoveaBand band_;
};

// Folsom's sparse non-pixel stereo, rasterised for the range-image consumers; with a fovea from
// the caller (and fovea.enabled) its detail follows the speed.
class SparseMatcher final : public StereoMatcher {
 public:
  SparseMatcher(const SparseStereoOptions& sparse, const FoveaOptions& fovea) : uniform_(sparse), fovea_(fovea) {
    if (fovea.enabled) variable_ = std::make_unique<VariableDetailStereo>(sparse, fovea);
  }
  void compute(const cv::Mat& left, const cv::Mat& right, const RectifiedStereo& geometry, StereoOutput& out,
               const StereoContext& context) override {
    check_stereo_pair(left, right, max_disparity_px(), kSource);
    if (variable_ && !context.fovea_px.empty()) {
      out.sparse = variable_->compute(left, right, geometry, context.fovea_px, context.speed_mps);
    } else {
      out.sparse = uniform_.compute(left, right, geometry);
    }
    out.disparity = uniform_.rasterize(out.sparse, left.cols, left.rows);
    out.disparity.geometry = geometry;
    out.matched = int(out.sparse.matches.size());
  }
  StereoMethod method() const override { return StereoMethod::kSparse; }
  int max_disparity_px() const override { return int(std::ceil(uniform_.options().matching.max_disparity_px)); }
  const FoveaBand* fovea_band() const override { return variable_ ? &fovea_.band : nullptr; }

 private:
  SparseStereo uniform_;
  FoveaOptions fovea_;
  std::unique_ptr<VariableDetailStereo> variable_;
};

// OpenCV's StereoBM and StereoSGBM, the peers (their 16ths of a pixel to float, invalid to NaN).
class OpenCvMatcher final : public StereoMatcher {
 public:
  OpenCvMatcher(StereoMethod method, const OpenCvStereoOptions& o) : method_(method), options_(o) {
    OpenCvStereoOptions::params().validate(o, "opencv stereo options");
    if (o.bm_block_px % 2 == 0 || o.sgbm_block_px % 2 == 0)
      throw core::InputError("opencv stereo options", method == StereoMethod::kBm ? "bm_block_px" : "sgbm_block_px",
                             "must be odd");
    const int nd = o.rounded_disparities();
    if (method == StereoMethod::kBm) {
      matcher_ = cv::StereoBM::create(nd, o.bm_block_px);
    } else {
      matcher_ = cv::StereoSGBM::create(0, nd, o.sgbm_block_px, o.sgbm_p1, o.sgbm_p2, 0, 0, o.sgbm_uniqueness_pct, 0, 0,
                                        cv::StereoSGBM::MODE_SGBM_3WAY);
    }
  }
  void compute(const cv::Mat& left_in, const cv::Mat& right_in, const RectifiedStereo& geometry, StereoOutput& out,
               const StereoContext&) override {
    check_stereo_pair(left_in, right_in, max_disparity_px(), kSource);
    // OpenCV refuses (or, inside SGBM's buffers, aborts on) images smaller than its block.
    const int block = method_ == StereoMethod::kBm ? options_.bm_block_px : options_.sgbm_block_px;
    if (left_in.rows < block || left_in.cols < block)
      throw core::InputError(kSource, "left", "image " + size_of(left_in) + " is smaller than the " +
                                                  std::to_string(block) + " px block");
    cv::Mat left = left_in, right = right_in;
    if (method_ == StereoMethod::kBm && left.channels() == 3) {  // StereoBM takes grey images only
      cv::cvtColor(left_in, left, cv::COLOR_BGR2GRAY);
      cv::cvtColor(right_in, right, cv::COLOR_BGR2GRAY);
    }
    matcher_->compute(left, right, raw_);
    raw_.convertTo(out.disparity.disparity, CV_32F, 1.0 / 16.0);
    out.disparity.disparity.setTo(DisparityImage::unknown(), raw_ < 0);
    out.disparity.confidence.release();
    out.disparity.geometry = geometry;
    out.matched = cv::countNonZero(raw_ >= 0);
    out.sparse = {};
  }
  StereoMethod method() const override { return method_; }
  int max_disparity_px() const override { return options_.rounded_disparities() - 1; }

 private:
  StereoMethod method_;
  OpenCvStereoOptions options_;
  cv::Ptr<cv::StereoMatcher> matcher_;
  cv::Mat raw_;
};

}  // namespace

const core::ParamTable<OpenCvStereoOptions>& OpenCvStereoOptions::params() {
  using O = OpenCvStereoOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(num_disparities), "", 1, 1024, "disparities searched (rounded up to 16s)")
          .add(SLEIPNIR_PARAM(bm_block_px), "px", 5, 255, "StereoBM's block side (odd)")
          .add(SLEIPNIR_PARAM(sgbm_block_px), "px", 1, 255, "StereoSGBM's block side (odd)")
          .add(SLEIPNIR_PARAM(sgbm_p1), "", 0, 100000, "StereoSGBM's penalty for a disparity change of 1")
          .add(SLEIPNIR_PARAM(sgbm_p2), "", 0, 100000, "StereoSGBM's penalty for a larger change")
          .add(SLEIPNIR_PARAM(sgbm_uniqueness_pct), "%", 0, 100, "StereoSGBM's uniqueness margin");
  return t;
}

const std::vector<std::pair<std::string, StereoMethod>>& stereo_method_words() {
  static const std::vector<std::pair<std::string, StereoMethod>> words{{"dense", StereoMethod::kDense},
                                                                      {"sparse", StereoMethod::kSparse},
                                                                      {"bm", StereoMethod::kBm},
                                                                      {"sgbm", StereoMethod::kSgbm}};
  return words;
}

const char* to_string(StereoMethod m) {
  for (const auto& [word, value] : stereo_method_words())
    if (value == m) return word.c_str();
  return "?";
}

StereoMethod parse_stereo_method(const std::string& word, const std::string& source) {
  for (const auto& [w, value] : stereo_method_words())
    if (w == word) return value;
  throw core::InputError(source, "", "'" + word + "' is not dense, sparse, bm or sgbm");
}

std::unique_ptr<StereoMatcher> StereoMatcher::create(StereoMethod method, const StereoOptions& o) {
  switch (method) {
    case StereoMethod::kDense: return std::make_unique<DenseMatcher>(o.dense, o.dense_detail);
    case StereoMethod::kSparse: return std::make_unique<SparseMatcher>(o.sparse, o.fovea);
    case StereoMethod::kBm:
    case StereoMethod::kSgbm: return std::make_unique<OpenCvMatcher>(method, o.opencv);
  }
  return nullptr;
}

std::unique_ptr<StereoMatcher> StereoMatcher::create(const std::string& method, const StereoOptions& o,
                                                     const std::string& source) {
  return create(parse_stereo_method(method, source), o);
}

StereoContext stereo_context(const StereoMatcher& matcher, const RectifiedStereo& geometry, bool is_transposed,
                             const CameraMount& mount, double speed_mps) {
  StereoContext c;
  c.speed_mps = speed_mps;
  const FoveaBand* band = matcher.fovea_band();
  if (!band) return c;
  const FoveaView v = fovea_view(is_transposed ? transposed(geometry) : geometry, mount, speed_mps, *band);
  const cv::Rect& r = v.rect_px;
  c.fovea_px = is_transposed ? cv::Rect(r.y, r.x, r.height, r.width) : r;
  c.fovea_min_depth_m = v.min_depth_m;
  c.fovea_max_depth_m = v.max_depth_m;
  return c;
}

void check_stereo_pair(const cv::Mat& left, const cv::Mat& right, int max_disparity_px, const std::string& src) {
  if (left.empty()) throw core::InputError(src, "left", "empty image");
  if (right.empty()) throw core::InputError(src, "right", "empty image");
  for (const cv::Mat* m : {&left, &right}) {
    if (m->depth() != CV_8U || (m->channels() != 1 && m->channels() != 3))
      throw core::InputError(src, m == &left ? "left" : "right",
                             "expected an 8-bit grey or BGR image, got " + std::to_string(m->channels()) +
                                 " channel(s) of depth " + std::to_string(m->depth()));
  }
  if (left.size() != right.size() || left.type() != right.type())
    throw core::InputError(src, "right", "image " + size_of(right) + " differs from the left's " + size_of(left));
  if (max_disparity_px >= left.cols)
    throw core::InputError(src, "max_disparity",
                           "a disparity range up to " + std::to_string(max_disparity_px) + " px does not fit an image " +
                               std::to_string(left.cols) + " px wide");
}

}  // namespace sleipnir::perception
