#pragma once
// Cutting surfaces of the contour-map method (Marti, section 4; Chauvin, Marti and Konolige 1997):
// surfaces in 3-D relative to the vehicle's ground plane are projected back into the range image
// offline, for one camera calibration and mounting, as per-pixel disparity thresholds. At run time a
// pixel is classified by comparing its disparity with the tables (contour_map.hpp): no 3-D
// conversion in the hot loop.
//
// Every pixel's viewing ray is a line; along it, a point's height above the ground and its horizontal
// distance from the camera are linear in depth z = f B / d. So "above the plane at height h" is one
// disparity interval per pixel, and "nearer than range R" one disparity threshold.
//
// On rolling ground the plane under the vehicle is not the ground ahead: 0.3 m hills 40 m long put
// the foot of the next rise 0.27 m above the vehicle's plane at 10 m, and the obstacle surface
// takes it for an obstacle. The two surfaces can be cut again along a plane fitted to the ground
// the frame sees (set_ground, with fit_local_ground of ground_plane.hpp): over a plane, height is
// still linear in depth along each ray, so each pixel keeps one threshold, recomputed from the
// stored rays in one pass over the image.

#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

struct CuttingSurfaceOptions {
  double obstacle_height_m = 0.25;
  double overhead_clearance_m = 2.0;
  double obstacle_max_range_m = 20.0;
  double range_band_m = 2.0;
  int range_band_count = 8;
  double min_obstacle_extent_m = 0.15;
                                       // than this height at its range is a mismatch (0: keep every pixel)

  static const core::ParamTable<CuttingSurfaceOptions>& params();
};

/// A plane of ground in the body frame (x forward, y left, z up, m, from the ground under the body
/// origin): z = height_m + slope_x * x + slope_y * y. The default is the vehicle's own plane.
struct LocalGround {
  double height_m = 0.0;
  double slope_x = 0.0;  // dz/dx: positive rises ahead
  double slope_y = 0.0;  // dz/dy: positive rises to the left
  double at(double x_m, double y_m) const { return height_m + slope_x * x_m + slope_y * y_m; }
  bool operator==(const LocalGround&) const = default;
};

/// Rotation taking camera-frame vectors (x right, y down, z forward) into the body frame
/// (x forward, y left, z up) for `mount` (yaw about z, then pitch down about y, then roll about x).
Eigen::Matrix3d body_from_camera_rotation(const CameraMount& mount);

/// A point in the reference camera frame expressed in the body frame (the direct 3-D computation
/// the tables replace; used to build and to check them).
Eigen::Vector3d camera_to_body(const Eigen::Vector3d& p_camera_m, const CameraMount& mount);

/// The disparities (px) for which a pixel's point lies above a horizontal plane: lo < d < hi.
/// `ray_up` is the body-frame z component of the pixel's ray per unit depth, `camera_height_m` the
/// camera's height, `focal_baseline` f * B (px m).
struct DisparityInterval {
  float lo = 0.0f, hi = 0.0f;
  bool contains(float d) const { return d > lo && d < hi; }
};
DisparityInterval above_plane_interval(double ray_up, double camera_height_m, double plane_height_m,
                                       double focal_baseline);

/// One horizontal cutting surface projected into the range image: a disparity threshold per pixel.
/// For a plane below the camera a pixel's point is above it iff d > threshold (the interval's upper
/// end is always infinite); for a plane at or above the camera iff d < threshold (its lower end is
/// always 0). One float per pixel keeps the hot loop's memory traffic low.
struct CuttingSurfaceTable {
  cv::Mat threshold_px;            // CV_32FC1
  bool above_when_greater = true;  // the plane is below the camera
  bool above(int u, int v, float d) const {
    const float t = threshold_px.ptr<float>(v)[u];
    return above_when_greater ? d > t : d < t;
  }
};

/// The per-pixel tables for one rig and mounting.
class CuttingSurfaceTables {
 public:
  CuttingSurfaceTables() = default;
  CuttingSurfaceTables(const RectifiedStereo& geometry, const CameraMount& mount, const CuttingSurfaceOptions& options);

  /// True when the tables were built for this calibration and mounting (else rebuild them).
  bool built_for(const RectifiedStereo& geometry, const CameraMount& mount) const;

  const RectifiedStereo& geometry() const { return geometry_; }
  const CameraMount& mount() const { return mount_; }
  const CuttingSurfaceOptions& options() const { return options_; }
  int width() const { return geometry_.width_px; }
  int height() const { return geometry_.height_px; }

  /// Obstacle surface: above obstacle_height_m. For a plane below the camera its threshold also
  /// holds the far end of the obstacle volume (obstacle_max_range_m): both are "d greater than".
  const CuttingSurfaceTable& obstacle_surface() const { return obstacle_; }
  /// Overhead surface: above overhead_clearance_m (passable underneath).
  const CuttingSurfaceTable& overhead_surface() const { return overhead_; }
  /// Range band boundaries: CV_32FC1 per boundary k (k = 1 .. count-1 at k * range_band_m):
  /// the point is nearer than that range iff d > threshold.
  const std::vector<cv::Mat>& range_thresholds() const { return range_; }

  /// Body-frame azimuth (rad, left positive) of image column u, through the principal row:
  /// the polar sector of that column.
  double column_azimuth_rad(int u) const { return column_azimuth_rad_[std::size_t(u)]; }
  const std::vector<double>& column_azimuths_rad() const { return column_azimuth_rad_; }
  /// Body-frame ground position (x forward, y left, m) of pixel (u, v) at disparity d: for obstacle
  /// cells only (the obstacle grid), not for classification.
  Eigen::Vector2d ground_point_m(int u, int v, float disparity_px) const;
  /// Body-frame point (x forward, y left, z up from the ground under the vehicle, m) of pixel (u, v)
  /// at disparity d: the height as well, for lines of sight (the obstacle grid's free space).
  Eigen::Vector3d body_point_m(int u, int v, float disparity_px) const;
  /// Body-frame direction of pixel (u, v)'s ray per unit depth (what body_point_m scales).
  Eigen::Vector3d body_ray(int u, int v) const {
    const cv::Vec3f r = ray_.at<cv::Vec3f>(v, u);
    return {r[0], r[1], r[2]};
  }

  /// Cuts the obstacle and overhead surfaces again at their heights above `ground` instead of the
  /// vehicle's plane (one pass over the image; nothing when it is the ground already cut along).
  /// The rays, range bands and azimuths do not depend on the ground and stay.
  void set_ground(const LocalGround& ground);
  const LocalGround& ground() const { return ground_; }
  /// Height of a body-frame point above the ground the surfaces are cut along.
  double height_above_ground_m(const Eigen::Vector3d& body_point) const {
    return body_point.z() - ground_.at(body_point.x(), body_point.y());
  }

 private:
  void cut_surfaces();

  RectifiedStereo geometry_;
  CameraMount mount_;
  CuttingSurfaceOptions options_;
  LocalGround ground_;
  CuttingSurfaceTable obstacle_, overhead_;
  std::vector<cv::Mat> range_;
  cv::Mat ray_;  // CV_32FC3 body-frame (x, y, z) of each pixel's ray per unit depth
  cv::Mat far_px_;  // CV_32FC1 disparity at obstacle_max_range_m (the obstacle volume's far end)
  std::vector<double> column_azimuth_rad_;
};

}  // namespace sleipnir::perception
