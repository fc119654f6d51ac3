#pragma once
// Isolated stereo of the non-pixel method (Folsom 2007, section II.B): a window of 5 x 3 fields
// around each stereo feature is slid along the epipolar line over h grid positions and scored
// against the other image's fields with Table 1 and equation (1); the match is done both ways,
// uniqueness keeps the stronger of two competing matches, and disparity comes from the two
// edges' subpixel positions where both fields are L or C, from the window's shift otherwise.
//
// Where this departs from the paper:
// - The window's orientation to the epipolar line. The paper's epipolar lines are vertical (the
//   mirror box puts its views one above the other) and its window is "a width of five columns and
//   height three": five fields across the epipolar line, three along it. Here every pair is
//   matched with its epipolar lines along the rows (the mirror box's views are transposed,
//   mirror_box.hpp), and window_cols = 5 counts fields along the epipolar line, window_rows = 3
//   across it: the paper's window turned through 90 degrees against the epipolar line. The
//   paper's orientation is window_cols = 3, window_rows = 5.
// - The shift step. The paper slides the window over h = 5 positions for a 105 px range with
//   21 px fields, one field diameter a step. Here one step is one grid column (spacing_x_px,
//   smaller than the diameter where fields overlap: 16 px for the paper preset's 21 px fields),
//   over ceil(max_disparity_px / spacing_x_px) + 1 positions: 8 (0 to 112 px) for the paper
//   preset's 105 px, a finer search than the paper's.

#include <utility>
#include <vector>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/sparse_features.hpp"

namespace sleipnir::perception {

/// Table 1: the type-match score of a field of type `a` in one image against type `b` in the other.
int type_match_score(FeatureType a, FeatureType b);

/// Equation (1): Type_match - W * |S_a - S_b| / 255, contrasts S in [-255, 255].
inline double point_match_score(FeatureType a, float strength_a, FeatureType b, float strength_b,
                                double contrast_weight) {
  const float diff = strength_a > strength_b ? strength_a - strength_b : strength_b - strength_a;
  return type_match_score(a, b) - contrast_weight * diff / 255.0;
}

struct IsolatedStereoOptions {
  int window_cols = 5;
  int window_rows = 3;
  double contrast_weight = 3.0;
  double max_disparity_px = 105.0;

  static const core::ParamTable<IsolatedStereoOptions>& params();
};

/// The match of one field of the view being matched.
struct FieldMatch {
  float disparity_px = 0.0f;   // >= 0, valid when `matched`
  float score = 0.0f;          // the window's summed eq. (1) score
  int shift = -1;              // window shift in grid columns
  int partner = -1;            // index of the corresponding field in the other view; -1 when rough
  bool matched = false;
  bool mutual = false;         // both directions chose each other
};

/// The window score of `from`'s field (row, col) against `to` with the window shifted by
/// `shift` grid columns in direction `dir` (-1: to the left, as from the left view to the right).
double window_score(const FeatureMap& from, const FeatureMap& to, int row, int col, int shift, int dir,
                    const IsolatedStereoOptions& options);

/// Both views' isolated matches (left = reference: right point = left point - d).
struct IsolatedStereo {
  std::vector<FieldMatch> left;   // per left field
  std::vector<FieldMatch> right;  // per right field
};

/// Runs II.B on two feature maps with the same grid. Rows [row_begin, row_end) of the one-way
/// searches can be split between threads with `search_one_way`; `isolated_stereo` does it all.
IsolatedStereo isolated_stereo(const FeatureMap& left, const FeatureMap& right, const IsolatedStereoOptions& options);

/// One direction of the search: each stereo feature of `from` gets its best shift (no uniqueness yet).
/// `range_px`, when given, limits each field's disparities to [first, second] (empty when
/// first > second): the coarse-to-fine prefilter.
void search_one_way(const FeatureMap& from, const FeatureMap& to, int dir, const IsolatedStereoOptions& options,
                    std::vector<FieldMatch>& out, int row_begin = 0, int row_end = -1,
                    const std::vector<std::pair<float, float>>* range_px = nullptr);
/// Enforces uniqueness between the two one-way results and sets the disparities (in place).
void resolve_matches(const FeatureMap& left, const FeatureMap& right, IsolatedStereo& matches);

}  // namespace sleipnir::perception
