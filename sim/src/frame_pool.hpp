#pragma once
// Image buffers for rendered frames, recycled. A 1280 x 1024 frame and its ground truth are about
// 8 MB of fresh memory each time; taken from the system and given back every frame, that memory is
// page-faulted in again each time, which cost the renderer about a sixth of its time. Mats made
// here return their buffer to a pool when the last reference goes, and the next frame of the same
// shape takes it back. Internal to the simulator.

#include <opencv2/core.hpp>

namespace sleipnir::sim::detail {

/// A rows x cols Mat of `type` whose buffer comes from (and returns to) the pool. Thread-safe.
/// The contents are not initialised.
cv::Mat pooled_mat(int rows, int cols, int type);

}  // namespace sleipnir::sim::detail
