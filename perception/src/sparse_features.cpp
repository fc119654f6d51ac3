#include "sleipnir/perception/sparse_features.hpp"

#include <algorithm>
#include <cmath>

namespace sleipnir::perception {

const char* to_string(FeatureType t) {
  switch (t) {
    case FeatureType::kNone: return "none";
    case FeatureType::kPlusL: return "+L";
    case FeatureType::kMinusL: return "-L";
    case FeatureType::kPlusP: return "+P";
    case FeatureType::kMinusP: return "-P";
    case FeatureType::kPlusC: return "+C";
    case FeatureType::kMinusC: return "-C";
  }
  return "?";
}

int polarity(FeatureType t) {
  switch (t) {
    case FeatureType::kPlusL:
    case FeatureType::kPlusP:
    case FeatureType::kPlusC: return 1;
    case FeatureType::kMinusL:
    case FeatureType::kMinusP:
    case FeatureType::kMinusC: return -1;
    case FeatureType::kNone: return 0;
  }
  return 0;
}

const core::ParamTable<FeatureOptions>& FeatureOptions::params() {
  using O = FeatureOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(diameter_px), "px", 5, 101, "receptive field diameter D (paper: 21)")
      .add(SLEIPNIR_PARAM(spacing_px), "px", 1, 101, "distance between field centres along a grid row (16 for D 21 is the paper's Fig. 2 density)")
      .add(SLEIPNIR_PARAM(grid), "tiling of the fields", {"hexagonal", "rectangular"})
      .add(SLEIPNIR_PARAM(min_contrast), "grey levels", 0.0, 255.0, "edges weaker than this are no feature")
      .add(SLEIPNIR_PARAM(two_d_ratio), "", 0.0, 1.0,
           "a field is C (both orientations) when its weaker contrast is at least this share of the stronger")
      .add(SLEIPNIR_PARAM(max_offset_share), "", 0.1, 2.0,
           "an edge counts in a field only within this share of the spacing from the centre (avoids double lines)")
      .add(SLEIPNIR_PARAM(decimation), "", 1, 4,
           "fields of diameter D / n on the image reduced n times (the paper decimated its large filters for speed)");
  return t;
}

FieldGrid FieldGrid::tile(int width_px, int height_px, int reach_px, int spacing_px, bool hexagonal) {
  FieldGrid g;
  g.hexagonal = hexagonal;
  g.spacing_x_px = std::max(1, spacing_px);
  g.spacing_y_px = hexagonal ? std::max(1, int(std::lround(spacing_px * std::sqrt(3.0) / 2.0))) : g.spacing_x_px;
  g.row_shift_px = hexagonal ? g.spacing_x_px / 2 : 0;
  g.origin_x_px = reach_px;
  g.origin_y_px = reach_px;
  const int span_x = width_px - 2 * reach_px - 1 - (hexagonal ? g.spacing_x_px / 2 : 0);
  const int span_y = height_px - 2 * reach_px - 1;
  g.cols = span_x < 0 ? 0 : span_x / g.spacing_x_px + 1;
  g.rows = span_y < 0 ? 0 : span_y / g.spacing_y_px + 1;
  return g;
}

FeatureMap upscale(const FeatureMap& reduced, int factor) {
  FeatureMap m = reduced;
  // A reduced pixel i covers full pixels [n i, n i + n), so its centre is at n i + (n - 1) / 2.
  const int half = (factor - 1) / 2;
  m.grid.origin_x_px = reduced.grid.origin_x_px * factor + half;
  m.grid.origin_y_px = reduced.grid.origin_y_px * factor + half;
  m.grid.spacing_x_px *= factor;
  m.grid.spacing_y_px *= factor;
  m.grid.row_shift_px *= factor;
  for (auto& f : m.fields) {
    f.offset_x_px = f.offset_x_px * float(factor) + (factor % 2 == 0 ? 0.5f : 0.0f) * (f.contrast_l != 0.0f);
    f.offset_y_px = f.offset_y_px * float(factor) + (factor % 2 == 0 ? 0.5f : 0.0f) * (f.contrast_p != 0.0f);
  }
  return m;
}

FieldFeature classify_field(const EdgeEstimate& normal, const EdgeEstimate& along, double min_contrast,
                            double two_d_ratio, double max_offset_px) {
  FieldFeature f;
  const bool l = normal.valid && std::fabs(normal.offset_px) <= max_offset_px && std::fabs(normal.contrast) >= min_contrast;
  const bool p = along.valid && std::fabs(along.offset_px) <= max_offset_px && std::fabs(along.contrast) >= min_contrast;
  const float cl = l ? std::clamp(normal.contrast, -255.0f, 255.0f) : 0.0f;
  const float cp = p ? std::clamp(along.contrast, -255.0f, 255.0f) : 0.0f;
  if (l) f.offset_x_px = normal.offset_px;
  if (p) f.offset_y_px = along.offset_px;
  f.contrast_l = cl;
  f.contrast_p = cp;
  if (l && p) {
    const double weak = std::min(std::fabs(cl), std::fabs(cp)), strong = std::max(std::fabs(cl), std::fabs(cp));
    if (weak >= two_d_ratio * strong) {
      f.type = cl > 0 ? FeatureType::kPlusC : FeatureType::kMinusC;
      return f;
    }
    if (std::fabs(cl) >= std::fabs(cp)) {
      f.type = cl > 0 ? FeatureType::kPlusL : FeatureType::kMinusL;
      f.contrast_p = 0.0f;
      f.offset_y_px = 0.0f;
    } else {
      f.type = cp > 0 ? FeatureType::kPlusP : FeatureType::kMinusP;
      f.contrast_l = 0.0f;
      f.offset_x_px = 0.0f;
    }
    return f;
  }
  if (l) f.type = cl > 0 ? FeatureType::kPlusL : FeatureType::kMinusL;
  if (p) f.type = cp > 0 ? FeatureType::kPlusP : FeatureType::kMinusP;
  return f;
}

FieldGrid feature_grid(int width_px, int height_px, const ReceptiveFieldBank& bank, const FeatureOptions& options) {
  return FieldGrid::tile(width_px, height_px, bank.reach_px(), options.spacing_px, options.grid != "rectangular");
}

void detect_features(const cv::Mat& image, const ReceptiveFieldBank& bank, const FeatureOptions& options,
                     FeatureMap& out, int row_begin, int row_end) {
  if (out.grid.size() == 0 || out.fields.size() != std::size_t(out.grid.size())) {
    out.grid = feature_grid(image.cols, image.rows, bank, options);
    out.fields.assign(std::size_t(out.grid.size()), FieldFeature{});
  }
  const FieldGrid& g = out.grid;
  if (row_end < 0 || row_end > g.rows) row_end = g.rows;
  const double max_offset = std::min(options.max_offset_share * g.spacing_x_px, bank.table().trusted_offset_px());
  // Pairs too weak to be an edge of min_contrast anywhere in range skip the phase lookup.
  const double floor_mag = options.min_contrast * bank.table().min_unit_magnitude(max_offset);
  const float floor_sq = float(floor_mag * floor_mag);
  for (int r = row_begin; r < row_end; ++r) {
    const int cy = g.centre_y(r);
    for (int c = 0; c < g.cols; ++c) {
      const FilterResponse resp = bank.respond(image, g.centre_x(r, c), cy);
      const bool weak_n = resp.odd_normal * resp.odd_normal + resp.even_normal * resp.even_normal < floor_sq;
      const bool weak_a = resp.odd_along * resp.odd_along + resp.even_along * resp.even_along < floor_sq;
      FieldFeature& f = out.fields[std::size_t(g.index(r, c))];
      if (weak_n && weak_a) {
        f = FieldFeature{};
        continue;
      }
      f = classify_field(weak_n ? EdgeEstimate{} : bank.edge_normal(resp), weak_a ? EdgeEstimate{} : bank.edge_along(resp),
                         options.min_contrast, options.two_d_ratio, max_offset);
    }
  }
}

}  // namespace sleipnir::perception
