#include "sleipnir/perception/sparse_match.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>

#include "simd_clones.hpp"

namespace sleipnir::perception {

namespace {
// Table 1 of the paper, rows and columns in FeatureType order: none, +L, -L, +P, -P, +C, -C.
constexpr int kTypeMatch[7][7] = {
    {2, 1, 1, 1, 1, 1, 1},  // none
    {1, 5, 0, 0, 0, 0, 0},  // +L
    {1, 0, 5, 0, 0, 0, 0},  // -L
    {1, 0, 0, 3, 0, 1, 1},  // +P
    {1, 0, 0, 0, 3, 1, 1},  // -P
    {1, 0, 0, 1, 1, 5, 0},  // +C
    {1, 0, 0, 1, 1, 0, 5},  // -C
};
}  // namespace

int type_match_score(FeatureType a, FeatureType b) { return kTypeMatch[int(a)][int(b)]; }

const core::ParamTable<IsolatedStereoOptions>& IsolatedStereoOptions::params() {
  using O = IsolatedStereoOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(window_cols), "fields", 1, 15,
           "window length along the epipolar line (the paper's 5 columns lie across its vertical one: sparse_match.hpp)")
      .add(SLEIPNIR_PARAM(window_rows), "fields", 1, 15, "window height across the epipolar line (the paper's 3 lie along it)")
      .add(SLEIPNIR_PARAM(contrast_weight), "", 0.0, 50.0, "W of eq. (1) (paper: 3)")
      .add(SLEIPNIR_PARAM(max_disparity_px), "px", 1.0, 1024.0,
           "largest disparity searched; the window slides over ceil(this / spacing) + 1 positions");
  return t;
}

double window_score(const FeatureMap& from, const FeatureMap& to, int row, int col, int shift, int dir,
                    const IsolatedStereoOptions& options) {
  const FieldGrid& g = from.grid;
  const int hr = options.window_rows / 2, hc = options.window_cols / 2;
  double score = 0.0;
  for (int dr = -hr; dr <= hr; ++dr) {
    const int r = row + dr;
    if (r < 0 || r >= g.rows) continue;
    for (int dc = -hc; dc <= hc; ++dc) {
      const int c = col + dc;
      if (c < 0 || c >= g.cols) continue;
      const FieldFeature& a = from.fields[std::size_t(g.index(r, c))];
      const int ct = c + dir * shift;
      FeatureType bt = FeatureType::kNone;
      float bs = 0.0f;
      if (ct >= 0 && ct < g.cols) {
        const FieldFeature& b = to.fields[std::size_t(g.index(r, ct))];
        bt = b.type;
        bs = b.strength();
      }
      score += point_match_score(a.type, a.strength(), bt, bs, options.contrast_weight);
    }
  }
  return score;
}

// The window's scores for all shifts vectorise; an AVX2 clone where the processor has one.
SLEIPNIR_SIMD_CLONES
void search_one_way(const FeatureMap& from, const FeatureMap& to, int dir, const IsolatedStereoOptions& options,
                    std::vector<FieldMatch>& out, int row_begin, int row_end,
                    const std::vector<std::pair<float, float>>* range_px) {
  const FieldGrid& g = from.grid;
  out.resize(std::size_t(g.size()));
  if (row_end < 0 || row_end > g.rows) row_end = g.rows;
  const int h = int(std::ceil(options.max_disparity_px / g.spacing_x_px));
  // Compact copies of the rows the windows read: type and eq. (1)'s strength per field, with the
  // other view padded by h "none" fields on each side so that shifted windows need no bounds checks.
  const int hr = options.window_rows / 2, hc = options.window_cols / 2;
  const int r_lo = std::max(0, row_begin - hr), r_hi = std::min(g.rows, row_end + hr);
  const int pad = h + hc + 1, stride = g.cols + 2 * pad;
  std::vector<std::uint8_t> ta(std::size_t((r_hi - r_lo) * g.cols)), tb(std::size_t((r_hi - r_lo) * stride), 0);
  std::vector<float> sa(ta.size()), sb(tb.size(), 0.0f);
  for (int r = r_lo; r < r_hi; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const FieldFeature& a = from.fields[std::size_t(g.index(r, c))];
      const FieldFeature& b = to.fields[std::size_t(g.index(r, c))];
      ta[std::size_t((r - r_lo) * g.cols + c)] = std::uint8_t(a.type);
      sa[std::size_t((r - r_lo) * g.cols + c)] = a.strength();
      tb[std::size_t((r - r_lo) * stride + pad + c)] = std::uint8_t(b.type);
      sb[std::size_t((r - r_lo) * stride + pad + c)] = b.strength();
    }
  }
  const float w = float(options.contrast_weight / 255.0);
  // Table 1's score of each field of the other view's rows against each feature type, so that the
  // window's terms for consecutive shifts are consecutive floats.
  std::vector<float> type_score(std::size_t(7) * tb.size());
  for (int t = 0; t < 7; ++t)
    for (std::size_t i = 0; i < tb.size(); ++i) type_score[std::size_t(t) * tb.size() + i] = float(kTypeMatch[t][tb[i]]);
  // Every shift's window score at once: per shift the terms in the order a one-shift sum adds them
  // (rows, then columns), so each is the same float bit for bit, and the loop over shifts vectorises.
  std::vector<float> scores(std::size_t(h) + 1);
  const auto score_shifts = [&]<int kDir>(int r, int c, int k_lo, int k_hi) __attribute__((always_inline)) {
    float* const out_k = scores.data();
    std::fill(out_k + k_lo, out_k + k_hi + 1, 0.0f);
    for (int dr = -hr; dr <= hr; ++dr) {
      const int rr = r + dr;
      if (rr < 0 || rr >= g.rows) continue;
      const std::size_t ra = std::size_t((rr - r_lo) * g.cols), rb = std::size_t((rr - r_lo) * stride + pad);
      for (int dc = -hc; dc <= hc; ++dc) {
        const int cc = c + dc;
        if (cc < 0 || cc >= g.cols) continue;
        const std::size_t ia = ra + std::size_t(cc), ib = rb + std::size_t(cc);  // shift 0
        const float s_a = sa[ia];
        const float* const m = type_score.data() + std::size_t(ta[ia]) * tb.size() + ib;
        const float* const s_b = sb.data() + ib;
        for (int k = k_lo; k <= k_hi; ++k) out_k[k] += m[kDir * k] - w * std::fabs(s_a - s_b[kDir * k]);
      }
    }
  };
  for (int r = row_begin; r < row_end; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      FieldMatch& m = out[std::size_t(g.index(r, c))];
      m = FieldMatch{};
      const FieldFeature& f = from.fields[std::size_t(g.index(r, c))];
      if (!has_stereo_component(f.type)) continue;
      int k_lo = 0, k_hi = h;
      if (range_px) {
        const auto [lo, hi] = (*range_px)[std::size_t(g.index(r, c))];
        if (lo > hi) continue;  // the prefilter found nothing here
        k_lo = std::max(0, int(std::floor(lo / g.spacing_x_px)));
        k_hi = std::min(h, int(std::ceil(hi / g.spacing_x_px)));
      }
      // No negative disparities, none beyond the image: the target column c + dir k stays inside.
      k_hi = std::min(k_hi, dir < 0 ? c : g.cols - 1 - c);
      if (k_lo > k_hi) continue;
      if (dir < 0) {
        score_shifts.template operator()<-1>(r, c, k_lo, k_hi);
      } else {
        score_shifts.template operator()<1>(r, c, k_lo, k_hi);
      }
      double best = -1e30;
      for (int k = k_lo; k <= k_hi; ++k) {
        const double s = scores[std::size_t(k)];
        if (s > best) {
          best = s;
          m.shift = k;
        }
      }
      if (m.shift < 0) continue;
      m.score = float(best);
      const int target = g.index(r, c + dir * m.shift);
      const FieldFeature& t = to.fields[std::size_t(target)];
      if (has_stereo_component(t.type) && polarity(t.type) == polarity(f.type)) m.partner = target;
      m.matched = true;
    }
  }
}

void resolve_matches(const FeatureMap& left, const FeatureMap& right, IsolatedStereo& m) {
  const FieldGrid& g = left.grid;
  const auto edge_disparity = [&](int li, int ri) {
    const int r = li / g.cols;
    return left.edge_x(r, li % g.cols) - right.edge_x(r, ri % g.cols);
  };
  // Mutual matches first: the two segments mutually mark each other.
  std::vector<char> left_used(m.left.size(), 0), right_used(m.right.size(), 0);
  for (std::size_t i = 0; i < m.left.size(); ++i) {
    const int j = m.left[i].partner;
    if (j >= 0 && m.right[std::size_t(j)].partner == int(i)) {
      m.left[i].mutual = m.right[std::size_t(j)].mutual = true;
      left_used[i] = right_used[std::size_t(j)] = 1;
    }
  }
  // One-sided claims: one line in one image, two in the other. Keep the stronger claim on a field.
  std::vector<std::tuple<float, int, int>> claims;  // score, left index, right index
  for (std::size_t i = 0; i < m.left.size(); ++i)
    if (m.left[i].partner >= 0 && !m.left[i].mutual) claims.emplace_back(m.left[i].score, int(i), m.left[i].partner);
  for (std::size_t j = 0; j < m.right.size(); ++j)
    if (m.right[j].partner >= 0 && !m.right[j].mutual) claims.emplace_back(m.right[j].score, m.right[j].partner, int(j));
  std::sort(claims.begin(), claims.end(), [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
  std::vector<std::pair<int, int>> accepted;
  for (const auto& [score, i, j] : claims) {
    if (left_used[std::size_t(i)] || right_used[std::size_t(j)]) continue;
    left_used[std::size_t(i)] = right_used[std::size_t(j)] = 1;
    accepted.emplace_back(i, j);
  }
  // The losers of a competition are discarded.
  for (std::size_t i = 0; i < m.left.size(); ++i)
    if (m.left[i].partner >= 0 && !m.left[i].mutual) m.left[i] = FieldMatch{};
  for (std::size_t j = 0; j < m.right.size(); ++j)
    if (m.right[j].partner >= 0 && !m.right[j].mutual) m.right[j] = FieldMatch{};
  for (const auto& [i, j] : accepted) {
    FieldMatch& a = m.left[std::size_t(i)];
    FieldMatch& b = m.right[std::size_t(j)];
    a.partner = j;
    b.partner = i;
    a.matched = b.matched = true;
    a.shift = b.shift = (i % g.cols) - (j % g.cols);
  }
  // Disparities: from the two edges where there is a partner, from the window's shift otherwise.
  for (std::size_t i = 0; i < m.left.size(); ++i) {
    FieldMatch& a = m.left[i];
    if (!a.matched) continue;
    a.disparity_px = a.partner >= 0 ? edge_disparity(int(i), a.partner) : float(a.shift * g.spacing_x_px);
    if (a.disparity_px < 0.0f) a = FieldMatch{};
  }
  for (std::size_t j = 0; j < m.right.size(); ++j) {
    FieldMatch& b = m.right[j];
    if (!b.matched) continue;
    b.disparity_px = b.partner >= 0 ? edge_disparity(b.partner, int(j)) : float(b.shift * g.spacing_x_px);
    if (b.disparity_px < 0.0f) b = FieldMatch{};
  }
  // A partner dropped for a negative disparity leaves its other half rough.
  for (std::size_t i = 0; i < m.left.size(); ++i) {
    FieldMatch& a = m.left[i];
    if (a.partner >= 0 && !m.right[std::size_t(a.partner)].matched) a = FieldMatch{};
  }
  for (std::size_t j = 0; j < m.right.size(); ++j) {
    FieldMatch& b = m.right[j];
    if (b.partner >= 0 && !m.left[std::size_t(b.partner)].matched) b = FieldMatch{};
  }
}

IsolatedStereo isolated_stereo(const FeatureMap& left, const FeatureMap& right, const IsolatedStereoOptions& options) {
  IsolatedStereo m;
  search_one_way(left, right, -1, options, m.left);
  search_one_way(right, left, +1, options, m.right);
  resolve_matches(left, right, m);
  return m;
}

}  // namespace sleipnir::perception
