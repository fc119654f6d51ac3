#include "sleipnir/perception/sparse_refinement.hpp"

#include <algorithm>
#include <array>
#include <cmath>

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
      .add(SLEIPNIR_PARAM(side_shift_px), "px", 0, 10, "at a depth step the point moves this far onto the nearer side");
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
};

// Searches [lo, hi] for the window centred at (x + offset, y), checks the peak and checks back
// from the other view with the same window.
WindowPeak search_window(const cv::Mat& left, const cv::Mat& right, int x, int y, int offset, float initial_px,
                         double max_disparity_px, int radius_px, const RefinementOptions& o) {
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
  float d = float(best);
  if (best > lo && best < hi) {
    const float cm = c[std::size_t(best - 1 - lo)], c0 = c[std::size_t(best - lo)], cp = c[std::size_t(best + 1 - lo)];
    const float den = cm - 2.0f * c0 + cp;
    if (den < 0.0f) d += std::clamp(0.5f * (cm - cp) / den, -0.5f, 0.5f);
  }
  if (o.subpixel == "gradient") d = gradient_subpixel(left, right, wx, y, d, hw, hh);
  out.disparity_px = d;
  out.status = RefineStatus::kOk;
  return out;
}

}  // namespace

RefinedDisparity refine_disparity(const cv::Mat& left, const cv::Mat& right, int x, int y, float initial_px,
                                  float edge_x_px, double max_disparity_px, int radius_px,
                                  const RefinementOptions& o, const ReceptiveFieldBank* bank) {
  RefinedDisparity out;
  const WindowPeak centre = search_window(left, right, x, y, 0, initial_px, max_disparity_px, radius_px, o);
  out.status = centre.status;
  out.correlation = centre.correlation;
  out.disparity_px = centre.disparity_px;
  if (o.side_windows) {
    // An edge is the boundary of two half planes; at a depth step they have different
    // disparities. Windows on either side of the edge measure each; where they disagree the edge
    // belongs to the nearer (occluding) side, and the point moves onto that side.
    const int off = o.half_width_px + 1;
    const WindowPeak a = search_window(left, right, x, y, -off, initial_px, max_disparity_px, radius_px, o);
    const WindowPeak b = search_window(left, right, x, y, +off, initial_px, max_disparity_px, radius_px, o);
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
      return out;  // off the edge: no edge re-measurement
    }
  }
  if (out.status != RefineStatus::kOk) return out;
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
