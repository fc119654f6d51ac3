#include "sleipnir/perception/contour_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sleipnir/perception/cutting_surface.hpp"

namespace sleipnir::perception {

namespace {
constexpr double kNone = std::numeric_limits<double>::infinity();

// Ray o + t b (t = depth along the camera axis, since b is the body image of (x', y', 1)).
double hit_can(const SceneCan& c, const Eigen::Vector3d& o, const Eigen::Vector3d& b) {
  const double ox = o.x() - c.x_m, oy = o.y() - c.y_m;
  const double a = b.x() * b.x() + b.y() * b.y();
  if (a <= 0.0) return kNone;
  const double hb = ox * b.x() + oy * b.y();
  const double cc = ox * ox + oy * oy - c.radius_m * c.radius_m;
  const double disc = hb * hb - a * cc;
  if (disc < 0.0) return kNone;
  const double s = std::sqrt(disc);
  for (double t : {(-hb - s) / a, (-hb + s) / a}) {
    if (t <= 0.0) continue;
    const double z = o.z() + t * b.z();
    if (z >= 0.0 && z <= c.height_m) return t;
  }
  // The top cap.
  if (b.z() != 0.0) {
    const double t = (c.height_m - o.z()) / b.z();
    const double px = ox + t * b.x(), py = oy + t * b.y();
    if (t > 0.0 && px * px + py * py <= c.radius_m * c.radius_m) return t;
  }
  return kNone;
}

double hit_box(const SceneBox& bx, const Eigen::Vector3d& o, const Eigen::Vector3d& b) {
  double t0 = 0.0, t1 = kNone;
  const double lo[3] = {bx.x_min_m, bx.y_min_m, bx.z_min_m}, hi[3] = {bx.x_max_m, bx.y_max_m, bx.z_max_m};
  for (int i = 0; i < 3; ++i) {
    if (std::abs(b[i]) < 1e-12) {
      if (o[i] < lo[i] || o[i] > hi[i]) return kNone;
      continue;
    }
    double a = (lo[i] - o[i]) / b[i], c = (hi[i] - o[i]) / b[i];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
    if (t0 > t1) return kNone;
  }
  return t0 > 0.0 ? t0 : kNone;
}
}  // namespace

DisparityImage render_scene_disparity(const ContourScene& scene, const RectifiedStereo& g, const CameraMount& mount) {
  DisparityImage out;
  out.geometry = g;
  out.disparity.create(g.height_px, g.width_px, CV_32F);
  const Eigen::Matrix3d rot = body_from_camera_rotation(mount);
  const Eigen::Vector3d o(mount.x_m, mount.y_m, mount.height_m);
  for (int v = 0; v < g.height_px; ++v) {
    float* row = out.disparity.ptr<float>(v);
    for (int u = 0; u < g.width_px; ++u) {
      const Eigen::Vector3d b = rot * Eigen::Vector3d((u - g.cx_px) / g.fx_px, (v - g.cy_px) / g.fy_px, 1.0);
      double t = kNone;
      if (scene.ground && b.z() < 0.0) t = -o.z() / b.z();
      for (const auto& c : scene.cans) t = std::min(t, hit_can(c, o, b));
      for (const auto& bx : scene.boxes) t = std::min(t, hit_box(bx, o, b));
      const double range = t * std::hypot(b.x(), b.y());
      row[u] = std::isfinite(t) && range <= scene.max_range_m ? float(g.disparity_px(t)) : DisparityImage::unknown();
    }
  }
  return out;
}

}  // namespace sleipnir::perception
