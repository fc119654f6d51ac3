#include "sleipnir/perception/sparse_detail.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include <Eigen/Geometry>

#include "sleipnir/core/error.hpp"

namespace sleipnir::perception {

const core::ParamTable<FoveaBand>& FoveaBand::params() {
  using O = FoveaBand;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(reaction_time_s), "s", 0.0, 5.0, "stopping distance: time at speed before braking")
          .add(SLEIPNIR_PARAM(decel_mps2), "m/s^2", 0.1, 10.0, "stopping distance: braking deceleration")
          .add(SLEIPNIR_PARAM(min_range_m), "m", 0.5, 100.0,
               "the fovea's nearest ground range (or the stopping distance, if farther)")
          .add(SLEIPNIR_PARAM(depth_m), "m", 1.0, 200.0, "the fovea reaches at least this far beyond its near edge")
          .add(SLEIPNIR_PARAM(look_ahead_s), "s", 0.0, 20.0, "... and at least this much travel at speed beyond it")
          .add(SLEIPNIR_PARAM(half_width_m), "m", 0.5, 50.0, "the fovea's half width across the path")
          .add(SLEIPNIR_PARAM(height_m), "m", 0.0, 10.0, "the fovea covers obstacles up to this height");
  return t;
}

const core::ParamTable<FoveaOptions>& FoveaOptions::params() {
  using O = FoveaOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(enabled), "in the loop: fine fields in the fovea, coarse ones elsewhere, both coarser at speed")
          .include(&O::band)
          .add(SLEIPNIR_PARAM(fovea_diameter_px), "px", 5, 101, "receptive field diameter in the fovea")
          .add(SLEIPNIR_PARAM(fovea_spacing_px), "px", 1, 101, "grid spacing in the fovea")
          .add(SLEIPNIR_PARAM(periphery_diameter_px), "px", 5, 101, "field diameter outside the fovea")
          .add(SLEIPNIR_PARAM(periphery_spacing_px), "px", 1, 101, "grid spacing outside the fovea")
          .add(SLEIPNIR_PARAM(fast_speed_mps), "m/s", 0.0, 50.0, "at or above this speed both grids coarsen")
          .add(SLEIPNIR_PARAM(fast_fovea_diameter_px), "px", 5, 101, "fovea field diameter at speed")
          .add(SLEIPNIR_PARAM(fast_fovea_spacing_px), "px", 1, 101, "fovea grid spacing at speed")
          .add(SLEIPNIR_PARAM(fast_periphery_diameter_px), "px", 5, 101, "periphery field diameter at speed")
          .add(SLEIPNIR_PARAM(fast_periphery_spacing_px), "px", 1, 101, "periphery grid spacing at speed")
          .add(SLEIPNIR_PARAM(parallel), "fovea and periphery on two threads");
  return t;
}

double stopping_distance_m(double speed_mps, const FoveaBand& o) {
  const double v = std::max(0.0, speed_mps);
  return v * o.reaction_time_s + v * v / (2.0 * o.decel_mps2);
}

FoveaRanges fovea_ranges(double speed_mps, const FoveaBand& o) {
  FoveaRanges r;
  r.near_m = std::max(o.min_range_m, stopping_distance_m(speed_mps, o));
  r.far_m = r.near_m + std::max(o.depth_m, std::max(0.0, speed_mps) * o.look_ahead_s);
  return r;
}

cv::Rect fovea_rect(const RectifiedStereo& g, const CameraMount& mount, double speed_mps, const FoveaBand& o) {
  return fovea_view(g, mount, speed_mps, o).rect_px;
}

FoveaView fovea_view(const RectifiedStereo& g, const CameraMount& mount, double speed_mps, const FoveaBand& o) {
  const FoveaRanges range = fovea_ranges(speed_mps, o);
  // The camera's axes in the body frame (x forward, y left, z up): the optical axis yawed left and
  // pitched down; x right and y down of the image (roll left out).
  const double cp = std::cos(mount.pitch_rad), sp = std::sin(mount.pitch_rad);
  const double cy = std::cos(mount.yaw_rad), sy = std::sin(mount.yaw_rad);
  const Eigen::Vector3d forward(cp * cy, cp * sy, -sp), right(sy, -cy, 0.0);
  const Eigen::Vector3d down = forward.cross(right);
  double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9, z0 = 1e9, z1 = 0.0;
  for (double d : {range.near_m, range.far_m}) {
    for (double lateral : {-o.half_width_m, o.half_width_m}) {
      for (double z : {0.0, o.height_m}) {
        // Ahead along the yawed axis' ground track, relative to the camera.
        const Eigen::Vector3d p(d * cy - lateral * sy, d * sy + lateral * cy, z - mount.height_m);
        const double zc = p.dot(forward);
        if (zc < 0.1) continue;
        z0 = std::min(z0, zc);
        z1 = std::max(z1, zc);
        const double u = g.cx_px + g.fx_px * p.dot(right) / zc, v = g.cy_px + g.fy_px * p.dot(down) / zc;
        u0 = std::min(u0, u);
        u1 = std::max(u1, u);
        v0 = std::min(v0, v);
        v1 = std::max(v1, v);
      }
    }
  }
  if (u0 > u1) return {};
  const cv::Rect box(cv::Point(int(std::floor(std::max(-1.0, u0))), int(std::floor(std::max(-1.0, v0)))),
                     cv::Point(int(std::ceil(std::min(1e6, u1))) + 1, int(std::ceil(std::min(1e6, v1))) + 1));
  FoveaView view;
  view.rect_px = box & cv::Rect(0, 0, g.width_px, g.height_px);
  if (!view.rect_px.empty()) {
    view.min_depth_m = z0;
    view.max_depth_m = z1;
  }
  return view;
}

namespace {
SparseStereoOptions with_grid(SparseStereoOptions o, int diameter, int spacing) {
  o.features.diameter_px = diameter;
  o.features.spacing_px = spacing;
  o.features.decimation = diameter >= 21 ? 2 : 1;  // large fields decimated, as the paper did
  o.threads = 1;
  return o;
}
}  // namespace

VariableDetailStereo::VariableDetailStereo(const SparseStereoOptions& base, const FoveaOptions& o)
    : options_(o), max_disparity_px_(base.matching.max_disparity_px) {
  FoveaOptions::params().validate(o, "fovea options");
  fovea_ = std::make_unique<SparseStereo>(with_grid(base, o.fovea_diameter_px, o.fovea_spacing_px));
  periphery_ = std::make_unique<SparseStereo>(with_grid(base, o.periphery_diameter_px, o.periphery_spacing_px));
  fast_fovea_ = std::make_unique<SparseStereo>(with_grid(base, o.fast_fovea_diameter_px, o.fast_fovea_spacing_px));
  fast_periphery_ =
      std::make_unique<SparseStereo>(with_grid(base, o.fast_periphery_diameter_px, o.fast_periphery_spacing_px));
}

VariableDetailStereo::~VariableDetailStereo() = default;

SparseStereoResult VariableDetailStereo::compute(const cv::Mat& left, const cv::Mat& right, const RectifiedStereo& geometry,
                                                 const cv::Rect& fovea_px, double speed_mps) const {
  const bool fast = speed_mps >= options_.fast_speed_mps;
  const SparseStereo& outer = fast ? *fast_periphery_ : *periphery_;
  const SparseStereo& inner_matcher = fast ? *fast_fovea_ : *fovea_;
  const cv::Rect f = fovea_px & cv::Rect(0, 0, left.cols, left.rows);
  if (f.empty()) return outer.compute(left, right, geometry);
  // The fovea's crop reaches max disparity further left (and a field's reach round it) so that
  // every fovea point keeps its match; both views are cropped alike, so disparities are unchanged.
  const int margin = inner_matcher.options().features.diameter_px + 8;
  const int cx0 = std::max(0, f.x - int(std::ceil(max_disparity_px_)) - margin);
  const int cy0 = std::max(0, f.y - margin);
  const cv::Rect crop(cx0, cy0, std::min(left.cols, f.br().x + margin) - cx0, std::min(left.rows, f.br().y + margin) - cy0);
  SparseStereoResult inner_res, outer_res;
  RectifiedStereo inner_geometry = geometry;
  inner_geometry.cx_px -= crop.x;
  inner_geometry.cy_px -= crop.y;
  const auto run_inner = [&] { inner_res = inner_matcher.compute(left(crop), right(crop), inner_geometry); };
  const auto run_outer = [&] { outer_res = outer.compute(left, right, geometry); };
  if (options_.parallel) {
    std::thread t(run_inner);
    run_outer();
    t.join();
  } else {
    run_inner();
    run_outer();
  }
  const auto inside = [&](float x, float y) { return f.contains(cv::Point(int(std::lround(x)), int(std::lround(y)))); };
  SparseStereoResult out = std::move(outer_res);
  std::erase_if(out.matches, [&](const SparseMatch& m) { return inside(m.x_px, m.y_px); });
  for (SparseMatch m : inner_res.matches) {
    m.x_px += float(crop.x);
    m.y_px += float(crop.y);
    if (!inside(m.x_px, m.y_px)) continue;
    m.field = -1;  // indexes the fovea's own grid, not the result's
    m.partner_field = -1;
    out.matches.push_back(m);
  }
  std::erase_if(out.polylines, [&](const Polyline& p) {
    return !p.vertices.empty() && inside(p.vertices[p.vertices.size() / 2].x_px, p.vertices[p.vertices.size() / 2].y_px);
  });
  for (Polyline p : inner_res.polylines) {
    for (auto& v : p.vertices) {
      v.x_px += float(crop.x);
      v.y_px += float(crop.y);
      v.field = -1;
    }
    p.partner = -1;
    if (!p.vertices.empty() && inside(p.vertices[p.vertices.size() / 2].x_px, p.vertices[p.vertices.size() / 2].y_px))
      out.polylines.push_back(std::move(p));
  }
  if (geometry.fx_px > 0.0 && geometry.baseline_m > 0.0) {
    out.polylines_m = polylines_to_metres(out.polylines, geometry, inner_matcher.options().polylines.simplify_tolerance_m);
    for (auto& m : out.matches) m.point_m = geometry.point_m(m.x_px, m.y_px, m.disparity_px);
  }
  return out;
}

}  // namespace sleipnir::perception
