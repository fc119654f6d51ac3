#pragma once
// Polylines of the non-pixel method (Folsom 2007, sections II.C to II.E), in the paper's order:
//
//   II.C  grow_polylines          chains of adjacent fields of compatible orientation, polarity and
//                                 disparity, grown in each image separately;
//   II.D  tally_correspondences   per polyline, how many of its vertices match each polyline of the
//                                 other view ("lower curve 5 matches five points on upper curve 4,
//                                 three on 84, ...");
//         merge_matched_polylines first remedy: the other view's polylines that one polyline matches
//                                 are combined where they continue each other end to end;
//         readjust_matches        second remedy: the vertices matched off the main partner are
//                                 re-matched on it at the disparity its other matches give
//                                 (readjust_tolerance_px, off by default);
//         split_polylines         last remedy: a polyline is split into runs of one partner each;
//                                 the three repeated (match_polylines) until each polyline matches one;
//         reassemble_fragments    the pieces rejoined where they continue each other and their
//                                 partners do too (or one has none), so one-to-one still holds
//                                 (reassemble, off by default);
//         join_unmatched_polylines a polyline with no stereo of its own (typically one along the
//                                 epipolar line) takes the disparity of a polyline touching its ends
//                                 (join_unmatched_reach_fields, off by default);
//         fill_disparities        unknown disparities filled from the known points of the polyline;
//   II.E  smooth_disparities      depth kept smooth along each line (a running median,
//                                 smooth_radius_vertices);
//         polylines_to_metres     the reference view's polylines in metres, simplified by dropping a
//                                 vertex B where |AC| is close to |AB| + |BC| (Latecki et al., [23]).
//
// Where this departs from the paper:
// - II.C joins neighbours close in disparity only (the paper: "in disparity or depth").
// - II.D "changing the previously identified matches" is done twice: readjust_matches (above),
//   and split_polylines dropping a lone match that disagrees with both neighbours on its line.
//   The repetition stops when every polyline matches at most one other, or after kMaxMatchPasses.
// - II.D "joined with a nearby polyline": join_unmatched_polylines gives the unmatched polyline the
//   disparities of the polylines touching its ends (then filled along it) instead of splicing the
//   two chains into one list, since a Polyline keeps one run and one polarity.
// - II.E "if they differ, one must be selected": the reference (left) view's polylines are always
//   the ones selected; the other view's serve the matching only.
// - II.E "depth smooth": the disparity is smoothed (a median over 2 r + 1 vertices, which keeps a
//   straight ramp and a step exact and removes a lone outlier), not the depth; along one line the
//   two differ little, and disparity is what the rest of the stack reads.
// - The steps that are off by default each made the polylines worse on the shared Middlebury and
//   KITTI pairs with the accurate preset: the share of vertices with a disparity more than 1 px off
//   rose (reassembly and joining also gave a disparity to many vertices that had none). The paper
//   gives no figure for any of these steps.
// - The polylines change only the polylines: the matched points (SparseStereoResult::matches)
//   keep their own disparities, and the disparity image holds them unless raster = polylines.
// The isolated stereo's own departures (the window's orientation, the shift step) are in
// sparse_match.hpp; the paper preset's handling of rough matches in sparse_stereo.hpp.

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/sparse_features.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

struct PolylineOptions {
  double max_disparity_jump_px = 2.0;
  int min_vertices = 2;
  double simplify_tolerance_m = 0.02;
  // The II.D / II.E steps below are each behind their own parameter. Off by default: those that
  // made the polylines' vertices worse on the shared pairs (readjust, reassemble, join unmatched;
  // bad > 1 px over the vertices with a disparity, `sleipnir stereo --json`'s polyline_bad1).
  bool merge_matched = true;
  double readjust_tolerance_px = 0.0;  // 1.0 px to use it
  bool reassemble = false;
  int join_gap_fields = 1;
  double join_unmatched_reach_fields = 0.0;  // 1.5 fields to use it
  int smooth_radius_vertices = 1;

  static const core::ParamTable<PolylineOptions>& params();
};

/// II.D's repetition of merge, readjust and split stops here if it has not reached one-to-one.
inline constexpr int kMaxMatchPasses = 8;

struct PolylineVertex {
  int field = -1;        // index in the view's feature grid
  float x_px = 0.0f;     // edge position in the image
  float y_px = 0.0f;
  float disparity_px = std::numeric_limits<float>::quiet_NaN();  // NaN = unknown
  bool measured = false;  // the disparity comes from a match at this field (not filled in)
};

/// How a polyline runs: across the epipolar line (made of L fields, grown from row to row) or along it (P).
enum class PolylineRun { kAcross, kAlong };

struct Polyline {
  std::vector<PolylineVertex> vertices;
  PolylineRun run = PolylineRun::kAcross;
  int polarity = 0;    // +1 / -1 of the fields' edge
  int partner = -1;    // index of the matching polyline in the other view, -1 if none
  bool has_disparity() const;
};

/// A polyline in metres in the reference camera frame (x right, y down, z forward).
struct Polyline3d {
  std::vector<Eigen::Vector3d> vertices_m;
  int source = -1;  // index of the image polyline
};

/// II.C: grows polylines over `features`; `disparity_px` is per field (NaN where unknown).
std::vector<Polyline> grow_polylines(const FeatureMap& features, const std::vector<float>& disparity_px,
                                     const PolylineOptions& options);

/// Per field of a view, the polyline holding it (-1 none).
std::vector<int> polyline_of_field(const std::vector<Polyline>& lines, int field_count);

/// One entry of a polyline's tally: `vertices` of it match fields of the other view's `polyline`.
struct PolylineTally {
  int polyline = -1;
  int vertices = 0;
};
/// II.D: per polyline of `mine`, the polylines of the other view its vertices match (through
/// `partner_of_field`, -1 none), most matched first (ties: lower index first).
std::vector<std::vector<PolylineTally>> tally_correspondences(const std::vector<Polyline>& mine,
                                                              const std::vector<int>& partner_of_field,
                                                              const std::vector<int>& other_polyline_of_field);

/// Where two polylines continue each other: the end of `a` (back or front) next to the end of `b`.
struct PolylineJoint {
  bool joins = false;
  bool a_back = true;   // a's last vertex (else its first)
  bool b_front = true;  // b's first vertex (else its last)
};
/// Whether `b` continues `a` end to end: same run and polarity; the two ends at most
/// 1 + `gap_fields` grid steps apart along the run and one step across it, each beyond the other
/// polyline's end; known disparities at the two ends within `max_jump_px`.
PolylineJoint find_joint(const Polyline& a, const Polyline& b, const FieldGrid& grid, int gap_fields, double max_jump_px);
/// `a` followed by `b` through `joint` (b reversed where needed); keeps a's run, polarity and partner.
Polyline join_polylines(const Polyline& a, const Polyline& b, const PolylineJoint& joint);

/// II.D, first remedy: where a polyline of `mine` matches several polylines of `other`, those of
/// them that continue each other (find_joint) are combined into one, in `other`. Returns the
/// merges made; `other` loses the merged-away polylines (indices change).
int merge_matched_polylines(const std::vector<Polyline>& mine, const std::vector<int>& partner_of_field,
                            std::vector<Polyline>& other, int other_field_count, const FieldGrid& grid,
                            const PolylineOptions& options);

/// II.D, second remedy: each vertex of `line` matched to a polyline other than `main_partner` is
/// re-matched to the field of `other[main_partner]` on its grid row whose edge lies within
/// `tolerance_px` of where the disparity of its main-partner matches (interpolated along the line)
/// puts it, if that field is free. `dir` is -1 for the left view (its match lies at x - d), +1 for
/// the right. Updates both partner maps and both polylines' disparities. Returns the vertices re-matched.
int readjust_matches(Polyline& line, int main_partner, std::vector<Polyline>& other, std::vector<int>& partner_of_field,
                     std::vector<int>& other_partner_of_field, const std::vector<int>& other_polyline_of_field,
                     const FieldGrid& grid, int dir, double tolerance_px);

/// II.D, last remedy: each polyline of `lines` is split into runs whose matched vertices point at
/// one polyline of the other view. A lone match disagreeing with both neighbours (and nowhere else
/// on its line) is dropped instead (both partner maps cleared). Pieces shorter than `min_vertices` go.
void split_polylines(std::vector<Polyline>& lines, std::vector<int>& partner_of_field, std::vector<int>& other_partner_of_field,
                     const std::vector<int>& other_polyline_of_field, int min_vertices);

/// II.D: makes each polyline of `left` match at most one of `right` and vice versa (merge,
/// readjust, split, repeated) and sets `partner` both ways. `left_partner` gives, per left field,
/// the matched right field (-1 none); the field matches it changes stay inside.
void match_polylines(std::vector<Polyline>& left, std::vector<Polyline>& right, const std::vector<int>& left_partner,
                     const FieldGrid& grid, const PolylineOptions& options);

/// II.D: joins the polylines of `left` that continue each other (find_joint) when they have the
/// same partner, or one has none, or their partners continue each other in `right` too (then
/// those are joined as well); the same for `right`. Partners stay one-to-one. Returns the joins made.
int reassemble_fragments(std::vector<Polyline>& left, std::vector<Polyline>& right, const FieldGrid& grid,
                         const PolylineOptions& options);

/// II.D: each polyline with no known disparity takes, at each end, the disparity of the nearest
/// vertex with one (of another polyline) within `reach_fields` grid spacings of that end (not
/// marked measured). Returns the polylines given a disparity. Run before fill_disparities.
int join_unmatched_polylines(std::vector<Polyline>& lines, const FieldGrid& grid, double reach_fields);

/// Fills unknown disparities from the known points on the polyline (linear along the chain,
/// constant beyond its last known point). A polyline with no known point stays unknown.
void fill_disparities(Polyline& polyline);

/// II.E: each known disparity replaced by the median of the known ones within `radius` vertices
/// along the chain (0: unchanged).
void smooth_disparities(Polyline& polyline, int radius);

/// II.E: drops vertex B of each triple A, B, C while |AB| + |BC| - |AC| < tolerance_m.
std::vector<Eigen::Vector3d> simplify_polyline(const std::vector<Eigen::Vector3d>& points, double tolerance_m);

/// II.E: the polylines with a disparity, in metres and simplified.
std::vector<Polyline3d> polylines_to_metres(const std::vector<Polyline>& polylines, const RectifiedStereo& geometry,
                                            double tolerance_m);

}  // namespace sleipnir::perception
