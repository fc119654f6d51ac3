#pragma once
// The mirror box's optics that the ideal renderer leaves out: a lens distortion and a mirror
// alignment error, applied to the raw sensor frame only.
//
// Model, per virtual camera (the upper and the lower half-view, in unmirrored pixels W x H/2,
// focal f, principal point at the half's centre):
//   - a mirror misalignment rotates the virtual camera about its own optical centre by R (the
//     camera's actual axes in its ideal frame: R = Rz(rz) * Ry(ry) * Rx(rx), right-handed about
//     the ideal camera's x right, y down, z forward). A rotation about the centre is a pure
//     homography K R^T K^-1 of the ideal view, so the warp is exact for it;
//   - OpenCV's radial-tangential distortion (k1, k2, p1, p2; k3 = 0) about the half's principal
//     point, in normalised coordinates (x/z, y/z) of the rotated camera.
// A point X of the ideal virtual camera's frame appears in the raw half-view at
//   cv::projectPoints(R^T X, rvec = 0, tvec = 0, K, (k1, k2, p1, p2)).
// Where this departs from a real mirror box: a real box has ONE lens behind both mirrors, whose
// distortion centre lies between the halves (near the frame centre); here each half has its own
// distortion centre at the half's centre, with the same coefficients, i.e. two identical lenses.
// A real mirror error also moves the virtual centre (a reflection about a shifted plane); only
// its rotation is modelled (the translation part changes the baseline by millimetres).
// Sensor noise is drawn on the ideal view before the warp, so in the raw frame it is resampled
// (bilinear), slightly smoothed and correlated between neighbours.

#include <array>

#include <opencv2/core.hpp>

#include "sleipnir/core/params.hpp"

namespace sleipnir::sim {

struct MirrorBoxOptics {
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0;  // OpenCV distortion of each half-view
  double upper_rx_deg = 0.0, upper_ry_deg = 0.0, upper_rz_deg = 0.0;  // upper virtual camera's rotation
  double lower_rx_deg = 0.0, lower_ry_deg = 0.0, lower_rz_deg = 0.0;  // lower virtual camera's rotation

  static const core::ParamTable<MirrorBoxOptics>& params();
  /// True when every field is zero: the raw frame is the ideal views mirrored, as without optics.
  bool ideal() const;
  /// The virtual camera's actual axes in its ideal frame (columns), R = Rz * Ry * Rx.
  cv::Matx33d rotation(bool upper) const;
  cv::Vec4d distortion() const { return {k1, k2, p1, p2}; }
};

/// The half-view's camera matrix: focal f, principal point at the centre of a w x h view.
cv::Matx33d half_view_camera_matrix(double focal_px, int w, int h);

/// Maps for cv::remap that make one raw half-view (unmirrored, w x h) from an ideal view rendered
/// with a margin of `margin_px` on every side ((w + 2m) x (h + 2m), principal point moved by m).
struct OpticsWarp {
  int margin_px = 0;
  std::array<cv::Mat, 2> map_x, map_y;  // [0] upper, [1] lower; CV_32FC1, w x h, ideal-view pixels

  /// Builds the maps and the smallest margin (plus 2 px) that keeps every sample inside the ideal
  /// view. Throws core::InputError ("camera: ...") when the optics need a margin over max(w, h) / 4.
  static OpticsWarp build(const MirrorBoxOptics& optics, double focal_px, int w, int h);
};

/// The raw half-view pixel where a point of the ideal virtual camera's frame (x right, y down,
/// z forward, m) appears: the model above. For tests and calibration checks.
cv::Point2d raw_half_view_pixel(const MirrorBoxOptics& optics, bool upper, double focal_px, int w, int h,
                                const cv::Vec3d& point_m);

}  // namespace sleipnir::sim
