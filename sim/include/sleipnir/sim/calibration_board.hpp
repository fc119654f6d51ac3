#pragma once
// Chessboard frames for calibrating the simulated mirror box: a planar board seen by both virtual
// cameras through the same optics as StereoRenderer's raw frame (mirror_box_optics.hpp), composed
// into one raw mirror-box frame, so a calibration sees frames made by the same camera model.
//
// The board: inner corners cols x rows (perception::ChessboardOptions), squares square_m wide, a
// white quiet zone one square wide around the (cols + 1) x (rows + 1) squares, on a mid-grey
// background. Board coordinates: the origin at the first inner corner, x along a row, y along a
// column, z = 0 on the board (as calibrate_stereo's object points). The pose places the board in
// the reference (upper) ideal virtual camera's frame: X_cam = R X_board + t. The lower virtual
// camera's ideal frame is the upper's moved baseline_m along +y (down).
// Rendering: each pixel is the mean of supersample x supersample rays (box filter), each ray
// undistorted and rotated exactly; Gaussian read noise (camera.read_noise_dn) from `seed`. No
// shading, blur or exposure: a flat black (30 DN) and white (220 DN) print.

#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/perception/calibration.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"

namespace sleipnir::sim {

struct BoardPose {
  cv::Matx33d rotation = cv::Matx33d::eye();  // board axes in the reference camera frame (columns)
  cv::Vec3d translation_m{0, 0, 2};           // the first inner corner in the reference camera frame
};

/// The raw mirror-box frame (CV_8UC1, width_px x height_px) of the board at `pose`. Throws
/// core::InputError ("camera: ...") for a camera that is not a valid mirror box.
cv::Mat render_board_frame(const StereoCameraOptions& camera, const perception::ChessboardOptions& board,
                           const BoardPose& pose, int supersample = 4, int seed = 0);

/// `count` board poses as a person calibrating holds a board: spread over the view, 35 % to 75 %
/// of a half-view's height tall, tilted up to 35 degrees about each board axis, rolled up to
/// 15 degrees; every pose shows the whole board (quiet zone included) in both ideal half-views
/// with 4 px to spare. Deterministic in `seed`.
std::vector<BoardPose> calibration_board_poses(const StereoCameraOptions& camera, const perception::ChessboardOptions& board,
                                               int count, int seed);

}  // namespace sleipnir::sim
