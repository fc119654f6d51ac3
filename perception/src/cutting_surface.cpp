#include "sleipnir/perception/cutting_surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sleipnir::perception {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();

Eigen::Vector3d camera_ray(const RectifiedStereo& g, double u, double v) {
  return {(u - g.cx_px) / g.fx_px, (v - g.cy_px) / g.fy_px, 1.0};
}
}  // namespace

const core::ParamTable<CuttingSurfaceOptions>& CuttingSurfaceOptions::params() {
  using O = CuttingSurfaceOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(obstacle_height_m), "m", 0.02, 3.0,
               "cutting surface above the ground: points higher than this are obstacles")
          .add(SLEIPNIR_PARAM(overhead_clearance_m), "m", 0.1, 20.0,
               "cutting surface too high to hit: points above it are passed underneath")
          .add(SLEIPNIR_PARAM(obstacle_max_range_m), "m", 1.0, 1000.0,
               "the obstacle volume ends at this horizontal range from the camera (farther points are not obstacles)")
          .add(SLEIPNIR_PARAM(range_band_m), "m", 0.1, 100.0, "width of each band of the quantised range image")
          .add(SLEIPNIR_PARAM(range_band_count), "", 1, 32, "number of range bands (the last is open-ended)")
          .add(SLEIPNIR_PARAM(min_obstacle_extent_m), "m", 0.0, 5.0,
               "a column's run of obstacle pixels spanning less than this height at its range is a mismatch (0: keep all)");
  return t;
}

Eigen::Matrix3d body_from_camera_rotation(const CameraMount& mount) {
  Eigen::Matrix3d axes;  // camera x right -> body -y, camera y down -> body -z, camera z forward -> body x
  axes << 0, 0, 1,
         -1, 0, 0,
          0, -1, 0;
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(mount.yaw_rad, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(mount.pitch_rad, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(mount.roll_rad, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  return r * axes;
}

Eigen::Vector3d camera_to_body(const Eigen::Vector3d& p_camera_m, const CameraMount& mount) {
  return body_from_camera_rotation(mount) * p_camera_m + Eigen::Vector3d(mount.x_m, mount.y_m, mount.height_m);
}

DisparityInterval above_plane_interval(double ray_up, double camera_height_m, double plane_height_m,
                                       double focal_baseline) {
  // Height along the ray: camera_height + ray_up * z, with z = focal_baseline / d.
  const double dh = plane_height_m - camera_height_m;
  if (ray_up < 0.0) {  // looking down: higher points are nearer (larger disparity)
    if (dh >= 0.0) return {kInf, kInf};
    return {float(-ray_up * focal_baseline / -dh), kInf};
  }
  if (ray_up > 0.0) {  // looking up: higher points are farther (smaller disparity)
    if (dh < 0.0) return {0.0f, kInf};
    if (dh == 0.0) return {0.0f, kInf};
    return {0.0f, float(ray_up * focal_baseline / dh)};
  }
  return dh < 0.0 ? DisparityInterval{0.0f, kInf} : DisparityInterval{kInf, kInf};
}

CuttingSurfaceTables::CuttingSurfaceTables(const RectifiedStereo& geometry, const CameraMount& mount,
                                           const CuttingSurfaceOptions& options)
    : geometry_(geometry), mount_(mount), options_(options) {
  const int w = geometry.width_px, h = geometry.height_px;
  const double fb = geometry.fx_px * geometry.baseline_m;
  const Eigen::Matrix3d rot = body_from_camera_rotation(mount);
  ray_.create(h, w, CV_32FC3);
  far_px_.create(h, w, CV_32F);
  range_.assign(std::size_t(std::max(0, options.range_band_count - 1)), cv::Mat());
  for (auto& m : range_) m.create(h, w, CV_32F);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d b = rot * camera_ray(geometry, u, v);
      const double horizontal = std::hypot(b.x(), b.y());  // horizontal distance per unit depth
      ray_.at<cv::Vec3f>(v, u) = {float(b.x()), float(b.y()), float(b.z())};
      far_px_.at<float>(v, u) = float(fb * horizontal / options.obstacle_max_range_m);
      for (std::size_t k = 0; k < range_.size(); ++k) {
        const double range_m = double(k + 1) * options.range_band_m;
        range_[k].at<float>(v, u) = float(fb * horizontal / range_m);
      }
    }
  }
  cut_surfaces();
  column_azimuth_rad_.resize(std::size_t(w));
  for (int u = 0; u < w; ++u) {
    const Eigen::Vector3d b = rot * camera_ray(geometry, u, geometry.cy_px);
    column_azimuth_rad_[std::size_t(u)] = std::atan2(b.y(), b.x());
  }
}

void CuttingSurfaceTables::set_ground(const LocalGround& ground) {
  if (ground == ground_ || ray_.empty()) return;
  ground_ = ground;
  cut_surfaces();
}

// The obstacle and overhead thresholds, per pixel. Above the plane z = g(x, y) a point
// camera + depth * ray stands (H - g(X, Y)) + depth * (ray_z - slope_x ray_x - slope_y ray_y): the
// camera's height above that plane and each ray's climb relative to it, the form of the flat case.
void CuttingSurfaceTables::cut_surfaces() {
  const int w = geometry_.width_px, h = geometry_.height_px;
  const double fb = geometry_.fx_px * geometry_.baseline_m;
  const double camera_h = mount_.height_m - ground_.at(mount_.x_m, mount_.y_m);
  const double sx = ground_.slope_x, sy = ground_.slope_y;
  // Fresh buffers: a copy of these tables (cv::Mat shares its data) keeps the surfaces it was cut with.
  obstacle_.threshold_px = cv::Mat(h, w, CV_32F);
  overhead_.threshold_px = cv::Mat(h, w, CV_32F);
  obstacle_.above_when_greater = options_.obstacle_height_m < camera_h;
  overhead_.above_when_greater = options_.overhead_clearance_m < camera_h;
  // The interval's one finite end (see CuttingSurfaceTable); "never above" becomes 0 for d < t.
  const auto threshold = [](const DisparityInterval& i, bool greater) {
    if (greater) return i.lo;
    return std::isinf(i.lo) ? 0.0f : i.hi;
  };
  if (!(ground_ == LocalGround{}) && options_.obstacle_height_m < camera_h && options_.overhead_clearance_m > camera_h) {
    // A fitted ground, every frame on rolling terrain: from the stored rays, branch-free (the
    // compiler vectorises it). Obstacle surface below the camera: a ray climbing relative to the
    // plane (up >= 0) is above it all the way, out to the volume's range; overhead surface above
    // the camera: only a climbing ray reaches it.
    const float k_ob = float(fb / (camera_h - options_.obstacle_height_m));
    const float k_ov = float(fb / (options_.overhead_clearance_m - camera_h));
    const float fsx = float(sx), fsy = float(sy);
    for (int v = 0; v < h; ++v) {
      const float* __restrict ray = ray_.ptr<float>(v);  // x, y, z per pixel
      const float* __restrict far = far_px_.ptr<float>(v);
      float* __restrict tob = obstacle_.threshold_px.ptr<float>(v);
      float* __restrict tov = overhead_.threshold_px.ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        const float up = ray[3 * u + 2] - fsx * ray[3 * u] - fsy * ray[3 * u + 1];
        tob[u] = std::max(-up * k_ob, far[u]);
        tov[u] = std::max(up * k_ov, 0.0f);
      }
    }
    return;
  }
  // On the vehicle's own plane (and for surface orientations the fast path does not cover): the
  // rays again in double precision, the very thresholds of the direct computation.
  const Eigen::Matrix3d rot = body_from_camera_rotation(mount_);
  for (int v = 0; v < h; ++v) {
    float* tob = obstacle_.threshold_px.ptr<float>(v);
    float* tov = overhead_.threshold_px.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d b = rot * camera_ray(geometry_, u, v);
      const double up = b.z() - sx * b.x() - sy * b.y();
      const auto ob = above_plane_interval(up, camera_h, options_.obstacle_height_m, fb);
      const auto ov = above_plane_interval(up, camera_h, options_.overhead_clearance_m, fb);
      float t_obstacle = threshold(ob, obstacle_.above_when_greater);
      if (obstacle_.above_when_greater) {
        const double horizontal = std::hypot(b.x(), b.y());
        t_obstacle = std::max(t_obstacle, float(fb * horizontal / options_.obstacle_max_range_m));
      }
      tob[u] = t_obstacle;
      tov[u] = threshold(ov, overhead_.above_when_greater);
    }
  }
}

bool CuttingSurfaceTables::built_for(const RectifiedStereo& g, const CameraMount& m) const {
  const auto& a = geometry_;
  const auto& b = mount_;
  return a.width_px == g.width_px && a.height_px == g.height_px && a.fx_px == g.fx_px && a.fy_px == g.fy_px &&
         a.cx_px == g.cx_px && a.cy_px == g.cy_px && a.baseline_m == g.baseline_m && b.x_m == m.x_m &&
         b.y_m == m.y_m && b.height_m == m.height_m && b.pitch_rad == m.pitch_rad && b.yaw_rad == m.yaw_rad &&
         b.roll_rad == m.roll_rad;
}

Eigen::Vector2d CuttingSurfaceTables::ground_point_m(int u, int v, float disparity_px) const {
  const double z = geometry_.depth_m(disparity_px);
  const cv::Vec3f r = ray_.at<cv::Vec3f>(v, u);
  return {mount_.x_m + z * r[0], mount_.y_m + z * r[1]};
}

Eigen::Vector3d CuttingSurfaceTables::body_point_m(int u, int v, float disparity_px) const {
  const double z = geometry_.depth_m(disparity_px);
  const cv::Vec3f r = ray_.at<cv::Vec3f>(v, u);
  return {mount_.x_m + z * r[0], mount_.y_m + z * r[1], mount_.height_m + z * r[2]};
}

}  // namespace sleipnir::perception
