#include "sleipnir/perception/polyline.hpp"

#include <algorithm>
#include <cmath>

namespace sleipnir::perception {

const core::ParamTable<PolylineOptions>& PolylineOptions::params() {
  using O = PolylineOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(max_disparity_jump_px), "px", 0.0, 100.0,
           "neighbouring fields whose known disparities differ by more do not join")
      .add(SLEIPNIR_PARAM(min_vertices), "", 1, 1000, "shorter chains are dropped")
      .add(SLEIPNIR_PARAM(simplify_tolerance_m), "m", 0.0, 10.0,
           "drop vertex B when |AB| + |BC| - |AC| is below this");
  return t;
}

bool Polyline::has_disparity() const {
  return std::any_of(vertices.begin(), vertices.end(), [](const PolylineVertex& v) { return std::isfinite(v.disparity_px); });
}

namespace {

int part_polarity(const FieldFeature& f, PolylineRun run) {
  const float c = run == PolylineRun::kAcross ? f.contrast_l : f.contrast_p;
  return c > 0 ? 1 : (c < 0 ? -1 : 0);
}

bool fits_run(const FieldFeature& f, PolylineRun run) {
  return run == PolylineRun::kAcross ? has_stereo_component(f.type) : has_parallel_component(f.type);
}

struct Grower {
  const FeatureMap& fm;
  const std::vector<float>& disp;
  const PolylineOptions& o;
  std::vector<char>& used;

  PolylineVertex vertex(int idx) const {
    const int r = idx / fm.grid.cols, c = idx % fm.grid.cols;
    PolylineVertex v;
    v.field = idx;
    v.x_px = fm.edge_x(r, c);
    v.y_px = fm.edge_y(r, c);
    v.disparity_px = disp[std::size_t(idx)];
    v.measured = std::isfinite(v.disparity_px);
    return v;
  }

  bool compatible(int from, int to, PolylineRun run, int pol) const {
    if (used[std::size_t(to)]) return false;
    const FieldFeature& f = fm.fields[std::size_t(to)];
    if (!fits_run(f, run) || part_polarity(f, run) != pol) return false;
    const float a = disp[std::size_t(from)], b = disp[std::size_t(to)];
    return !(std::isfinite(a) && std::isfinite(b) && std::fabs(a - b) > o.max_disparity_jump_px);
  }

  // The next field continuing the chain from `idx` in direction `step` (+1 / -1).
  int next(int idx, PolylineRun run, int pol, int step) const {
    const FieldGrid& g = fm.grid;
    const int r = idx / g.cols, c = idx % g.cols;
    const FieldFeature& here = fm.fields[std::size_t(idx)];
    const FeatureType want = here.type;
    int best = -1;
    double best_cost = 1e30;
    const auto consider = [&](int rr, int cc, double reach) {
      if (rr < 0 || rr >= g.rows || cc < 0 || cc >= g.cols) return;
      const int j = g.index(rr, cc);
      if (!compatible(idx, j, run, pol)) return;
      // Distance of the neighbour's edge from the line's continuation, plus a preference for
      // keeping the same field type.
      const double dev = run == PolylineRun::kAcross ? std::fabs(fm.edge_x(rr, cc) - fm.edge_x(r, c))
                                                    : std::fabs(fm.edge_y(rr, cc) - fm.edge_y(r, c));
      if (dev > reach) return;
      const double cost = dev + (fm.fields[std::size_t(j)].type == want ? 0.0 : 0.25 * reach);
      if (cost < best_cost) {
        best_cost = cost;
        best = j;
      }
    };
    if (run == PolylineRun::kAcross) {
      const double reach = 1.0 * g.spacing_x_px;
      for (int dc = -1; dc <= 1; ++dc) consider(r + step, c + dc, reach);
    } else {
      const double reach = 1.0 * g.spacing_y_px;
      consider(r, c + step, reach);
      // In a hexagonal grid the upper and lower neighbours ahead are half a spacing along.
      const int shift_odd = g.hexagonal ? (step > 0 ? ((r & 1) ? 1 : 0) : ((r & 1) ? 0 : -1)) : step;
      consider(r - 1, c + shift_odd, reach);
      consider(r + 1, c + shift_odd, reach);
    }
    return best;
  }

  Polyline grow(int seed, PolylineRun run) {
    Polyline p;
    p.run = run;
    p.polarity = part_polarity(fm.fields[std::size_t(seed)], run);
    used[std::size_t(seed)] = 1;
    std::vector<PolylineVertex> forward{vertex(seed)}, backward;
    for (int step : {+1, -1}) {
      int at = seed;
      auto& out = step > 0 ? forward : backward;
      while (true) {
        const int n = next(at, run, p.polarity, step);
        if (n < 0) break;
        used[std::size_t(n)] = 1;
        out.push_back(vertex(n));
        at = n;
      }
    }
    p.vertices.assign(backward.rbegin(), backward.rend());
    p.vertices.insert(p.vertices.end(), forward.begin(), forward.end());
    return p;
  }
};

}  // namespace

std::vector<Polyline> grow_polylines(const FeatureMap& features, const std::vector<float>& disparity_px,
                                     const PolylineOptions& options) {
  std::vector<char> used(features.fields.size(), 0);
  Grower g{features, disparity_px, options, used};
  std::vector<Polyline> out;
  // Lines across the epipolar line first (they carry the stereo), then those along it.
  for (PolylineRun run : {PolylineRun::kAcross, PolylineRun::kAlong}) {
    for (std::size_t i = 0; i < features.fields.size(); ++i) {
      if (used[i] || !fits_run(features.fields[i], run)) continue;
      Polyline p = g.grow(int(i), run);
      if (int(p.vertices.size()) >= options.min_vertices) {
        out.push_back(std::move(p));
      } else {
        for (const auto& v : p.vertices) used[std::size_t(v.field)] = 0;  // may still join a line of the other run
        if (run == PolylineRun::kAcross) continue;
      }
    }
  }
  return out;
}

namespace {

// Splits each polyline of `mine` into runs whose matched vertices all point at one polyline of
// the other view. A lone vertex that disagrees with both neighbours loses its match (the paper's
// "changing the previously identified matches") instead of splitting the line.
std::vector<Polyline> split_to_single_partner(const std::vector<Polyline>& mine, const std::vector<int>& vertex_target_of_field,
                                              const std::vector<int>& other_poly_of_field, std::vector<std::vector<int>>& targets_out,
                                              int min_vertices) {
  std::vector<Polyline> out;
  targets_out.clear();
  for (const Polyline& p : mine) {
    std::vector<int> target(p.vertices.size(), -1);
    for (std::size_t k = 0; k < p.vertices.size(); ++k) {
      const int f = vertex_target_of_field[std::size_t(p.vertices[k].field)];
      target[k] = f >= 0 ? other_poly_of_field[std::size_t(f)] : -1;
    }
    // Majority vote on isolated disagreements (chains are short: count by scanning).
    const auto votes_for = [&](int t) { return int(std::count(target.begin(), target.end(), t)); };
    for (std::size_t k = 0; k < target.size(); ++k) {
      if (target[k] < 0) continue;
      int prev = -1, next = -1;
      for (std::size_t a = k; a-- > 0;)
        if (target[a] >= 0) { prev = target[a]; break; }
      for (std::size_t a = k + 1; a < target.size(); ++a)
        if (target[a] >= 0) { next = target[a]; break; }
      if (prev >= 0 && prev == next && prev != target[k] && votes_for(target[k]) == 1) target[k] = -2;  // drop the match
    }
    Polyline piece;
    piece.run = p.run;
    piece.polarity = p.polarity;
    std::vector<int> piece_targets;
    int current = -1;
    const auto flush = [&] {
      if (!piece.vertices.empty()) {
        piece.partner = current;
        out.push_back(piece);
        targets_out.push_back(piece_targets);
      }
      piece.vertices.clear();
      piece_targets.clear();
    };
    for (std::size_t k = 0; k < p.vertices.size(); ++k) {
      const int t = target[k] >= 0 ? target[k] : -1;
      if (t >= 0 && current >= 0 && t != current) {
        flush();
        current = -1;
      }
      if (t >= 0) current = t;
      PolylineVertex v = p.vertices[k];
      if (target[k] == -2) {
        v.disparity_px = std::numeric_limits<float>::quiet_NaN();
        v.measured = false;
      }
      piece.vertices.push_back(v);
      piece_targets.push_back(t);
    }
    flush();
  }
  // Drop pieces too short to be lines, keeping their indices consistent.
  std::vector<Polyline> kept;
  std::vector<std::vector<int>> kept_targets;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (int(out[i].vertices.size()) < min_vertices) continue;
    kept.push_back(std::move(out[i]));
    kept_targets.push_back(std::move(targets_out[i]));
  }
  targets_out = std::move(kept_targets);
  return kept;
}

std::vector<int> poly_of_field(const std::vector<Polyline>& polys, int field_count) {
  std::vector<int> of(std::size_t(field_count), -1);
  for (std::size_t i = 0; i < polys.size(); ++i)
    for (const auto& v : polys[i].vertices) of[std::size_t(v.field)] = int(i);
  return of;
}

}  // namespace

void match_polylines(std::vector<Polyline>& left, std::vector<Polyline>& right, const std::vector<int>& left_partner,
                     int right_field_count, const PolylineOptions& options) {
  const int left_field_count = int(left_partner.size());
  std::vector<int> right_partner(std::size_t(right_field_count), -1);
  for (std::size_t i = 0; i < left_partner.size(); ++i)
    if (left_partner[i] >= 0) right_partner[std::size_t(left_partner[i])] = int(i);
  std::vector<std::vector<int>> targets;
  // Split until one-to-one: left pieces against right lines, then right lines against the left pieces.
  for (int pass = 0; pass < 3; ++pass) {
    left = split_to_single_partner(left, left_partner, poly_of_field(right, right_field_count), targets, options.min_vertices);
    right = split_to_single_partner(right, right_partner, poly_of_field(left, left_field_count), targets, options.min_vertices);
  }
  // Partners must agree both ways; where they do not, the left piece keeps its own disparities unmatched.
  const auto right_of = poly_of_field(right, right_field_count);
  std::vector<int> seen;
  for (auto& p : left) {
    seen.clear();
    for (const auto& v : p.vertices) {
      const int f = left_partner[std::size_t(v.field)];
      if (f >= 0 && right_of[std::size_t(f)] >= 0) seen.push_back(right_of[std::size_t(f)]);
    }
    p.partner = -1;
    int best = 0;
    for (int poly : seen) {
      const int n = int(std::count(seen.begin(), seen.end(), poly));
      if (n > best) {
        best = n;
        p.partner = poly;
      }
    }
  }
  for (auto& p : right) p.partner = -1;
  for (std::size_t i = 0; i < left.size(); ++i)
    if (left[i].partner >= 0) right[std::size_t(left[i].partner)].partner = int(i);
}

void fill_disparities(Polyline& p) {
  auto& v = p.vertices;
  int last = -1;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (!std::isfinite(v[k].disparity_px)) continue;
    if (last < 0) {
      for (std::size_t a = 0; a < k; ++a) v[a].disparity_px = v[k].disparity_px;
    } else {
      const float d0 = v[std::size_t(last)].disparity_px, d1 = v[k].disparity_px;
      for (std::size_t a = std::size_t(last) + 1; a < k; ++a) {
        const float t = float(a - std::size_t(last)) / float(k - std::size_t(last));
        v[a].disparity_px = d0 + t * (d1 - d0);
      }
    }
    last = int(k);
  }
  if (last >= 0)
    for (std::size_t a = std::size_t(last) + 1; a < v.size(); ++a) v[a].disparity_px = v[std::size_t(last)].disparity_px;
}

std::vector<Eigen::Vector3d> simplify_polyline(const std::vector<Eigen::Vector3d>& pts, double tolerance_m) {
  if (pts.size() <= 2) return pts;
  std::vector<Eigen::Vector3d> out{pts.front()};
  for (std::size_t k = 1; k + 1 < pts.size(); ++k) {
    const Eigen::Vector3d& a = out.back();
    const Eigen::Vector3d& b = pts[k];
    const Eigen::Vector3d& c = pts[k + 1];
    const double detour = (b - a).norm() + (c - b).norm() - (c - a).norm();
    if (detour >= tolerance_m) out.push_back(b);
  }
  out.push_back(pts.back());
  return out;
}

std::vector<Polyline3d> polylines_to_metres(const std::vector<Polyline>& polylines, const RectifiedStereo& geometry,
                                            double tolerance_m) {
  std::vector<Polyline3d> out;
  for (std::size_t i = 0; i < polylines.size(); ++i) {
    Polyline3d p;
    p.source = int(i);
    std::vector<Eigen::Vector3d> pts;
    for (const auto& v : polylines[i].vertices)
      if (std::isfinite(v.disparity_px) && v.disparity_px > 0.0f)
        pts.push_back(geometry.point_m(v.x_px, v.y_px, v.disparity_px));
    if (pts.size() < 2) continue;
    p.vertices_m = simplify_polyline(pts, tolerance_m);
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace sleipnir::perception
