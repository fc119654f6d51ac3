#pragma once
// The image half of the autopilot's camera path: a stereo pair checked (frozen, black), matched
// (dense or sparse stereo, through perception::StereoMatcher; the sparse matcher's fovea follows
// the vehicle's speed) and turned upright. It needs only the images and the rig, no pose, so
// the vehicle runs it on its camera thread while the control loop keeps its rate, and hands the
// result to Autopilot::on_frame. In simulation and replay Autopilot::on_stereo_pair runs both
// halves in one call.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/control/frame_health.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"
#include "sleipnir/perception/stereo_matcher.hpp"

namespace sleipnir::control {

/// The stereo rig as perception sees it. For the mirror box the pair arrives transposed (rows are
/// the vertical epipolar lines); `transposed` says so, and the contour map then works in the
/// upright upper view, where the mount is described.
struct CameraRig {
  perception::RectifiedStereo geometry;  // of the pair as it arrives
  perception::CameraMount mount;
  bool transposed = false;
};

/// Which stereo matcher feeds the obstacle pipeline: Marti's dense area correlation, Folsom's
/// sparse non-pixel stereo, or none (no camera: the corridor alone).
enum class Perception : std::uint8_t { kDense, kSparse, kNone };
/// The words a configuration and a command line use: "dense", "sparse", "none".
const std::vector<std::pair<std::string, Perception>>& perception_words();
const char* to_string(Perception p);
/// Throws core::InputError naming `source` for a word that is not one of perception_words().
Perception parse_perception(const std::string& word, const std::string& source);
/// The matcher a perception runs: dense or sparse; none for Perception::kNone.
std::optional<perception::StereoMethod> stereo_method(Perception p);

/// What one stereo pair gave.
struct FrameResult {
  double t_s = 0.0;                                        // capture time on the stack's clock
  FrameHealth health = FrameHealth::kGood;                 // frozen or black frames are not matched
  std::optional<perception::DisparityImage> disparity;    // upright reference view; empty unless matched
  cv::Mat left, right;  // the rectified pair it checked (the caller's images, shared, not copied)
};

class StereoFrontEnd {
 public:
  /// With Perception::kNone every frame is only checked. Throws core::InputError for bad options.
  StereoFrontEnd(const CameraRig& rig, Perception perception, const perception::StereoOptions& stereo,
                 double black_mean_max);
  ~StereoFrontEnd();
  StereoFrontEnd(StereoFrontEnd&&) noexcept;
  StereoFrontEnd& operator=(StereoFrontEnd&&) noexcept;

  /// Checks and matches a rectified pair captured at t_s with the vehicle at `speed_mps` (the
  /// fovea's place and detail). Not safe to call from two threads at once; safe beside any
  /// Autopilot call (it shares nothing with the autopilot).
  FrameResult process(const cv::Mat& left, const cv::Mat& right, double t_s, double speed_mps = 0.0);

  /// The fovea at this speed in the pair's pixels (transposed for the mirror box); empty when the
  /// matcher has none (the sparse matcher's perception.fovea, the dense matcher's
  /// perception.dense_detail, when enabled).
  cv::Rect fovea(double speed_mps) const;
  /// The geometry of the upright disparity images process() gives (the dense detail's is coarser
  /// than the pair's).
  perception::RectifiedStereo output_geometry() const;
  /// Frames matched so far.
  std::uint64_t frames_matched() const { return matched_; }

 private:
  CameraRig rig_;
  double black_mean_max_;
  cv::Mat last_left_;  // the previous frame, to tell a frozen camera
  std::unique_ptr<perception::StereoMatcher> matcher_;
  std::uint64_t matched_ = 0;
};

/// The upright view of a transposed disparity image (the mirror box's), with its geometry.
perception::DisparityImage untranspose(const perception::DisparityImage& transposed);

}  // namespace sleipnir::control
