#include "sleipnir/perception/ground_plane.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/SVD>

#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/cutting_surface.hpp"

namespace sleipnir::perception {

const core::ParamTable<GroundPlaneOptions>& GroundPlaneOptions::params() {
  using O = GroundPlaneOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(min_range_m), "m", 0.5, 100.0, "ground points nearer than this are left out of the fit")
          .add(SLEIPNIR_PARAM(max_range_m), "m", 1.0, 200.0, "ground points farther than this are left out of the fit")
          .add(SLEIPNIR_PARAM(inlier_distance_m), "m", 0.005, 1.0, "a point this near a candidate plane supports it")
          .add(SLEIPNIR_PARAM(iterations), "", 10, 100000, "RANSAC trials of three-point planes")
          .add(SLEIPNIR_PARAM(min_inlier_fraction), "", 0.05, 1.0,
               "the plane must hold this share of the candidate points (else the ground is not flat and clear)")
          .add(SLEIPNIR_PARAM(min_points), "", 3, 10000000, "candidate ground points needed for a fit");
  return t;
}

namespace {

struct Plane {
  Eigen::Vector3d n;  // unit
  double d = 0.0;     // n . p + d = 0
  double distance(const Eigen::Vector3d& p) const { return std::abs(n.dot(p) + d); }
};

// The least-squares plane through `points` (the scatter's smallest principal direction).
Plane fit_plane(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p;
  c /= double(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - c) * (p - c).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(scatter, Eigen::ComputeFullU);
  Plane plane;
  plane.n = svd.matrixU().col(2);
  plane.d = -plane.n.dot(c);
  return plane;
}

}  // namespace

GroundPlaneFit calibrate_mount_from_ground(const DisparityImage& upright, const CameraMount& nominal,
                                           const GroundPlaneOptions& o, const std::string& source) {
  GroundPlaneOptions::params().validate(o, source);
  if (!(o.min_range_m < o.max_range_m))
    throw core::InputError(source, "min_range_m", "must be less than max_range_m");
  const cv::Mat& disp = upright.disparity;
  const RectifiedStereo& g = upright.geometry;
  if (disp.empty() || disp.type() != CV_32FC1 || disp.cols != g.width_px || disp.rows != g.height_px)
    throw core::InputError(source, "", "the disparity image is empty or does not fit its geometry");

  // Candidates: below the nominal horizon, within the ranges, near the nominal ground.
  const Eigen::Matrix3d body_from_camera = body_from_camera_rotation(nominal);
  std::vector<Eigen::Vector3d> candidates;
  for (int v = 0; v < disp.rows; v += 2) {
    const float* row = disp.ptr<float>(v);
    for (int u = 0; u < disp.cols; u += 2) {
      const float d = row[u];
      if (!(d > 0.0f)) continue;
      const Eigen::Vector3d p = g.point_m(u, v, d);
      const Eigen::Vector3d b = body_from_camera * p;  // relative to the camera, body axes
      if (b.z() >= -0.02 * p.norm()) continue;         // at or above the horizon
      const double range = std::hypot(b.x(), b.y());
      if (range < o.min_range_m || range > o.max_range_m) continue;
      if (std::abs(nominal.height_m + b.z()) > 1.0) continue;  // far from the nominal ground: an obstacle
      candidates.push_back(p);
    }
  }
  if (int(candidates.size()) < o.min_points)
    throw core::InputError(source, "", "only " + std::to_string(candidates.size()) + " ground points between " +
                                           std::to_string(o.min_range_m) + " and " + std::to_string(o.max_range_m) +
                                           " m; need " + std::to_string(o.min_points));

  // RANSAC over three-point planes, deterministic.
  std::mt19937 rng(0x6A0D);
  std::uniform_int_distribution<std::size_t> pick(0, candidates.size() - 1);
  Plane best;
  int best_count = -1;
  for (int it = 0; it < o.iterations; ++it) {
    const Eigen::Vector3d& a = candidates[pick(rng)];
    const Eigen::Vector3d& b = candidates[pick(rng)];
    const Eigen::Vector3d& c = candidates[pick(rng)];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    Plane plane{n.normalized(), 0.0};
    plane.d = -plane.n.dot(a);
    int count = 0;
    for (const auto& p : candidates) count += plane.distance(p) < o.inlier_distance_m;
    if (count > best_count) {
      best_count = count;
      best = plane;
    }
  }
  // Least squares over the inliers, twice (the refined plane gathers its own inliers).
  std::vector<Eigen::Vector3d> inliers;
  Plane plane = best;
  for (int pass = 0; pass < 2 && best_count >= 3; ++pass) {
    inliers.clear();
    for (const auto& p : candidates)
      if (plane.distance(p) < o.inlier_distance_m) inliers.push_back(p);
    if (inliers.size() < 3) break;
    plane = fit_plane(inliers);
  }
  GroundPlaneFit fit;
  fit.points = int(candidates.size());
  fit.inliers = int(inliers.size());
  if (double(fit.inliers) < o.min_inlier_fraction * double(fit.points))
    throw core::InputError(source, "", "the ground is not one plane: " + std::to_string(fit.inliers) + " of " +
                                           std::to_string(fit.points) + " points within " +
                                           std::to_string(o.inlier_distance_m) + " m of the best one");
  if (plane.d < 0.0) {  // the normal points up, towards the camera: n . 0 + d = height > 0
    plane.n = -plane.n;
    plane.d = -plane.d;
  }
  double ss = 0.0;
  for (const auto& p : inliers) ss += std::pow(plane.n.dot(p) + plane.d, 2);
  fit.rms_m = std::sqrt(ss / double(inliers.size()));
  fit.normal_up = plane.n;
  fit.height_m = plane.d;
  // body_from_camera_rotation's up (body +z) in the camera frame is
  // (-sin(roll) cos(pitch), -cos(roll) cos(pitch), -sin(pitch)), whatever the yaw.
  fit.mount = nominal;
  fit.mount.pitch_rad = std::asin(std::clamp(-plane.n.z(), -1.0, 1.0));
  fit.mount.roll_rad = std::atan2(-plane.n.x(), -plane.n.y());
  fit.mount.height_m = plane.d;
  return fit;
}

}  // namespace sleipnir::perception
