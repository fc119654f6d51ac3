#pragma once
// Line segments of the non-pixel method (Folsom 2007, section II.A): the image is tiled by a grid
// of overlapping receptive fields (hexagonal by default) and each field is classified from its
// two odd/even pairs as no feature, a line perpendicular to the epipolar line (L), a line
// parallel to it (P) or both (C, a two-dimensional feature), each with its polarity.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/receptive_field.hpp"

namespace sleipnir::perception {

/// Table 1's feature types. "+" is dark-to-light along +x for L and C, along +y for P.
enum class FeatureType : std::uint8_t { kNone = 0, kPlusL, kMinusL, kPlusP, kMinusP, kPlusC, kMinusC };

const char* to_string(FeatureType t);
/// L or C: a field with a significant component perpendicular to the epipolar line (a stereo feature).
inline bool has_stereo_component(FeatureType t) {
  return t == FeatureType::kPlusL || t == FeatureType::kMinusL || t == FeatureType::kPlusC || t == FeatureType::kMinusC;
}
/// P or C: a field with a component parallel to the epipolar line.
inline bool has_parallel_component(FeatureType t) {
  return t == FeatureType::kPlusP || t == FeatureType::kMinusP || t == FeatureType::kPlusC || t == FeatureType::kMinusC;
}
/// +1 for the "+" types, -1 for the "-" types, 0 for none.
int polarity(FeatureType t);

/// How the image is tiled and how fields are classified.
struct FeatureOptions {
  int diameter_px = 21;
  int spacing_px = 16;
  std::string grid = "hexagonal";
  double min_contrast = 12.0;
  double two_d_ratio = 0.5;
  double max_offset_share = 0.6;
  int decimation = 2;

  static const core::ParamTable<FeatureOptions>& params();
};

/// The grid of field centres (integer pixels) over an image.
struct FieldGrid {
  int rows = 0;
  int cols = 0;
  int spacing_x_px = 0;
  int spacing_y_px = 0;
  int origin_x_px = 0;
  int origin_y_px = 0;
  bool hexagonal = true;
  int row_shift_px = 0;  // odd rows of a hexagonal grid are shifted this far along x

  static FieldGrid tile(int width_px, int height_px, int reach_px, int spacing_px, bool hexagonal);
  int index(int row, int col) const { return row * cols + col; }
  int size() const { return rows * cols; }
  int centre_x(int row, int col) const {
    return origin_x_px + col * spacing_x_px + ((row & 1) ? row_shift_px : 0);
  }
  int centre_y(int row) const { return origin_y_px + row * spacing_y_px; }
};

/// One classified field.
struct FieldFeature {
  FeatureType type = FeatureType::kNone;
  float offset_x_px = 0.0f;   // edge perpendicular to the epipolar line: offset from the centre along x
  float offset_y_px = 0.0f;   // edge parallel to it: offset along y
  float contrast_l = 0.0f;    // signed contrast of the L component (0 when none)
  float contrast_p = 0.0f;    // signed contrast of the P component (0 when none)
  /// The contrast S of eq. (1): the L component for L and C, the P component for P, 0 for none.
  float strength() const {
    return has_stereo_component(type) ? contrast_l : (has_parallel_component(type) ? contrast_p : 0.0f);
  }
};

/// The classified fields of one image.
struct FeatureMap {
  FieldGrid grid;
  std::vector<FieldFeature> fields;  // grid.index(row, col)
  const FieldFeature& at(int row, int col) const { return fields[std::size_t(grid.index(row, col))]; }
  /// The edge position in image pixels (x from the L component, y from the P component, centre otherwise).
  float edge_x(int row, int col) const { return float(grid.centre_x(row, col)) + at(row, col).offset_x_px; }
  float edge_y(int row, int col) const { return float(grid.centre_y(row)) + at(row, col).offset_y_px; }
};

/// The feature map of an image reduced `factor` times, in the full image's pixels.
FeatureMap upscale(const FeatureMap& reduced, int factor);

/// Classifies one field from its two edge estimates (the law of II.A; no allocation).
FieldFeature classify_field(const EdgeEstimate& normal, const EdgeEstimate& along, double min_contrast,
                            double two_d_ratio, double max_offset_px);

/// Tiles `image` (CV_32FC1) with `bank`'s fields and classifies each; rows [row_begin, row_end)
/// of the grid only when given (for splitting the work between threads).
void detect_features(const cv::Mat& image, const ReceptiveFieldBank& bank, const FeatureOptions& options,
                     FeatureMap& out, int row_begin = 0, int row_end = -1);
/// The grid detect_features uses for an image of this size.
FieldGrid feature_grid(int width_px, int height_px, const ReceptiveFieldBank& bank, const FeatureOptions& options);

}  // namespace sleipnir::perception
