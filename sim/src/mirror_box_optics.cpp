#include "sleipnir/sim/mirror_box_optics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "sleipnir/core/error.hpp"

namespace sleipnir::sim {

const core::ParamTable<MirrorBoxOptics>& MirrorBoxOptics::params() {
  using O = MirrorBoxOptics;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(k1), "", -1.0, 1.0, "radial distortion r^2 coefficient of each half-view (OpenCV k1; 0 = none)")
          .add(SLEIPNIR_PARAM(k2), "", -1.0, 1.0, "radial distortion r^4 coefficient (OpenCV k2)")
          .add(SLEIPNIR_PARAM(p1), "", -0.05, 0.05, "tangential distortion (OpenCV p1)")
          .add(SLEIPNIR_PARAM(p2), "", -0.05, 0.05, "tangential distortion (OpenCV p2)")
          .add(SLEIPNIR_PARAM(upper_rx_deg), "deg", -5.0, 5.0,
               "upper virtual camera rotated about its x (right) axis by a mirror error (+ looks up)")
          .add(SLEIPNIR_PARAM(upper_ry_deg), "deg", -5.0, 5.0, "upper virtual camera rotated about its y (down) axis (+ looks right)")
          .add(SLEIPNIR_PARAM(upper_rz_deg), "deg", -5.0, 5.0, "upper virtual camera rotated about its optical axis")
          .add(SLEIPNIR_PARAM(lower_rx_deg), "deg", -5.0, 5.0, "lower virtual camera rotated about its x (right) axis (+ looks up)")
          .add(SLEIPNIR_PARAM(lower_ry_deg), "deg", -5.0, 5.0, "lower virtual camera rotated about its y (down) axis (+ looks right)")
          .add(SLEIPNIR_PARAM(lower_rz_deg), "deg", -5.0, 5.0, "lower virtual camera rotated about its optical axis");
  return t;
}

bool MirrorBoxOptics::ideal() const {
  return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0 && upper_rx_deg == 0.0 && upper_ry_deg == 0.0 &&
         upper_rz_deg == 0.0 && lower_rx_deg == 0.0 && lower_ry_deg == 0.0 && lower_rz_deg == 0.0;
}

cv::Matx33d MirrorBoxOptics::rotation(bool upper) const {
  constexpr double deg = std::numbers::pi / 180.0;
  const double ax = (upper ? upper_rx_deg : lower_rx_deg) * deg, ay = (upper ? upper_ry_deg : lower_ry_deg) * deg,
               az = (upper ? upper_rz_deg : lower_rz_deg) * deg;
  const cv::Matx33d rx(1, 0, 0, 0, std::cos(ax), -std::sin(ax), 0, std::sin(ax), std::cos(ax));
  const cv::Matx33d ry(std::cos(ay), 0, std::sin(ay), 0, 1, 0, -std::sin(ay), 0, std::cos(ay));
  const cv::Matx33d rz(std::cos(az), -std::sin(az), 0, std::sin(az), std::cos(az), 0, 0, 0, 1);
  return rz * ry * rx;
}

cv::Matx33d half_view_camera_matrix(double focal_px, int w, int h) {
  return {focal_px, 0, 0.5 * (w - 1), 0, focal_px, 0.5 * (h - 1), 0, 0, 1};
}

OpticsWarp OpticsWarp::build(const MirrorBoxOptics& optics, double focal_px, int w, int h) {
  OpticsWarp warp;
  const cv::Matx33d k = half_view_camera_matrix(focal_px, w, h);
  std::vector<cv::Point2f> raw(std::size_t(w) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) raw[std::size_t(v) * w + u] = cv::Point2f(float(u), float(v));
  const cv::TermCriteria crit(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-10);
  double overshoot = 0.0;
  for (int c = 0; c < 2; ++c) {
    // Raw pixel -> undistorted ray of the rotated camera -> R (into the ideal frame) -> K (ideal pixel).
    std::vector<cv::Point2f> ideal;
    cv::undistortPoints(raw, ideal, k, optics.distortion(), optics.rotation(c == 0), k, crit);
    warp.map_x[c].create(h, w, CV_32FC1);
    warp.map_y[c].create(h, w, CV_32FC1);
    for (int v = 0; v < h; ++v) {
      float* mx = warp.map_x[c].ptr<float>(v);
      float* my = warp.map_y[c].ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        const cv::Point2f& p = ideal[std::size_t(v) * w + u];
        mx[u] = p.x;
        my[u] = p.y;
        overshoot = std::max({overshoot, -double(p.x), double(p.x) - (w - 1), -double(p.y), double(p.y) - (h - 1)});
      }
    }
  }
  warp.margin_px = int(std::ceil(overshoot)) + 2;
  if (warp.margin_px > std::max(w, h) / 4) {
    throw core::InputError("camera", "optics", "the distortion and mirror rotations need a " + std::to_string(warp.margin_px) +
                                                   " px margin around a " + std::to_string(w) + " x " + std::to_string(h) +
                                                   " half-view; at most " + std::to_string(std::max(w, h) / 4) + " px is rendered");
  }
  for (int c = 0; c < 2; ++c) {
    warp.map_x[c] += float(warp.margin_px);
    warp.map_y[c] += float(warp.margin_px);
  }
  return warp;
}

cv::Point2d raw_half_view_pixel(const MirrorBoxOptics& optics, bool upper, double focal_px, int w, int h,
                                const cv::Vec3d& point_m) {
  const cv::Vec3d in_camera = optics.rotation(upper).t() * point_m;
  std::vector<cv::Point3d> obj{cv::Point3d(in_camera[0], in_camera[1], in_camera[2])};
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), half_view_camera_matrix(focal_px, w, h),
                    optics.distortion(), img);
  return img[0];
}

}  // namespace sleipnir::sim
