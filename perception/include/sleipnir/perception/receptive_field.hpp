#pragma once
// Receptive fields of the non-pixel stereo method (T. C. Folsom, "Non-pixel Robot Stereo",
// CIISP 2007, section II.A; filters from Folsom and Pinter, PAMI 1998): a circular field of
// diameter D holds four windowed-polynomial filters, an odd (first-order) and an even
// (second-order, zero-mean) filter for each of two orientations. The "normal" pair varies along
// the epipolar line (image x) and so responds to edges perpendicular to it; the "along" pair
// varies across it (image y) and responds to edges parallel to it.
//
// Under the paper's assumption that a field sees one ideal step edge (two half planes), the
// phase of an odd/even pair gives the edge's subpixel offset from the field centre, through a
// table computed once from the filters' own responses to ideal half-plane edges, and the
// magnitude gives its contrast.

#include <vector>

#include <opencv2/core.hpp>

namespace sleipnir::perception {

/// The four filter responses of one field.
struct FilterResponse {
  float odd_normal = 0.0f;   // first order in x: edges perpendicular to the epipolar line
  float even_normal = 0.0f;  // second order in x, zero mean
  float odd_along = 0.0f;    // first order in y: edges parallel to the epipolar line
  float even_along = 0.0f;   // second order in y, zero mean
};

/// An ideal step edge seen by one odd/even pair.
struct EdgeEstimate {
  float offset_px = 0.0f;  // signed distance of the edge from the field centre along the pair's axis
  float contrast = 0.0f;   // step height in grey levels; > 0 dark-to-light along +axis, < 0 light-to-dark
  bool valid = false;      // false when no edge, or it lies outside the table's trusted range
};

/// The phase-to-offset law of one odd/even pair: a table of the phase atan(E/O) of the pair's
/// response to a unit step at offsets across the field, and its inverse.
class PhaseOffsetTable {
 public:
  PhaseOffsetTable() = default;
  /// `odd_profile`/`even_profile` are the filters summed across the edge direction (one value per
  /// pixel column, index 0 at offset -radius_px); the table samples edge offsets every `step_px`.
  PhaseOffsetTable(const std::vector<double>& odd_profile, const std::vector<double>& even_profile, double step_px);

  /// Offset and contrast of the edge from a pair's responses (pure lookup, no allocation).
  EdgeEstimate estimate(float odd, float even) const;
  /// The pair's response to a unit dark-to-light step at `offset_px` (for tests and pictures).
  void unit_response(double offset_px, double& odd, double& even) const;
  /// Largest |offset| the table inverts (the phase is monotonic up to here).
  double trusted_offset_px() const { return trusted_px_; }
  /// The smallest response magnitude of a unit step within |offset| <= max_offset_px: a pair
  /// whose magnitude is below c times this cannot be an edge of contrast c there (a quick reject).
  double min_unit_magnitude(double max_offset_px) const;

 private:
  std::vector<double> odd_profile_, even_profile_;
  int half_ = 0;
  std::vector<float> phase_, offset_, magnitude_;  // increasing phase, its offset, the unit magnitude there
  // Where to start looking for a phase: the first sample above each of equal steps of phase, so that
  // estimate() walks a sample or two instead of bisecting the whole table.
  std::vector<int> bucket_first_;
  float bucket_scale_ = 0.0f;  // buckets per radian
  double trusted_px_ = 0.0;
};

/// The four filters of a field of one diameter, sampled on the pixel grid (centre on a pixel).
class ReceptiveFieldBank {
 public:
  explicit ReceptiveFieldBank(int diameter_px = 21);

  int diameter_px() const { return diameter_px_; }
  /// Pixels from the centre to the last non-zero tap.
  int reach_px() const { return reach_; }
  /// Correlates the four filters with `image` (CV_32FC1) at integer centre (cx, cy); the whole
  /// field must lie inside the image (cx, cy at least reach_px() from every border).
  FilterResponse respond(const cv::Mat& image, int cx, int cy) const;
  /// Edge perpendicular to the epipolar line (offset along x) from the normal pair.
  EdgeEstimate edge_normal(const FilterResponse& r) const { return table_.estimate(r.odd_normal, r.even_normal); }
  /// Edge parallel to the epipolar line (offset along y) from the along pair.
  EdgeEstimate edge_along(const FilterResponse& r) const { return table_.estimate(r.odd_along, r.even_along); }

  const PhaseOffsetTable& table() const { return table_; }
  /// One filter as a (2 reach + 1)^2 CV_32FC1 kernel: 0 odd normal, 1 even normal, 2 odd along, 3 even along.
  cv::Mat kernel(int which) const;

 private:
  int diameter_px_;
  int reach_;
  int side_;
  std::vector<float> taps_;  // interleaved (odd_n, even_n, odd_a, even_a) per tap, row-major over the square
  std::vector<int> row_begin_, row_end_;  // the circle's extent in each kernel row
  PhaseOffsetTable table_;
};

/// The radial window of the filters: (1 - (r/R)^2)^2 inside the circle of radius R, 0 outside.
double receptive_field_window(double r_px, double radius_px);

}  // namespace sleipnir::perception
