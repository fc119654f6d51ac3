#include "sleipnir/perception/sparse_refinement.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "simd_clones.hpp"

namespace sleipnir::perception {

const core::ParamTable<RefinementOptions>& RefinementOptions::params() {
  using O = RefinementOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(enabled), "refine each isolated match along the epipolar line (past the paper)")
      .add(SLEIPNIR_PARAM(radius_px), "px", 0, 64, "search +- this about the isolated disparity; 0 = the grid spacing")
      .add(SLEIPNIR_PARAM(half_width_px), "px", 1, 15, "correlation window half width")
      .add(SLEIPNIR_PARAM(half_height_px), "px", 0, 15, "correlation window half height")
      .add(SLEIPNIR_PARAM(min_correlation), "", -1.0, 1.0, "weaker correlation peaks are dropped")
      .add(SLEIPNIR_PARAM(left_right_tolerance_px), "px", 0.0, 8.0,
           "the search back from the other view must land this close")
      .add(SLEIPNIR_PARAM(edge_subpixel), "re-measure L/C edges with fields centred on them")
      .add(SLEIPNIR_PARAM(subpixel), "subpixel step: parabola through the correlation peak, or gradient (Gauss-Newton on the windows)", {"parabola", "gradient"})
      .add(SLEIPNIR_PARAM(side_windows), "also match windows either side of the edge; at a depth step keep the nearer side")
      .add(SLEIPNIR_PARAM(side_windows_reject), "drop a match whose side windows disagree")
      .add(SLEIPNIR_PARAM(side_shift_px), "px", 0, 10, "at a depth step the point moves this far onto the nearer side")
      .add(SLEIPNIR_PARAM(uniqueness_margin), "", 0.0, 1.0,
           "drop a match when another correlation peak over the whole range comes this close (0: off)");
  return t;
}

float window_correlation(const cv::Mat& a, int ax, int ay, const cv::Mat& b, int bx, int by, int hw, int hh) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  const int n = (2 * hw + 1) * (2 * hh + 1);
  for (int j = -hh; j <= hh; ++j) {
    const float* pa = a.ptr<float>(ay + j) + ax - hw;
    const float* pb = b.ptr<float>(by + j) + bx - hw;
    float ra = 0, rb = 0, raa = 0, rbb = 0, rab = 0;
    for (int i = 0; i <= 2 * hw; ++i) {
      ra += pa[i];
      rb += pb[i];
      raa += pa[i] * pa[i];
      rbb += pb[i] * pb[i];
      rab += pa[i] * pb[i];
    }
    sa += ra;
    sb += rb;
    saa += raa;
    sbb += rbb;
    sab += rab;
  }
  const double va = saa - sa * sa / n, vb = sbb - sb * sb / n;
  if (va <= 1e-6 * n || vb <= 1e-6 * n) return 0.0f;
  return float((sab - sa * sb / n) / std::sqrt(va * vb));
}

namespace {

// The windows of b at b_row + kStep k (each 2 hw + 1 wide) against a's row pa, one row of the window:
// per window the sums of b, b^2 and a b in the order window_correlation adds them.
template <int kStep>
void row_sums(const float* pa, const float* b_row, int count, int hw, float* rb, float* rbb, float* rab) {
  for (int k = 0; k < count; ++k) rb[k] = rbb[k] = rab[k] = 0.0f;
  for (int i = 0; i <= 2 * hw; ++i) {
    const float av = pa[i];
    const float* pb = b_row + i;
    for (int k = 0; k < count; ++k) {
      const float v = pb[kStep * k];
      rb[k] += v;
      rbb[k] += v * v;
      rab[k] += av * v;
    }
  }
}

}  // namespace

void window_correlations(const cv::Mat& a, int ax, const cv::Mat& b, int bx_first, int step, int count, int y, int hw,
                         int hh, float* out) {
  count = std::clamp(count, 0, kMaxWindowsAlongRow);
  const int n = (2 * hw + 1) * (2 * hh + 1);
  double sa = 0, saa = 0;
  std::array<double, kMaxWindowsAlongRow> sb, sbb, sab;  // only the first count are used
  std::array<float, kMaxWindowsAlongRow> rb, rbb, rab;
  std::fill_n(sb.begin(), count, 0.0);
  std::fill_n(sbb.begin(), count, 0.0);
  std::fill_n(sab.begin(), count, 0.0);
  for (int j = -hh; j <= hh; ++j) {
    const float* pa = a.ptr<float>(y + j) + ax - hw;
    float ra = 0, raa = 0;
    for (int i = 0; i <= 2 * hw; ++i) {
      ra += pa[i];
      raa += pa[i] * pa[i];
    }
    sa += ra;
    saa += raa;
    const float* b_row = b.ptr<float>(y + j) + bx_first - hw;
    if (step > 0) {
      row_sums<1>(pa, b_row, count, hw, rb.data(), rbb.data(), rab.data());
    } else {
      row_sums<-1>(pa, b_row, count, hw, rb.data(), rbb.data(), rab.data());
    }
    for (int k = 0; k < count; ++k) {
      sb[std::size_t(k)] += rb[std::size_t(k)];
      sbb[std::size_t(k)] += rbb[std::size_t(k)];
      sab[std::size_t(k)] += rab[std::size_t(k)];
    }
  }
  const double va = saa - sa * sa / n;
  for (int k = 0; k < count; ++k) {
    const double vb = sbb[std::size_t(k)] - sb[std::size_t(k)] * sb[std::size_t(k)] / n;
    out[k] = va <= 1e-6 * n || vb <= 1e-6 * n
                 ? 0.0f
                 : float((sab[std::size_t(k)] - sa * sb[std::size_t(k)] / n) / std::sqrt(va * vb));
  }
}

// The curve's loops run over the windows of b side by side; they vectorise, with an AVX2 clone
// where the processor has one.
SLEIPNIR_SIMD_CLONES
void correlation_curve(const cv::Mat& a, int ax, const cv::Mat& b, int y, int hw, int hh, int d_first, int d_last,
                       int step, float* out) {
  const int w = 2 * hw + 1, n = w * (2 * hh + 1);
  // a's window, zero mean: then sum (a - ma) (b - mb) = sum (a - ma) (b - ma), and b needs no mean per shift.
  std::array<float, 31 * 31> az;
  double sa = 0, saa = 0;
  for (int j = -hh; j <= hh; ++j) {
    const float* pa = a.ptr<float>(y + j) + ax - hw;
    for (int i = 0; i < w; ++i) {
      az[std::size_t((j + hh) * w + i)] = pa[i];
      sa += pa[i];
      saa += double(pa[i]) * pa[i];
    }
  }
  const double va = saa - sa * sa / n;
  if (va <= 1e-6 * n) {
    std::fill(out, out + (d_last - d_first + 1), 0.0f);
    return;
  }
  const float ma = float(sa / n);
  double residual = 0.0;  // sum (a - ma) as rounded: not quite 0, and (mb - ma) times it is not negligible
  for (int k = 0; k < n; ++k) {
    az[std::size_t(k)] -= ma;
    residual += az[std::size_t(k)];
  }
  // The windows of b side by side, their centres bx from left to right.
  const int bx_lo = step < 0 ? ax - d_last : ax + d_first;
  const int bx_hi = step < 0 ? ax - d_first : ax + d_last;
  constexpr int kChunk = 128;
  std::array<float, kChunk> sab, r;
  std::array<float, kChunk + 32> bc;  // a row of b less a's mean
  std::array<double, kChunk + 32> col, col2;  // column sums of b and b^2, then their running totals
  for (int bx0 = bx_lo; bx0 <= bx_hi; bx0 += kChunk) {
    const int count = std::min(kChunk, bx_hi - bx0 + 1);
    const int cols = count + w - 1;
    // The first row of the window sets the sums, the others add to them (no memset per curve).
    for (int j = -hh; j <= hh; ++j) {
      const float* pb = b.ptr<float>(y + j) + bx0 - hw;
      const bool first = j == -hh;
      for (int c = 0; c < cols; ++c) {
        const double v = pb[c];
        col[std::size_t(c + 1)] = (first ? 0.0 : col[std::size_t(c + 1)]) + v;
        col2[std::size_t(c + 1)] = (first ? 0.0 : col2[std::size_t(c + 1)]) + v * v;
        bc[std::size_t(c)] = pb[c] - ma;  // near zero mean: smaller terms, less rounding in float
      }
      const float* arow = az.data() + (j + hh) * w;
      for (int i = 0; i < w; ++i) {
        const float av = arow[i];
        const float* q = bc.data() + i;
        if (first && i == 0) {
          for (int k = 0; k < count; ++k) sab[std::size_t(k)] = av * q[k];
        } else {
          for (int k = 0; k < count; ++k) sab[std::size_t(k)] += av * q[k];
        }
      }
    }
    // The last group of 4 below reads up to 3 lanes past count: defined values, results unused.
    for (int k = count; k < count + 3 && k < kChunk; ++k) sab[std::size_t(k)] = 0.0f;
    for (int c = cols + 1; c < cols + 4; ++c) col[std::size_t(c)] = col2[std::size_t(c)] = 0.0;
    col[0] = col2[0] = 0.0;
    for (int c = 1; c <= cols; ++c) {
      col[std::size_t(c)] += col[std::size_t(c - 1)];
      col2[std::size_t(c)] += col2[std::size_t(c - 1)];
    }
    // n var of each window of b in double (its sums of squares exceed float's exact integers), the
    // correlation in float, 4 windows at a time; 0 for a flat window, as window_correlation() gives.
    using D4 = double __attribute__((vector_size(32)));
    using F4 = float __attribute__((vector_size(16)));
    const double flat = 1e-6 * n, inv_n = 1.0 / n;
    const float inv_sqrt_va = float(1.0 / std::sqrt(va));
    for (int k = 0; k < count; k += 4) {  // the arrays have room for the last group's spare lanes
      D4 s0, s1, q0, q1;
      F4 ab;
      std::memcpy(&s0, col.data() + k, sizeof s0);
      std::memcpy(&s1, col.data() + k + w, sizeof s1);
      std::memcpy(&q0, col2.data() + k, sizeof q0);
      std::memcpy(&q1, col2.data() + k + w, sizeof q1);
      std::memcpy(&ab, sab.data() + k, sizeof ab);
      const D4 sb = s1 - s0;
      const D4 vb = q1 - q0 - sb * sb * inv_n;
      // sum (a - ma) (b - mb) = sum (a - ma) (b - ma) + (ma - mb) sum (a - ma)
      const D4 cov = __builtin_convertvector(ab, D4) + (double(ma) - sb * inv_n) * residual;
      const F4 v = __builtin_convertvector(vb > flat ? vb : D4{} + 1.0, F4);
      F4 root;
      for (int l = 0; l < 4; ++l) root[l] = std::sqrt(v[l]);  // sqrtps (-fno-math-errno)
      const F4 c = __builtin_convertvector(cov, F4) * inv_sqrt_va / root;
      const F4 out4 = __builtin_convertvector(vb > flat, F4) != 0.0f ? c : F4{};
      std::memcpy(r.data() + k, &out4, sizeof out4);
    }
    for (int k = 0; k < count; ++k) {
      const int d = step < 0 ? ax - (bx0 + k) : bx0 + k - ax;
      out[d - d_first] = r[std::size_t(k)];
    }
  }
}

float competing_peak(const float* c, int count, int at) {
  if (count < 2 || at < 0 || at >= count) return -1.0f;
  int p = at;  // climb to the chosen peak
  for (;;) {
    if (p > 0 && c[p - 1] > c[p]) --p;
    else if (p + 1 < count && c[p + 1] > c[p]) ++p;
    else break;
  }
  // Down its flanks while the curve does not rise: past them the curve rises to another peak (or
  // an end of the range), so the largest value beyond is the highest other peak.
  int lo = p, hi = p;
  while (lo > 0 && c[lo - 1] <= c[lo]) --lo;
  while (hi + 1 < count && c[hi + 1] <= c[hi]) ++hi;
  float other = -1.0f;
  for (int d = 0; d < lo; ++d) other = std::max(other, c[d]);
  for (int d = hi + 1; d < count; ++d) other = std::max(other, c[d]);
  return other;
}

namespace {

// A window with (almost) no texture says nothing about disparity.
bool window_is_flat(const cv::Mat& img, int x, int y, int hw, int hh) {
  float lo = 1e9f, hi = -1e9f;
  for (int j = -hh; j <= hh; ++j) {
    const float* p = img.ptr<float>(y + j) + x - hw;
    for (int i = 0; i <= 2 * hw; ++i) {
      lo = std::min(lo, p[i]);
      hi = std::max(hi, p[i]);
    }
  }
  return hi - lo < 4.0f;
}

// Gauss-Newton on the zero-mean squared difference of the left window and the right view
// resampled (linearly) at x - d: removes the parabola's pull towards whole pixels.
float gradient_subpixel(const cv::Mat& left, const cv::Mat& right, int x, int y, float d, int hw, int hh) {
  const int n = (2 * hw + 1) * (2 * hh + 1);
  float l_mean = 0.0f;
  for (int j = -hh; j <= hh; ++j) {
    const float* p = left.ptr<float>(y + j);
    for (int i = -hw; i <= hw; ++i) l_mean += p[x + i];
  }
  l_mean /= float(n);
  const float d0 = d;
  for (int iter = 0; iter < 4; ++iter) {
    const float xs = float(x) - d;
    const int x0 = int(std::floor(xs));
    const float t = xs - float(x0);
    if (x0 - hw - 1 < 0 || x0 + hw + 2 >= right.cols) return d0;
    float r_mean = 0.0f;
    for (int j = -hh; j <= hh; ++j) {
      const float* q = right.ptr<float>(y + j);
      for (int i = -hw; i <= hw; ++i) r_mean += q[x0 + i] + t * (q[x0 + i + 1] - q[x0 + i]);
    }
    r_mean /= float(n);
    double num = 0.0, den = 0.0;
    for (int j = -hh; j <= hh; ++j) {
      const float* p = left.ptr<float>(y + j);
      const float* q = right.ptr<float>(y + j);
      for (int i = -hw; i <= hw; ++i) {
        const float rv = q[x0 + i] + t * (q[x0 + i + 1] - q[x0 + i]);
        const float g = q[x0 + i + 1] - q[x0 + i];  // dR/dx on this interval
        const float res = (p[x + i] - l_mean) - (rv - r_mean);
        num += double(res) * g;
        den += double(g) * g;
      }
    }
    if (den <= 1e-6) return d0;
    const float step = float(std::clamp(-num / den, -0.5, 0.5));  // res(d + s) ~ res + g s
    d += step;
    if (std::fabs(d - d0) > 1.0f) return d0;
    if (std::fabs(step) < 1e-3f) break;
  }
  return d;
}

struct WindowPeak {
  RefineStatus status = RefineStatus::kOutside;
  float disparity_px = 0.0f;
  float correlation = 0.0f;
  int peak_px = 0;  // the whole-pixel peak
};

// Over the whole range [0, the most the window allows] for the window that gave the answer:
// whether another peak comes within the uniqueness margin of the chosen one.
bool ambiguous(const cv::Mat& left, const cv::Mat& right, int wx, int y, const WindowPeak& p, double max_disparity_px,
               const RefinementOptions& o) {
  std::array<float, 1025> c;  // max_disparity_px is at most 1024 (the command's range)
  const int count = std::min(std::min(int(max_disparity_px), wx - o.half_width_px) + 1, int(c.size()));
  if (p.peak_px >= count) return false;
  correlation_curve(left, wx, right, y, o.half_width_px, o.half_height_px, 0, count - 1, -1, c.data());
  return competing_peak(c.data(), count, p.peak_px) > c[std::size_t(p.peak_px)] - float(o.uniqueness_margin);
}

// Searches [lo, hi] for the window centred at (x + offset, y), checks the peak and checks back
// from the other view with the same window.
WindowPeak search_window(const cv::Mat& left, const cv::Mat& right, int x, int y, int offset, float initial_px,
                         double max_disparity_px, int radius_px, const RefinementOptions& o, bool gradient_step) {
  WindowPeak out;
  const int hw = o.half_width_px, hh = o.half_height_px;
  const int wx = x + offset;
  if (y - hh < 0 || y + hh >= left.rows || wx - hw < 0 || wx + hw >= left.cols) return out;
  const int dmax_image = wx - hw;  // the right window must stay inside the image
  const int lo = std::max(0, int(std::floor(initial_px)) - radius_px);
  const int hi = std::min({int(std::ceil(initial_px)) + radius_px, int(max_disparity_px), dmax_image});
  if (hi - lo < 2 || hi - lo + 1 > kMaxWindowsAlongRow) return out;
  if (window_is_flat(left, wx, y, hw, hh)) {
    out.status = RefineStatus::kFlat;
    return out;
  }
  std::array<float, kMaxWindowsAlongRow> c;
  window_correlations(left, wx, right, wx - lo, -1, hi - lo + 1, y, hw, hh, c.data());
  int best = lo;
  for (int d = lo; d <= hi; ++d) {
    if (c[std::size_t(d - lo)] > c[std::size_t(best - lo)]) best = d;
  }
  out.correlation = c[std::size_t(best - lo)];
  if (out.correlation < o.min_correlation) {
    out.status = RefineStatus::kWeak;
    return out;
  }
  if ((best == lo && lo > 0) || (best == hi && hi < int(max_disparity_px) && hi < dmax_image)) {
    out.status = RefineStatus::kAtSearchEdge;
    return out;
  }
  // Check back: from the right view's window, the best left window must be the one we started from.
  const int xr = wx - best;
  const int back_first = std::max(0, best - radius_px);
  const int back_last = std::min(best + radius_px, left.cols - 1 - hw - xr);  // the left window inside the image
  std::array<float, kMaxWindowsAlongRow> cb;
  window_correlations(right, xr, left, xr + back_first, +1, back_last - back_first + 1, y, hw, hh, cb.data());
  int back = best;
  float back_c = -2.0f;
  for (int d = back_first; d <= back_last; ++d) {
    const float v = cb[std::size_t(d - back_first)];
    if (v > back_c) {
      back_c = v;
      back = d;
    }
  }
  if (std::abs(back - best) > o.left_right_tolerance_px) {
    out.status = RefineStatus::kInconsistent;
    return out;
  }
  out.peak_px = best;
  float d = float(best);
  if (best > lo && best < hi) {
    const float cm = c[std::size_t(best - 1 - lo)], c0 = c[std::size_t(best - lo)], cp = c[std::size_t(best + 1 - lo)];
    const float den = cm - 2.0f * c0 + cp;
    if (den < 0.0f) d += std::clamp(0.5f * (cm - cp) / den, -0.5f, 0.5f);
  }
  if (gradient_step && o.subpixel == "gradient") d = gradient_subpixel(left, right, wx, y, d, hw, hh);
  out.disparity_px = d;
  out.status = RefineStatus::kOk;
  return out;
}

}  // namespace

RefinedDisparity refine_disparity(const cv::Mat& left, const cv::Mat& right, int x, int y, float initial_px,
                                  float edge_x_px, double max_disparity_px, int radius_px,
                                  const RefinementOptions& o, const ReceptiveFieldBank* bank) {
  RefinedDisparity out;
  const WindowPeak centre = search_window(left, right, x, y, 0, initial_px, max_disparity_px, radius_px, o, true);
  out.status = centre.status;
  out.correlation = centre.correlation;
  out.disparity_px = centre.disparity_px;
  // Rejecting on the sides needs a centre to compare them with: without one there is no match.
  if (o.side_windows && o.side_windows_reject && centre.status != RefineStatus::kOk) return out;
  if (o.side_windows) {
    // An edge is the boundary of two half planes; at a depth step they have different
    // disparities. Windows on either side of the edge measure each; where they disagree the edge
    // belongs to the nearer (occluding) side, and the point moves onto that side.
    // When disagreeing sides reject, a side's disparity is only compared with the centre's (to 1 px),
    // never kept: the parabola's subpixel part does for that.
    const int off = o.half_width_px + 1;
    const bool keep_side = !o.side_windows_reject;
    const WindowPeak a = search_window(left, right, x, y, -off, initial_px, max_disparity_px, radius_px, o, keep_side);
    const WindowPeak b = search_window(left, right, x, y, +off, initial_px, max_disparity_px, radius_px, o, keep_side);
    const bool aok = a.status == RefineStatus::kOk, bok = b.status == RefineStatus::kOk;
    const bool agree = (!aok || std::fabs(a.disparity_px - centre.disparity_px) <= 1.0f) &&
                       (!bok || std::fabs(b.disparity_px - centre.disparity_px) <= 1.0f);
    if (o.side_windows_reject) {
      const bool aflat = a.status == RefineStatus::kFlat, bflat = b.status == RefineStatus::kFlat;
      // Reject where the sides disagree, or where neither side matches though one has texture.
      if (!agree || (!aok && !bok && !aflat && !bflat)) {
        out.status = RefineStatus::kInconsistent;
        return out;
      }
      // Only one side carries the centre's disparity and the other has texture that does not: the
      // other is half occluded, and the point belongs to the matching side.
      if (aok && !bok && !bflat) out.x_shift_px = -o.side_shift_px;
      if (bok && !aok && !aflat) out.x_shift_px = o.side_shift_px;
    }
    if (!(centre.status == RefineStatus::kOk && agree)) {
      const WindowPeak* pick = nullptr;
      if (aok && bok) pick = a.disparity_px >= b.disparity_px ? &a : &b;
      else if (aok) pick = &a;
      else if (bok) pick = &b;
      if (!pick) return out;
      out.status = RefineStatus::kOk;
      out.disparity_px = pick->disparity_px;
      out.correlation = pick->correlation;
      out.x_shift_px = pick == &a ? -o.side_shift_px : o.side_shift_px;
      const int pick_offset = pick == &a ? -(o.half_width_px + 1) : o.half_width_px + 1;
      if (o.uniqueness_margin > 0 && ambiguous(left, right, x + pick_offset, y, *pick, max_disparity_px, o))
        out.status = RefineStatus::kAmbiguous;
      return out;  // off the edge: no edge re-measurement
    }
  }
  if (out.status != RefineStatus::kOk) return out;
  if (o.uniqueness_margin > 0 && ambiguous(left, right, x, y, centre, max_disparity_px, o)) {
    out.status = RefineStatus::kAmbiguous;
    return out;
  }
  float d = out.disparity_px;
  // Edges: the field centred on the left edge and the one centred where it lands in the right view.
  if (o.edge_subpixel && bank && std::isfinite(edge_x_px)) {
    const int reach = bank->reach_px();
    const int lx = int(std::lround(edge_x_px)), rx = int(std::lround(edge_x_px - d));
    if (y - reach >= 0 && y + reach < left.rows && lx - reach >= 0 && lx + reach < left.cols && rx - reach >= 0 &&
        rx + reach < right.cols) {
      const EdgeEstimate el = bank->edge_normal(bank->respond(left, lx, y));
      const EdgeEstimate er = bank->edge_normal(bank->respond(right, rx, y));
      if (el.valid && er.valid && std::fabs(el.offset_px) < 1.0f && std::fabs(er.offset_px) < 1.0f &&
          (el.contrast > 0) == (er.contrast > 0)) {
        const float de = (float(lx) + el.offset_px) - (float(rx) + er.offset_px);
        if (std::fabs(de - d) <= 0.5f) d = de;
      }
    }
  }
  out.disparity_px = d;
  return out;
}

}  // namespace sleipnir::perception
