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
           "drop vertex B when |AB| + |BC| - |AC| is below this")
      .add(SLEIPNIR_PARAM(merge_matched),
           "II.D: polylines of one view that one polyline of the other matches are combined where they continue each other")
      .add(SLEIPNIR_PARAM(readjust_tolerance_px), "px", 0.0, 20.0,
           "II.D: a match off a polyline's main partner moves onto it where the partner has an edge this close to "
           "where the line's disparity puts it (0: off)")
      .add(SLEIPNIR_PARAM(reassemble), "II.D: split pieces that continue each other, with partners that agree, are rejoined")
      .add(SLEIPNIR_PARAM(join_gap_fields), "fields", 0, 5, "merging and reassembly bridge this many missing fields")
      .add(SLEIPNIR_PARAM(join_unmatched_reach_fields), "fields", 0.0, 10.0,
           "II.D: a polyline with no disparity takes that of a vertex this many grid spacings from its ends (0: off)")
      .add(SLEIPNIR_PARAM(smooth_radius_vertices), "vertices", 0, 20,
           "II.E: the disparity along a polyline is the median over 2 r + 1 vertices (0: off)");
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

std::vector<int> polyline_of_field(const std::vector<Polyline>& lines, int field_count) {
  std::vector<int> of(std::size_t(field_count), -1);
  for (std::size_t i = 0; i < lines.size(); ++i)
    for (const auto& v : lines[i].vertices)
      if (v.field >= 0 && v.field < field_count) of[std::size_t(v.field)] = int(i);
  return of;
}

std::vector<std::vector<PolylineTally>> tally_correspondences(const std::vector<Polyline>& mine,
                                                              const std::vector<int>& partner_of_field,
                                                              const std::vector<int>& other_polyline_of_field) {
  std::vector<std::vector<PolylineTally>> out(mine.size());
  for (std::size_t i = 0; i < mine.size(); ++i) {
    auto& tally = out[i];
    for (const auto& v : mine[i].vertices) {
      if (v.field < 0 || std::size_t(v.field) >= partner_of_field.size()) continue;
      const int f = partner_of_field[std::size_t(v.field)];
      const int poly = f >= 0 ? other_polyline_of_field[std::size_t(f)] : -1;
      if (poly < 0) continue;
      const auto it = std::find_if(tally.begin(), tally.end(), [&](const PolylineTally& t) { return t.polyline == poly; });
      if (it == tally.end()) tally.push_back({poly, 1});
      else ++it->vertices;
    }
    std::sort(tally.begin(), tally.end(), [](const PolylineTally& a, const PolylineTally& b) {
      return a.vertices != b.vertices ? a.vertices > b.vertices : a.polyline < b.polyline;
    });
  }
  return out;
}

PolylineJoint find_joint(const Polyline& a, const Polyline& b, const FieldGrid& grid, int gap_fields, double max_jump_px) {
  PolylineJoint best;
  if (a.vertices.empty() || b.vertices.empty() || a.run != b.run || a.polarity != b.polarity) return best;
  const bool across = a.run == PolylineRun::kAcross;
  // Along the run a step is one grid row (across lines) or between half and one spacing (along lines).
  const double step_along = across ? grid.spacing_y_px : grid.spacing_x_px;
  const double step_side = across ? grid.spacing_x_px : grid.spacing_y_px;
  const auto along = [&](const PolylineVertex& v) { return double(across ? v.y_px : v.x_px); };
  const auto side = [&](const PolylineVertex& v) { return double(across ? v.x_px : v.y_px); };
  double best_gap = 1e30;
  for (const bool a_back : {true, false}) {
    for (const bool b_front : {true, false}) {
      const PolylineVertex& ea = a_back ? a.vertices.back() : a.vertices.front();
      const PolylineVertex& oa = a_back ? a.vertices.front() : a.vertices.back();
      const PolylineVertex& eb = b_front ? b.vertices.front() : b.vertices.back();
      const PolylineVertex& ob = b_front ? b.vertices.back() : b.vertices.front();
      const double gap = along(eb) - along(ea);
      if (std::fabs(gap) < 0.25 * step_along || std::fabs(gap) > (1.5 + gap_fields) * step_along) continue;
      if (std::fabs(side(eb) - side(ea)) > step_side) continue;
      if ((along(ea) - along(oa)) * gap < 0.0) continue;  // b lies back over a
      if ((along(ob) - along(eb)) * gap < 0.0) continue;  // a lies back over b
      if (std::isfinite(ea.disparity_px) && std::isfinite(eb.disparity_px) &&
          std::fabs(ea.disparity_px - eb.disparity_px) > max_jump_px)
        continue;
      if (std::fabs(gap) < best_gap) {
        best_gap = std::fabs(gap);
        best = {true, a_back, b_front};
      }
    }
  }
  return best;
}

Polyline join_polylines(const Polyline& a, const Polyline& b, const PolylineJoint& joint) {
  Polyline out = a;
  if (!joint.a_back) std::reverse(out.vertices.begin(), out.vertices.end());
  if (joint.b_front) out.vertices.insert(out.vertices.end(), b.vertices.begin(), b.vertices.end());
  else out.vertices.insert(out.vertices.end(), b.vertices.rbegin(), b.vertices.rend());
  return out;
}

int merge_matched_polylines(const std::vector<Polyline>& mine, const std::vector<int>& partner_of_field,
                            std::vector<Polyline>& other, int other_field_count, const FieldGrid& grid,
                            const PolylineOptions& o) {
  if (!o.merge_matched) return 0;
  const auto tallies = tally_correspondences(mine, partner_of_field, polyline_of_field(other, other_field_count));
  std::vector<int> holder(other.size());  // the polyline a merged-away one now lies in
  for (std::size_t i = 0; i < holder.size(); ++i) holder[i] = int(i);
  const auto root = [&](int i) {
    while (holder[std::size_t(i)] != i) i = holder[std::size_t(i)];
    return i;
  };
  int merges = 0;
  for (const auto& tally : tallies) {
    for (std::size_t k = 1; k < tally.size(); ++k) {
      const int keep = root(tally[0].polyline), add = root(tally[k].polyline);
      if (keep == add) continue;
      const PolylineJoint j = find_joint(other[std::size_t(keep)], other[std::size_t(add)], grid, o.join_gap_fields,
                                         o.max_disparity_jump_px);
      if (!j.joins) continue;
      other[std::size_t(keep)] = join_polylines(other[std::size_t(keep)], other[std::size_t(add)], j);
      other[std::size_t(add)].vertices.clear();
      holder[std::size_t(add)] = keep;
      ++merges;
    }
  }
  if (merges > 0) std::erase_if(other, [](const Polyline& p) { return p.vertices.empty(); });
  return merges;
}

int readjust_matches(Polyline& line, int main_partner, std::vector<Polyline>& other, std::vector<int>& partner_of_field,
                     std::vector<int>& other_partner_of_field, const std::vector<int>& other_polyline_of_field,
                     const FieldGrid& grid, int dir, double tolerance_px) {
  if (tolerance_px <= 0.0 || main_partner < 0 || grid.cols <= 0) return 0;
  auto& v = line.vertices;
  const int n = int(v.size());
  const auto target = [&](int k) {
    const int f = v[std::size_t(k)].field >= 0 ? partner_of_field[std::size_t(v[std::size_t(k)].field)] : -1;
    return f >= 0 ? other_polyline_of_field[std::size_t(f)] : -1;
  };
  std::vector<char> on_main(std::size_t(n), 0);
  for (int k = 0; k < n; ++k) on_main[std::size_t(k)] = target(k) == main_partner && std::isfinite(v[std::size_t(k)].disparity_px);
  const auto predicted = [&](int k) {
    int before = -1, after = -1;
    for (int a = k - 1; a >= 0 && before < 0; --a) if (on_main[std::size_t(a)]) before = a;
    for (int a = k + 1; a < n && after < 0; ++a) if (on_main[std::size_t(a)]) after = a;
    if (before < 0 && after < 0) return std::numeric_limits<float>::quiet_NaN();
    if (before < 0) return v[std::size_t(after)].disparity_px;
    if (after < 0) return v[std::size_t(before)].disparity_px;
    const float t = float(k - before) / float(after - before);
    return v[std::size_t(before)].disparity_px + t * (v[std::size_t(after)].disparity_px - v[std::size_t(before)].disparity_px);
  };
  Polyline& partner = other[std::size_t(main_partner)];
  int moved = 0;
  for (int k = 0; k < n; ++k) {
    PolylineVertex& here = v[std::size_t(k)];
    const int t = target(k);
    if (t < 0 || t == main_partner) continue;
    const float d = predicted(k);
    if (!std::isfinite(d)) continue;
    const float x_there = here.x_px + float(dir) * d;
    const int row = here.field / grid.cols;
    PolylineVertex* best = nullptr;
    double best_err = tolerance_px;
    for (auto& u : partner.vertices) {
      if (u.field < 0 || u.field / grid.cols != row || other_partner_of_field[std::size_t(u.field)] >= 0) continue;
      const double err = std::fabs(u.x_px - x_there);
      if (err <= best_err) {
        best_err = err;
        best = &u;
      }
    }
    if (!best) continue;
    const float d_new = dir < 0 ? here.x_px - best->x_px : best->x_px - here.x_px;
    if (d_new < 0.0f) continue;
    // The old partner field loses its match (and the disparity it had from it).
    const int old = partner_of_field[std::size_t(here.field)];
    other_partner_of_field[std::size_t(old)] = -1;
    for (auto& u : other[std::size_t(t)].vertices) {
      if (u.field != old) continue;
      u.disparity_px = std::numeric_limits<float>::quiet_NaN();
      u.measured = false;
    }
    partner_of_field[std::size_t(here.field)] = best->field;
    other_partner_of_field[std::size_t(best->field)] = here.field;
    here.disparity_px = best->disparity_px = d_new;
    here.measured = best->measured = true;
    on_main[std::size_t(k)] = 1;
    ++moved;
  }
  return moved;
}

void split_polylines(std::vector<Polyline>& lines, std::vector<int>& partner_of_field, std::vector<int>& other_partner_of_field,
                     const std::vector<int>& other_polyline_of_field, int min_vertices) {
  std::vector<Polyline> out;
  for (const Polyline& p : lines) {
    std::vector<int> target(p.vertices.size(), -1);
    for (std::size_t k = 0; k < p.vertices.size(); ++k) {
      const int field = p.vertices[k].field;
      const int f = field >= 0 ? partner_of_field[std::size_t(field)] : -1;
      target[k] = f >= 0 ? other_polyline_of_field[std::size_t(f)] : -1;
    }
    // A lone match that disagrees with both neighbouring matches, and nowhere else on the line,
    // is dropped (the paper's "changing the previously identified matches") rather than split on.
    const auto votes_for = [&](int t) { return int(std::count(target.begin(), target.end(), t)); };
    std::vector<char> dropped(target.size(), 0);
    for (std::size_t k = 0; k < target.size(); ++k) {
      if (target[k] < 0) continue;
      int prev = -1, next = -1;
      for (std::size_t a = k; a-- > 0;)
        if (target[a] >= 0) { prev = target[a]; break; }
      for (std::size_t a = k + 1; a < target.size(); ++a)
        if (target[a] >= 0) { next = target[a]; break; }
      if (prev >= 0 && prev == next && prev != target[k] && votes_for(target[k]) == 1) dropped[k] = 1;
    }
    for (std::size_t k = 0; k < target.size(); ++k) {
      if (!dropped[k]) continue;
      const int field = p.vertices[k].field;
      const int f = partner_of_field[std::size_t(field)];
      if (other_partner_of_field[std::size_t(f)] == field) other_partner_of_field[std::size_t(f)] = -1;
      partner_of_field[std::size_t(field)] = -1;
      target[k] = -1;
    }
    Polyline piece;
    piece.run = p.run;
    piece.polarity = p.polarity;
    int current = -1;
    const auto flush = [&] {
      if (!piece.vertices.empty()) {
        piece.partner = current;
        out.push_back(piece);
      }
      piece.vertices.clear();
    };
    for (std::size_t k = 0; k < p.vertices.size(); ++k) {
      const int t = target[k];
      if (t >= 0 && current >= 0 && t != current) {
        flush();
        current = -1;
      }
      if (t >= 0) current = t;
      PolylineVertex v = p.vertices[k];
      if (dropped[k]) {
        v.disparity_px = std::numeric_limits<float>::quiet_NaN();
        v.measured = false;
      }
      piece.vertices.push_back(v);
    }
    flush();
  }
  std::erase_if(out, [&](const Polyline& p) { return int(p.vertices.size()) < min_vertices; });
  lines = std::move(out);
}

namespace {

bool one_to_one(const std::vector<Polyline>& left, const std::vector<Polyline>& right, const std::vector<int>& left_partner,
                const std::vector<int>& right_partner, int field_count) {
  for (const auto& t : tally_correspondences(left, left_partner, polyline_of_field(right, field_count)))
    if (t.size() > 1) return false;
  for (const auto& t : tally_correspondences(right, right_partner, polyline_of_field(left, field_count)))
    if (t.size() > 1) return false;
  return true;
}

// The second remedy over every polyline of `mine` that matches more than one of `other`.
void readjust_view(std::vector<Polyline>& mine, std::vector<Polyline>& other, std::vector<int>& partner_of_field,
                   std::vector<int>& other_partner_of_field, const FieldGrid& grid, int dir, double tolerance_px) {
  if (tolerance_px <= 0.0) return;
  const auto other_of = polyline_of_field(other, grid.size());
  const auto tallies = tally_correspondences(mine, partner_of_field, other_of);
  for (std::size_t i = 0; i < mine.size(); ++i)
    if (tallies[i].size() > 1)
      readjust_matches(mine[i], tallies[i][0].polyline, other, partner_of_field, other_partner_of_field, other_of, grid,
                       dir, tolerance_px);
}

// Partners both ways from the field matches: each left polyline takes the right polyline most of
// its matches fall on, and that one points back.
void link_partners(std::vector<Polyline>& left, std::vector<Polyline>& right, const std::vector<int>& left_partner,
                   int field_count) {
  const auto tallies = tally_correspondences(left, left_partner, polyline_of_field(right, field_count));
  for (auto& p : right) p.partner = -1;
  for (std::size_t i = 0; i < left.size(); ++i) {
    left[i].partner = -1;
    if (tallies[i].empty()) continue;
    const int j = tallies[i][0].polyline;
    if (right[std::size_t(j)].partner >= 0) continue;  // already claimed by a left polyline (one-to-one)
    left[i].partner = j;
    right[std::size_t(j)].partner = int(i);
  }
}

}  // namespace

void match_polylines(std::vector<Polyline>& left, std::vector<Polyline>& right, const std::vector<int>& left_partner,
                     const FieldGrid& grid, const PolylineOptions& o) {
  const int n = grid.size();
  std::vector<int> lp = left_partner, rp(std::size_t(n), -1);
  for (std::size_t i = 0; i < lp.size(); ++i)
    if (lp[i] >= 0) rp[std::size_t(lp[i])] = int(i);
  // Merge, readjust, split: left polylines against the right ones, then the right against the left,
  // until each matches a single polyline.
  for (int pass = 0; pass < kMaxMatchPasses; ++pass) {
    merge_matched_polylines(left, lp, right, n, grid, o);
    readjust_view(left, right, lp, rp, grid, -1, o.readjust_tolerance_px);
    split_polylines(left, lp, rp, polyline_of_field(right, n), o.min_vertices);
    merge_matched_polylines(right, rp, left, n, grid, o);
    readjust_view(right, left, rp, lp, grid, +1, o.readjust_tolerance_px);
    split_polylines(right, rp, lp, polyline_of_field(left, n), o.min_vertices);
    if (one_to_one(left, right, lp, rp, n)) break;
  }
  link_partners(left, right, lp, n);
}

namespace {

// One sweep of reassembly over `mine`: each polyline end tries the ends of nearby polylines.
int reassemble_view(std::vector<Polyline>& mine, std::vector<Polyline>& other, const FieldGrid& grid,
                    const PolylineOptions& o) {
  if (grid.cols <= 0 || grid.rows <= 0) return 0;
  std::vector<std::vector<int>> ends_by_row(std::size_t(grid.rows));
  const auto row_of = [&](const PolylineVertex& v) { return std::clamp(v.field / grid.cols, 0, grid.rows - 1); };
  for (std::size_t i = 0; i < mine.size(); ++i) {
    if (mine[i].vertices.empty()) continue;
    ends_by_row[std::size_t(row_of(mine[i].vertices.front()))].push_back(int(i));
    ends_by_row[std::size_t(row_of(mine[i].vertices.back()))].push_back(int(i));
  }
  const int reach_rows = 2 + o.join_gap_fields;
  const float reach_x = float((2.5 + o.join_gap_fields) * grid.spacing_x_px);
  int joins = 0;
  for (std::size_t i = 0; i < mine.size(); ++i) {
    bool joined = false;
    for (const bool back : {true, false}) {
      if (joined || mine[i].vertices.empty()) break;
      const int r = row_of(back ? mine[i].vertices.back() : mine[i].vertices.front());
      for (int rr = std::max(0, r - reach_rows); rr <= std::min(grid.rows - 1, r + reach_rows) && !joined; ++rr) {
        for (const int j : ends_by_row[std::size_t(rr)]) {
          if (j == int(i) || mine[std::size_t(j)].vertices.empty()) continue;
          Polyline& a = mine[i];
          Polyline& b = mine[std::size_t(j)];
          // Cheap test first: some end of b within reach of some end of a along x.
          const auto near_x = [&](const PolylineVertex& u) {
            return std::fabs(u.x_px - a.vertices.front().x_px) <= reach_x || std::fabs(u.x_px - a.vertices.back().x_px) <= reach_x;
          };
          if (!near_x(b.vertices.front()) && !near_x(b.vertices.back())) continue;
          const PolylineJoint jt = find_joint(a, b, grid, o.join_gap_fields, o.max_disparity_jump_px);
          if (!jt.joins) continue;
          const int pa = a.partner, pb = b.partner;
          int partner = pa >= 0 ? pa : pb;
          if (pa >= 0 && pb >= 0 && pa != pb) {
            // Both matched, to different polylines: only if those continue each other too.
            Polyline& qa = other[std::size_t(pa)];
            Polyline& qb = other[std::size_t(pb)];
            const PolylineJoint jq = find_joint(qa, qb, grid, o.join_gap_fields, o.max_disparity_jump_px);
            if (!jq.joins) continue;
            qa = join_polylines(qa, qb, jq);
            qb.vertices.clear();
            qb.partner = -1;
            partner = pa;
          }
          a = join_polylines(a, b, jt);
          a.partner = partner;
          b.vertices.clear();
          b.partner = -1;
          if (partner >= 0) other[std::size_t(partner)].partner = int(i);
          ++joins;
          joined = true;
          break;
        }
      }
    }
  }
  return joins;
}

// Drops the emptied polylines of both views, renumbering the partners.
void compact(std::vector<Polyline>& left, std::vector<Polyline>& right) {
  const auto renumber = [](const std::vector<Polyline>& lines) {
    std::vector<int> to(lines.size(), -1);
    int n = 0;
    for (std::size_t i = 0; i < lines.size(); ++i)
      if (!lines[i].vertices.empty()) to[i] = n++;
    return to;
  };
  const auto left_to = renumber(left), right_to = renumber(right);
  for (auto& p : left) p.partner = p.partner >= 0 ? right_to[std::size_t(p.partner)] : -1;
  for (auto& p : right) p.partner = p.partner >= 0 ? left_to[std::size_t(p.partner)] : -1;
  std::erase_if(left, [](const Polyline& p) { return p.vertices.empty(); });
  std::erase_if(right, [](const Polyline& p) { return p.vertices.empty(); });
}

}  // namespace

int reassemble_fragments(std::vector<Polyline>& left, std::vector<Polyline>& right, const FieldGrid& grid,
                         const PolylineOptions& o) {
  if (!o.reassemble) return 0;
  int joins = 0;
  for (int sweep = 0; sweep < kMaxMatchPasses; ++sweep) {
    const int made = reassemble_view(left, right, grid, o) + reassemble_view(right, left, grid, o);
    joins += made;
    if (made == 0) break;
  }
  compact(left, right);
  return joins;
}

int join_unmatched_polylines(std::vector<Polyline>& lines, const FieldGrid& grid, double reach_fields) {
  if (reach_fields <= 0.0 || grid.cols <= 0 || grid.rows <= 0) return 0;
  struct Known {
    int line;
    float x, y, d;
  };
  std::vector<std::vector<Known>> by_row(std::size_t(grid.rows));
  const auto row_of = [&](const PolylineVertex& v) { return std::clamp(v.field / grid.cols, 0, grid.rows - 1); };
  for (std::size_t i = 0; i < lines.size(); ++i)
    for (const auto& v : lines[i].vertices)
      if (std::isfinite(v.disparity_px) && v.field >= 0)
        by_row[std::size_t(row_of(v))].push_back({int(i), v.x_px, v.y_px, v.disparity_px});
  const double reach_px = reach_fields * grid.spacing_x_px;
  const int reach_rows = int(std::ceil(reach_px / std::max(1, grid.spacing_y_px)));
  int joined = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    Polyline& p = lines[i];
    if (p.vertices.empty() || p.has_disparity()) continue;
    bool any = false;
    for (PolylineVertex* end : {&p.vertices.front(), &p.vertices.back()}) {
      if (end->field < 0) continue;
      const int r = row_of(*end);
      double best = reach_px;
      float d = std::numeric_limits<float>::quiet_NaN();
      for (int rr = std::max(0, r - reach_rows); rr <= std::min(grid.rows - 1, r + reach_rows); ++rr) {
        for (const Known& k : by_row[std::size_t(rr)]) {
          if (k.line == int(i)) continue;
          const double dist = std::hypot(double(k.x - end->x_px), double(k.y - end->y_px));
          if (dist <= best) {
            best = dist;
            d = k.d;
          }
        }
      }
      if (!std::isfinite(d)) continue;
      end->disparity_px = d;
      end->measured = false;
      any = true;
    }
    joined += any;
  }
  return joined;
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

void smooth_disparities(Polyline& p, int radius) {
  if (radius <= 0) return;
  const auto& v = p.vertices;
  const int n = int(v.size());
  std::vector<float> out(v.size()), window;
  for (int k = 0; k < n; ++k) {
    out[std::size_t(k)] = v[std::size_t(k)].disparity_px;
    if (!std::isfinite(v[std::size_t(k)].disparity_px)) continue;
    // A window centred on k, narrowed at the chain's ends so that they keep their own values.
    const int r = std::min({radius, k, n - 1 - k});
    window.clear();
    for (int a = k - r; a <= k + r; ++a)
      if (std::isfinite(v[std::size_t(a)].disparity_px)) window.push_back(v[std::size_t(a)].disparity_px);
    std::sort(window.begin(), window.end());
    const std::size_t m = window.size() / 2;
    out[std::size_t(k)] = window.size() % 2 ? window[m] : 0.5f * (window[m - 1] + window[m]);
  }
  for (int k = 0; k < n; ++k) p.vertices[std::size_t(k)].disparity_px = out[std::size_t(k)];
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
