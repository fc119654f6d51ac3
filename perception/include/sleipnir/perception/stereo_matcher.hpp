#pragma once
// One interface for every stereo matcher the stack can run, chosen by name (OpenCV's
// cv::StereoMatcher and its create() are the model): Marti's dense area correlation ("dense",
// dense_stereo.hpp), Folsom's sparse non-pixel stereo ("sparse", sparse_stereo.hpp, with the
// speed-adaptive fovea of sparse_detail.hpp when the caller gives one), and OpenCV's StereoBM and
// StereoSGBM as peers ("bm", "sgbm", opencv_stereo.hpp). The command line, the camera front end,
// Table 2 and the benchmarks all match through it.
//
// Every matcher checks its input once, at the top of compute(): both images present, of the same
// size and type, 8-bit grey or BGR, wider than the disparity range. Bad input is a
// core::InputError naming the image ("left", "right") or the range ("max_disparity").

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/dense_detail.hpp"
#include "sleipnir/perception/dense_stereo.hpp"
#include "sleipnir/perception/opencv_stereo.hpp"
#include "sleipnir/perception/sparse_detail.hpp"
#include "sleipnir/perception/sparse_stereo.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

enum class StereoMethod : std::uint8_t { kDense, kSparse, kBm, kSgbm };
/// "dense", "sparse", "bm", "sgbm".
const std::vector<std::pair<std::string, StereoMethod>>& stereo_method_words();
const char* to_string(StereoMethod m);
/// Throws core::InputError naming `source` for a word that is not one of stereo_method_words().
StereoMethod parse_stereo_method(const std::string& word, const std::string& source);

/// The options of every matcher; a matcher reads its own.
struct StereoOptions {
  DenseStereoOptions dense;
  DenseDetailOptions dense_detail;  // the dense matcher's speed-adaptive detail (coarse everywhere, fine in the fovea)
  SparseStereoOptions sparse;
  FoveaOptions fovea;          // the sparse matcher's speed-adaptive detail (used when enabled and given a pose)
  OpenCvStereoOptions opencv;  // bm, sgbm
};

/// What the caller knows of the moment: the vehicle's speed and where a collision is possible
/// (the fovea, in the pair's pixels, and the depths it spans; empty: match the whole image alike).
struct StereoContext {
  double speed_mps = 0.0;
  cv::Rect fovea_px;
  double fovea_min_depth_m = 0.0, fovea_max_depth_m = 0.0;  // the dense detail's fine search
};

/// One pair's result.
struct StereoOutput {
  DisparityImage disparity;  // the reference view, px, NaN unknown (sparse: its points rasterised)
  int matched = 0;           // pixels (dense matchers) or points (sparse) with a disparity
  SparseStereoResult sparse; // the sparse matcher's points and polylines; empty for the others
};

class StereoMatcher {
 public:
  virtual ~StereoMatcher() = default;

  /// Matches a rectified pair (8-bit grey or BGR, same size): the disparity of the left view and,
  /// for the sparse matcher, its points. Throws core::InputError (source "stereo") for bad input.
  virtual void compute(const cv::Mat& left, const cv::Mat& right, const RectifiedStereo& geometry, StereoOutput& out,
                       const StereoContext& context = {}) = 0;

  virtual StereoMethod method() const = 0;
  /// The geometry of the disparity image compute() gives for a pair of `input` geometry: the same,
  /// except for dense stereo with detail (dense_detail.hpp), whose output is at its coarse resolution.
  virtual RectifiedStereo output_geometry(const RectifiedStereo& input) const { return input; }
  /// Whether compute() uses a fovea from the context (the sparse matcher's or the dense detail's),
  /// and where it lies.
  virtual const FoveaBand* fovea_band() const { return nullptr; }
  /// The largest disparity searched, px (the image must be wider).
  virtual int max_disparity_px() const = 0;

  /// The matcher of `method` with its options from `options`. Throws core::InputError for invalid options.
  static std::unique_ptr<StereoMatcher> create(StereoMethod method, const StereoOptions& options = {});
  /// By word: "dense", "sparse", "bm" or "sgbm"; throws core::InputError naming `source` otherwise.
  static std::unique_ptr<StereoMatcher> create(const std::string& method, const StereoOptions& options = {},
                                               const std::string& source = "stereo method");
};

/// The context of a pair of `geometry` (the pair as it arrives; `transposed` for the mirror box,
/// whose fovea is found in the upright view) from a camera at `mount`, the vehicle at `speed_mps`:
/// the fovea and its depths when `matcher` takes one (fovea_band()), else the speed alone.
StereoContext stereo_context(const StereoMatcher& matcher, const RectifiedStereo& geometry, bool transposed,
                             const CameraMount& mount, double speed_mps);

/// The checks every matcher makes: both images non-empty, of one size and type, 8-bit with 1 or 3
/// channels, wider than `max_disparity_px`. Throws core::InputError naming `source` and the culprit.
void check_stereo_pair(const cv::Mat& left, const cv::Mat& right, int max_disparity_px, const std::string& source);

}  // namespace sleipnir::perception
