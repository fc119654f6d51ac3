#include "sleipnir/navigation/image_histogram.hpp"

#include <cmath>

namespace sleipnir::navigation {

const core::ParamTable<ImageVfhOptions>& ImageVfhOptions::params() {
  using O = ImageVfhOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(sectors), "", 36, 4320, "polar sectors over 360 degrees for a single image")
          .add(SLEIPNIR_PARAM(threshold_low_px), "px", 0.0, 1e9, "hysteresis: a sector below this summed disparity is free")
          .add(SLEIPNIR_PARAM(threshold_high_px), "px", 0.0, 1e9, "hysteresis: a sector above this summed disparity is blocked");
  return t;
}

VfhOptions ImageVfhOptions::apply(VfhOptions base) const {
  base.sectors = sectors;
  base.threshold_low = threshold_low_px;
  base.threshold_high = threshold_high_px;
  return base;
}

void image_polar_obstacles(const perception::ContourMap& map, const perception::CuttingSurfaceTables& tables,
                           std::vector<PolarObstacle>& out) {
  out.clear();
  const int w = int(map.column_weight.size());
  for (int u = 0; u < w; ++u) {
    const float weight = map.column_weight[std::size_t(u)];
    if (weight <= 0.0f) continue;
    const int v = map.column_max_row[std::size_t(u)];
    const Eigen::Vector2d p = tables.ground_point_m(u, v, map.column_max_disparity_px[std::size_t(u)]);
    out.push_back({tables.column_azimuth_rad(u), p.norm(), double(weight)});
  }
}

void mark_field_of_view(const perception::CuttingSurfaceTables& tables, PolarHistogram& h) {
  h.set_all_known(false);
  const auto& az = tables.column_azimuths_rad();
  if (az.empty()) return;
  const double right = az.back(), left = az.front();  // column 0 is the leftmost
  const int a = h.sector_of(right), b = h.sector_of(left);
  const int n = h.sectors();
  for (int k = a;; k = (k + 1) % n) {
    h.set_known(k, true);
    if (k == b) break;
  }
}

}  // namespace sleipnir::navigation
