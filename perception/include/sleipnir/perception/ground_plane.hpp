#pragma once
// The camera's mounting from the ground it stands on: an extrinsic calibration for a stereo rig
// whose orientation on the vehicle is not known to the fraction of a degree the cutting surfaces
// need (Marti's contour map classifies a point by its height above a plane: 0.5 degrees of pitch
// lifts the ground 0.26 m at 30 m, above the 0.25 m obstacle surface).
//
// A mirror box calibrated from chessboards (calibrate_stereo_views) knows its two views relative to
// each other, not to the vehicle: stereoRectify turns the reference view to align the baseline
// (its R1, up to a degree for a 0.3 degree mirror error), and the box's own mount error adds to
// it. Parked on flat ground, the rig sees the ground plane; its normal and distance in the
// rectified reference camera give the pitch, roll and height of CameraMount exactly as the
// cutting surfaces use them (body_from_camera_rotation). Yaw and the camera's x, y on the vehicle
// are not observed by a plane and stay as given.
//
// Method: the 3-D points of the upright disparity image between min_range_m and max_range_m and
// below the horizon of the given mount; RANSAC on three-point planes (inliers within
// inlier_distance_m), then a least-squares plane (Eigen's SVD of the inliers' scatter).

#include <string>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/cutting_surface.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

struct GroundPlaneOptions {
  double min_range_m = 3.0;         // nearer points are left out (the vehicle's own hood, blur)
  double max_range_m = 25.0;        // farther points are left out (disparity too coarse)
  double inlier_distance_m = 0.05;  // a point this near the plane supports it
  int iterations = 300;             // RANSAC trials
  double min_inlier_fraction = 0.6; // of the candidate points: less is not a flat, clear ground
  int min_points = 500;             // candidate points needed at all

  static const core::ParamTable<GroundPlaneOptions>& params();
};

struct GroundPlaneFit {
  CameraMount mount;         // `nominal` with pitch, roll and height from the plane
  Eigen::Vector3d normal_up; // unit normal of the ground in the camera frame (x right, y down, z forward), upward
  double height_m = 0.0;     // camera above the plane
  int points = 0;            // candidates
  int inliers = 0;
  double rms_m = 0.0;        // inliers' distance to the least-squares plane
};

/// Fits the ground plane to `upright` (the reference view as mounted, not transposed: the
/// orientation the cutting surfaces use, with its geometry) and returns the mount it implies.
/// `nominal` chooses the candidate points (below its horizon, within the ranges) and supplies
/// x, y and yaw. Deterministic (a fixed seed). Throws core::InputError naming `source` when
/// fewer than min_points candidates or a plane with fewer than min_inlier_fraction of them.
GroundPlaneFit calibrate_mount_from_ground(const DisparityImage& upright, const CameraMount& nominal,
                                           const GroundPlaneOptions& options, const std::string& source);

// Following the ground while driving. On rolling terrain the ground ahead leaves the plane under
// the wheels (see cutting_surface.hpp), so each frame's ground is fitted anew and the cutting
// surfaces are cut along it: the same RANSAC, in the body frame of the configured mount, on a
// sample of the frame's pixels between min_range_m and max_range_m whose height lies within the
// cone the gates allow. The fit is gated: a plane that departs from the vehicle's own by more than
// max_height_change_m under the vehicle or max_slope_change in slope, or that fewer than
// min_inlier_fraction of the sample support, is not ground the vehicle can drive on, and the
// frame is classified against the vehicle's plane as before (a rise then stands as an obstacle:
// the cautious reading). Deterministic (a fixed seed per frame), so that a replay is identical.
struct GroundFollowOptions {
  bool enabled = true;
  double min_range_m = 3.0;
  double max_range_m = 20.0;
  int sample_points = 6000;          // pixels sampled on a regular grid (about; before the gates)
  double inlier_distance_m = 0.08;   // vertical distance to the plane that supports it
  int iterations = 60;               // RANSAC trials
  double min_inlier_fraction = 0.5;  // of the candidates
  int min_points = 300;              // candidates needed at all
  double max_height_change_m = 0.3;  // at the body origin, from the vehicle's plane
  double max_slope_change = 0.15;    // along x and along y (0.15: 8.5 degrees)

  static const core::ParamTable<GroundFollowOptions>& params();
  /// Each value in its range and, when enabled, the ranges in order; core::InputError naming
  /// `source` and the key otherwise.
  void validate(const std::string& source) const;
};

struct LocalGroundFit {
  LocalGround ground;     // the fitted plane, or the vehicle's own (the default) when not accepted
  bool accepted = false;
  int points = 0;         // candidates
  int inliers = 0;
  double rms_m = 0.0;     // inliers' vertical distance to the plane
};

/// Fits the ground ahead of one upright disparity image (the tables' geometry) in the body frame of
/// `tables`' mount. Never throws; a frame whose size does not fit the tables gives no fit.
LocalGroundFit fit_local_ground(const DisparityImage& upright, const CuttingSurfaceTables& tables,
                                const GroundFollowOptions& options);

}  // namespace sleipnir::perception
