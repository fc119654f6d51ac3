#include "sleipnir/control/frame_health.hpp"

namespace sleipnir::control {

FrameHealth assess_frame(const cv::Mat& frame, const cv::Mat& previous, double black_mean_max) {
  if (frame.empty() || cv::mean(frame)[0] <= black_mean_max) return FrameHealth::kBlack;
  if (!previous.empty() && previous.size() == frame.size() && previous.type() == frame.type() &&
      cv::norm(frame, previous, cv::NORM_INF) == 0.0) {
    return FrameHealth::kFrozen;
  }
  return FrameHealth::kGood;
}

}  // namespace sleipnir::control
