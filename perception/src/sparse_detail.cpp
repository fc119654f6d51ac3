#include "sleipnir/perception/sparse_detail.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "sleipnir/core/error.hpp"

namespace sleipnir::perception {

const core::ParamTable<DetailOptions>& DetailOptions::params() {
  using O = DetailOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(fovea_left), "", 0.0, 1.0, "fovea's left edge, share of the image width")
      .add(SLEIPNIR_PARAM(fovea_right), "", 0.0, 1.0, "fovea's right edge, share of the image width")
      .add(SLEIPNIR_PARAM(fovea_top), "", 0.0, 1.0, "fovea's top edge, share of the image height")
      .add(SLEIPNIR_PARAM(fovea_bottom), "", 0.0, 1.0, "fovea's bottom edge, share of the image height")
      .add(SLEIPNIR_PARAM(fovea_diameter_px), "px", 5, 101, "receptive field diameter in the fovea")
      .add(SLEIPNIR_PARAM(fovea_spacing_px), "px", 1, 101, "grid spacing in the fovea")
      .add(SLEIPNIR_PARAM(periphery_diameter_px), "px", 5, 101, "field diameter outside the fovea")
      .add(SLEIPNIR_PARAM(periphery_spacing_px), "px", 1, 101, "grid spacing outside the fovea")
      .add(SLEIPNIR_PARAM(fast_diameter_px), "px", 5, 101, "periphery field diameter at speed")
      .add(SLEIPNIR_PARAM(fast_spacing_px), "px", 1, 101, "periphery grid spacing at speed")
      .add(SLEIPNIR_PARAM(fast_speed_mps), "m/s", 0.0, 50.0, "at or above this speed the periphery coarsens")
      .add(SLEIPNIR_PARAM(parallel), "fovea and periphery on two threads");
  return t;
}

namespace {
SparseStereoOptions with_grid(SparseStereoOptions o, int diameter, int spacing, bool refine) {
  o.features.diameter_px = diameter;
  o.features.spacing_px = spacing;
  o.features.decimation = diameter >= 21 ? 2 : 1;  // large fields decimated, as the paper did
  o.refinement.enabled = refine;
  o.threads = 1;
  return o;
}
}  // namespace

VariableDetailStereo::VariableDetailStereo(const SparseStereoOptions& base, const DetailOptions& d)
    : detail_(d), max_disparity_px_(base.matching.max_disparity_px) {
  DetailOptions::params().validate(d, "detail options");
  if (!(d.fovea_left < d.fovea_right && d.fovea_top < d.fovea_bottom))
    throw core::InputError("detail options", "fovea", "the fovea's left/top must be below its right/bottom");
  fovea_ = std::make_unique<SparseStereo>(with_grid(base, d.fovea_diameter_px, d.fovea_spacing_px, true));
  periphery_ = std::make_unique<SparseStereo>(with_grid(base, d.periphery_diameter_px, d.periphery_spacing_px, false));
  fast_ = std::make_unique<SparseStereo>(with_grid(base, d.fast_diameter_px, d.fast_spacing_px, false));
}

cv::Rect VariableDetailStereo::fovea(cv::Size s) const {
  const int x0 = int(std::lround(detail_.fovea_left * s.width)), x1 = int(std::lround(detail_.fovea_right * s.width));
  const int y0 = int(std::lround(detail_.fovea_top * s.height)), y1 = int(std::lround(detail_.fovea_bottom * s.height));
  return cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

SparseStereoResult VariableDetailStereo::compute(const cv::Mat& left, const cv::Mat& right, const RectifiedStereo& geometry,
                                                 double speed_mps) const {
  const SparseStereo& outer = speed_mps >= detail_.fast_speed_mps ? *fast_ : *periphery_;
  const cv::Rect f = fovea(left.size());
  // The fovea's crop reaches max disparity further left (and a field's reach round it) so that
  // every fovea point keeps its match; both views are cropped alike, so disparities are unchanged.
  const int margin = detail_.fovea_diameter_px + 8;
  const int cx0 = std::max(0, f.x - int(std::ceil(max_disparity_px_)) - margin);
  const int cy0 = std::max(0, f.y - margin);
  const cv::Rect crop(cx0, cy0, std::min(left.cols, f.br().x + margin) - cx0, std::min(left.rows, f.br().y + margin) - cy0);
  SparseStereoResult inner_res, outer_res;
  RectifiedStereo inner_geometry = geometry;
  inner_geometry.cx_px -= crop.x;
  inner_geometry.cy_px -= crop.y;
  const auto run_inner = [&] { inner_res = fovea_->compute(left(crop), right(crop), inner_geometry); };
  const auto run_outer = [&] { outer_res = outer.compute(left, right, geometry); };
  if (detail_.parallel) {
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
    out.polylines_m = polylines_to_metres(out.polylines, geometry, fovea_->options().polylines.simplify_tolerance_m);
    for (auto& m : out.matches) m.point_m = geometry.point_m(m.x_px, m.y_px, m.disparity_px);
  }
  return out;
}

}  // namespace sleipnir::perception
