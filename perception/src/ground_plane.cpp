#include "sleipnir/perception/ground_plane.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <fmt/format.h>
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

const core::ParamTable<GroundFollowOptions>& GroundFollowOptions::params() {
  using O = GroundFollowOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(enabled), "fit the ground ahead in every frame and cut the obstacle surfaces along it")
          .add(SLEIPNIR_PARAM(min_range_m), "m", 0.5, 100.0, "ground nearer than this is left out of the fit")
          .add(SLEIPNIR_PARAM(max_range_m), "m", 1.0, 200.0, "ground farther than this is left out of the fit")
          .add(SLEIPNIR_PARAM(sample_points), "", 100, 1000000, "pixels sampled per frame on a regular grid")
          .add(SLEIPNIR_PARAM(inlier_distance_m), "m", 0.005, 1.0, "vertical distance to a plane that supports it")
          .add(SLEIPNIR_PARAM(iterations), "", 1, 10000, "RANSAC trials of three-point planes per frame")
          .add(SLEIPNIR_PARAM(min_inlier_fraction), "", 0.05, 1.0,
               "the plane must hold this share of the candidates (else the frame keeps the vehicle's plane)")
          .add(SLEIPNIR_PARAM(min_points), "", 3, 10000000, "candidate ground points needed for a fit")
          .add(SLEIPNIR_PARAM(max_height_change_m), "m", 0.0, 5.0,
               "a fitted plane more than this above or below the vehicle's, under the vehicle, is refused")
          .add(SLEIPNIR_PARAM(max_slope_change), "m/m", 0.0, 1.0,
               "a fitted plane whose slope along or across the vehicle differs more than this is refused");
  return t;
}

void GroundFollowOptions::validate(const std::string& source) const {
  params().validate(*this, source);
  if (enabled && !(min_range_m < max_range_m)) {
    throw core::InputError(source, "min_range_m",
                           fmt::format("{} m must be less than max_range_m ({} m)", min_range_m, max_range_m));
  }
}

namespace {

// The plane z = c0 + c1 x + c2 y through three points; false when they are (nearly) collinear in plan.
bool plane_through(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, LocalGround& g) {
  const double x1 = b.x() - a.x(), y1 = b.y() - a.y(), z1 = b.z() - a.z();
  const double x2 = c.x() - a.x(), y2 = c.y() - a.y(), z2 = c.z() - a.z();
  const double det = x1 * y2 - x2 * y1;
  if (std::abs(det) < 1e-3) return false;  // m^2: a sliver of a triangle
  g.slope_x = (z1 * y2 - z2 * y1) / det;
  g.slope_y = (x1 * z2 - x2 * z1) / det;
  g.height_m = a.z() - g.slope_x * a.x() - g.slope_y * a.y();
  return true;
}

bool within_gates(const LocalGround& g, const GroundFollowOptions& o) {
  return std::abs(g.height_m) <= o.max_height_change_m && std::abs(g.slope_x) <= o.max_slope_change &&
         std::abs(g.slope_y) <= o.max_slope_change;
}

// Least squares z = c0 + c1 x + c2 y over `points` (normal equations, 3 x 3).
bool least_squares(const std::vector<Eigen::Vector3d>& points, LocalGround& g) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d row(1.0, p.x(), p.y());
    ata += row * row.transpose();
    atb += row * p.z();
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::Vector3d c = ldlt.solve(atb);
  if (!c.allFinite()) return false;
  g = {c[0], c[1], c[2]};
  return true;
}

}  // namespace

LocalGroundFit fit_local_ground(const DisparityImage& upright, const CuttingSurfaceTables& tables,
                                const GroundFollowOptions& o) {
  LocalGroundFit fit;
  const cv::Mat& disp = upright.disparity;
  if (disp.empty() || disp.type() != CV_32FC1 || disp.cols != tables.width() || disp.rows != tables.height()) return fit;
  const double fb = tables.geometry().fx_px * tables.geometry().baseline_m;
  const CameraMount& m = tables.mount();
  const int stride = std::max(1, int(std::lround(std::sqrt(double(disp.total()) / double(o.sample_points)))));
  thread_local std::vector<Eigen::Vector3d> candidates, inliers;  // reused between frames
  candidates.clear();
  for (int v = stride / 2; v < disp.rows; v += stride) {
    const float* row = disp.ptr<float>(v);
    for (int u = stride / 2; u < disp.cols; u += stride) {
      const float d = row[u];
      if (!(d > 0.0f)) continue;
      const Eigen::Vector3d p = Eigen::Vector3d(m.x_m, m.y_m, m.height_m) + (fb / d) * tables.body_ray(u, v);
      const double range = std::hypot(p.x(), p.y());
      if (range < o.min_range_m || range > o.max_range_m) continue;
      // Within the cone of planes the gates allow (and an inlier distance): the rest is obstacle or sky.
      if (std::abs(p.z()) > o.max_height_change_m + o.max_slope_change * range + o.inlier_distance_m) continue;
      candidates.push_back(p);
    }
  }
  fit.points = int(candidates.size());
  if (fit.points < std::max(3, o.min_points)) return fit;

  const auto count_inliers = [&](const LocalGround& g) {
    int n = 0;
    for (const auto& p : candidates) n += std::abs(p.z() - g.at(p.x(), p.y())) < o.inlier_distance_m;
    return n;
  };
  std::minstd_rand rng(0x6A0D);  // a fixed seed per frame: the same frame gives the same plane
  std::uniform_int_distribution<std::size_t> pick(0, candidates.size() - 1);
  LocalGround best;
  int best_count = -1;
  for (int it = 0; it < o.iterations; ++it) {
    LocalGround g;
    if (!plane_through(candidates[pick(rng)], candidates[pick(rng)], candidates[pick(rng)], g) || !within_gates(g, o))
      continue;
    const int n = count_inliers(g);
    if (n > best_count) {
      best_count = n;
      best = g;
    }
  }
  if (best_count < 3) return fit;
  LocalGround plane = best;
  for (int pass = 0; pass < 2; ++pass) {  // least squares over the inliers, which the refined plane gathers again
    inliers.clear();
    for (const auto& p : candidates)
      if (std::abs(p.z() - plane.at(p.x(), p.y())) < o.inlier_distance_m) inliers.push_back(p);
    if (inliers.size() < 3 || !least_squares(inliers, plane)) return fit;
  }
  fit.inliers = int(inliers.size());
  double ss = 0.0;
  for (const auto& p : inliers) ss += std::pow(p.z() - plane.at(p.x(), p.y()), 2);
  fit.rms_m = std::sqrt(ss / double(inliers.size()));
  if (double(fit.inliers) < o.min_inlier_fraction * double(fit.points) || !within_gates(plane, o)) return fit;
  fit.ground = plane;
  fit.accepted = true;
  return fit;
}

}  // namespace sleipnir::perception
