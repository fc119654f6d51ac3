#pragma once
// Is a camera frame fit to steer by? A frame identical to the one before it is frozen (a live
// sensor's noise makes two exposures differ even of a still scene), and a frame whose mean grey
// level is at or below a floor is black (a covered lens, a dead sensor, a lost video link).
// Either counts as no frame for the supervisor's camera watchdog.

#include <opencv2/core.hpp>

#include "sleipnir/control/supervisor.hpp"

namespace sleipnir::control {

/// The health of `frame` (8-bit grey) given the frame before it (empty for the first).
/// `black_mean_max`: SupervisorOptions::black_mean_max.
FrameHealth assess_frame(const cv::Mat& frame, const cv::Mat& previous, double black_mean_max);

}  // namespace sleipnir::control
