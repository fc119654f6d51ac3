#pragma once
// Polylines of the non-pixel method (Folsom 2007, sections II.C to II.E): chains of adjacent
// fields of compatible orientation, polarity and disparity, grown in each image separately;
// matched between the images by splitting until each polyline matches one other; unknown
// disparities filled from the polyline's known points; converted to metres and simplified by
// dropping a vertex B where |AC| is close to |AB| + |BC| (Latecki et al., the paper's [23]).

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

  static const core::ParamTable<PolylineOptions>& params();
};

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

/// II.D: makes each polyline of `left` match at most one of `right` and vice versa. `left_partner`
/// gives, per left field, the matched right field (-1 none). Splits polylines in place and sets `partner`.
void match_polylines(std::vector<Polyline>& left, std::vector<Polyline>& right, const std::vector<int>& left_partner,
                     int right_field_count, const PolylineOptions& options);

/// Fills unknown disparities from the known points on the polyline (linear along the chain,
/// constant beyond its last known point). A polyline with no known point stays unknown.
void fill_disparities(Polyline& polyline);

/// II.E: drops vertex B of each triple A, B, C while |AB| + |BC| - |AC| < tolerance_m.
std::vector<Eigen::Vector3d> simplify_polyline(const std::vector<Eigen::Vector3d>& points, double tolerance_m);

/// II.E: the polylines with a disparity, in metres and simplified.
std::vector<Polyline3d> polylines_to_metres(const std::vector<Polyline>& polylines, const RectifiedStereo& geometry,
                                            double tolerance_m);

}  // namespace sleipnir::perception
