#include "sleipnir/perception/dense_stereo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"

namespace sleipnir::perception {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kMinSd = 1e-3f;  // grey levels: a window flatter than this has no defined ZNCC

cv::Mat to_grey_float(const cv::Mat& img) {
  cv::Mat grey;
  if (img.channels() == 3) {
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = img;
  }
  cv::Mat f;
  grey.convertTo(f, CV_32F);
  return f;
}

// Window mean and standard deviation of `img` (CV_32F).
void window_moments(const cv::Mat& img, int window, cv::Mat& mean, cv::Mat& sd) {
  cv::boxFilter(img, mean, CV_32F, cv::Size(window, window), cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
  cv::Mat sq;
  cv::boxFilter(img.mul(img), sq, CV_32F, cv::Size(window, window), cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
  sd.create(img.size(), CV_32F);
  for (int y = 0; y < img.rows; ++y) {
    const float* m = mean.ptr<float>(y);
    const float* s = sq.ptr<float>(y);
    float* o = sd.ptr<float>(y);
    for (int x = 0; x < img.cols; ++x) o[x] = std::sqrt(std::max(0.0f, s[x] - m[x] * m[x]));
  }
}
}  // namespace

const core::ParamTable<DenseStereoOptions>& DenseStereoOptions::params() {
  using O = DenseStereoOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(cost), "window comparison: sad (mean absolute difference) or zncc", {"sad", "zncc"})
          .add(SLEIPNIR_PARAM(min_disparity_px), "px", 0, 1024, "smallest disparity searched")
          .add(SLEIPNIR_PARAM(num_disparities), "", 2, 1024, "number of disparities searched")
          .add(SLEIPNIR_PARAM(window_px), "px", 3, 51, "correlation window side (odd)")
          .add(SLEIPNIR_PARAM(texture_min_grey), "grey", 0.0, 100.0,
               "windows with a grey-level standard deviation below this are bland and left unknown")
          .add(SLEIPNIR_PARAM(min_confidence), "", 0.0, 1.0,
               "matches whose confidence (best minus competing correlation peak) is below this are left unknown")
          .add(SLEIPNIR_PARAM(left_strip),
               "search the image's left strip over the disparities that fit there (else it stays unknown, as in StereoBM)")
          .add(SLEIPNIR_PARAM(lr_max_diff_px), "px", -1, 16, "left-right check tolerance; -1 disables it")
          .add(SLEIPNIR_PARAM(subpixel), "parabola fit through the correlation peak and its neighbours")
          .add(SLEIPNIR_PARAM(band_rows), "rows", 8, 4096, "rows per processing band (bounds cost-volume memory)");
  return t;
}

void DenseStereoOptions::validate(const std::string& source) const {
  params().validate(*this, source);
  if (window_px % 2 == 0) {
    throw core::InputError(source, "window_px", "must be odd, got " + std::to_string(window_px));
  }
}

float correlation_confidence(float best_cost, float competing_cost, bool zncc) {
  if (!std::isfinite(best_cost) || !std::isfinite(competing_cost)) return 0.0f;
  const float diff = std::max(0.0f, competing_cost - best_cost);
  const float c = zncc ? diff / 2.0f : (competing_cost > 0.0f ? diff / competing_cost : 0.0f);
  return std::min(1.0f, c);
}

float parabola_offset(float cm, float c0, float cp) {
  const float denom = cm - 2.0f * c0 + cp;
  if (!(denom > 0.0f)) return 0.0f;
  return std::clamp(0.5f * (cm - cp) / denom, -0.5f, 0.5f);
}

DenseStereoMatcher::DenseStereoMatcher(DenseStereoOptions options) : options_(std::move(options)) {
  options_.validate();
}

DenseStereoStats DenseStereoMatcher::compute(const cv::Mat& left, const cv::Mat& right,
                                             const RectifiedStereo& geometry, DisparityImage& out) {
  const std::string src = "DenseStereoMatcher::compute";
  if (left.empty() || right.empty()) throw core::InputError(src, "left/right", "empty image");
  if (left.size() != right.size()) {
    throw core::InputError(src, "right", "size " + std::to_string(right.cols) + "x" + std::to_string(right.rows) +
                                             " differs from left " + std::to_string(left.cols) + "x" +
                                             std::to_string(left.rows));
  }
  for (const cv::Mat* m : {&left, &right}) {
    if (m->depth() != CV_8U || (m->channels() != 1 && m->channels() != 3)) {
      throw core::InputError(src, m == &left ? "left" : "right", "expected an 8-bit grey or BGR image");
    }
  }

  const int w = left.cols, h = left.rows;
  const int r = options_.window_px / 2;
  const int nd = options_.num_disparities;
  const int dmin = options_.min_disparity_px;
  const bool zncc = options_.cost == "zncc";
  const cv::Size win(options_.window_px, options_.window_px);

  left_f_ = to_grey_float(left);
  right_f_ = to_grey_float(right);
  window_moments(left_f_, options_.window_px, mean_l_, sd_l_);
  if (zncc) window_moments(right_f_, options_.window_px, mean_r_, sd_r_);

  out.geometry = geometry;
  out.disparity.create(h, w, CV_32F);
  out.disparity.setTo(DisparityImage::unknown());
  out.confidence.create(h, w, CV_32F);
  out.confidence.setTo(0.0f);

  DenseStereoStats stats;
  const int x_first = r + dmin + nd - 1;  // leftmost column whose whole disparity range fits in the right image
  const int x_last = w - r - 1;
  const int band = options_.band_rows;

  std::vector<float> m1(w), m2(w), maxc(w), right_best_cost(w);
  std::vector<int> d1(w), right_best(w);

  for (int y0 = 0; y0 < h; y0 += band) {
    const int y1 = std::min(h, y0 + band);
    const int bh = y1 - y0;
    const int e0 = std::max(0, y0 - r), e1 = std::min(h, y1 + r);
    volume_.resize(std::size_t(nd) * bh * w);
    auto cost_at = [&](int k, int yb, int x) -> float& { return volume_[(std::size_t(k) * bh + yb) * w + x]; };

    // Cost slices, one per disparity.
    for (int k = 0; k < nd; ++k) {
      const int d = dmin + k;
      product_.create(e1 - e0, w, CV_32F);
      for (int y = e0; y < e1; ++y) {
        const float* l = left_f_.ptr<float>(y);
        const float* rr = right_f_.ptr<float>(y);
        float* p = product_.ptr<float>(y - e0);
        const int xs = std::min(d, w);
        for (int x = 0; x < xs; ++x) p[x] = 0.0f;
        if (zncc) {
          for (int x = xs; x < w; ++x) p[x] = l[x] * rr[x - d];
        } else {
          for (int x = xs; x < w; ++x) p[x] = std::abs(l[x] - rr[x - d]);
        }
      }
      cv::boxFilter(product_, cost_slice_, CV_32F, win, cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
      for (int y = y0; y < y1; ++y) {
        const float* s = cost_slice_.ptr<float>(y - e0);
        float* c = &cost_at(k, y - y0, 0);
        const int xv = std::min(w, d + r);  // the right window must lie inside the image
        for (int x = 0; x < xv; ++x) c[x] = kInf;
        if (zncc) {
          const float* ml = mean_l_.ptr<float>(y);
          const float* sl = sd_l_.ptr<float>(y);
          const float* mr = mean_r_.ptr<float>(y);
          const float* sr = sd_r_.ptr<float>(y);
          for (int x = xv; x < w; ++x) {
            const float den = sl[x] * sr[x - d];
            const float rho = den > kMinSd * kMinSd ? (s[x] - ml[x] * mr[x - d]) / den : 0.0f;
            c[x] = 1.0f - std::clamp(rho, -1.0f, 1.0f);
          }
        } else {
          for (int x = xv; x < w; ++x) c[x] = s[x];
        }
      }
    }

    // Per row: the best and competing peaks (local minima of the cost curve), the right view's best.
    for (int yb = 0; yb < bh; ++yb) {
      const int y = y0 + yb;
      std::fill(m1.begin(), m1.end(), kInf);
      std::fill(m2.begin(), m2.end(), kInf);
      std::fill(maxc.begin(), maxc.end(), -kInf);
      std::fill(d1.begin(), d1.end(), -1);
      std::fill(right_best_cost.begin(), right_best_cost.end(), kInf);
      std::fill(right_best.begin(), right_best.end(), -1);
      for (int k = 0; k < nd; ++k) {
        const float* c = &cost_at(k, yb, 0);
        const float* cp = k > 0 ? &cost_at(k - 1, yb, 0) : nullptr;
        const float* cn = k + 1 < nd ? &cost_at(k + 1, yb, 0) : nullptr;
        for (int x = 0; x < w; ++x) {
          const float v = c[x];
          if (!std::isfinite(v)) continue;
          maxc[x] = std::max(maxc[x], v);
          const bool is_min = (!cp || v < cp[x]) && (!cn || v <= cn[x]);
          if (!is_min) continue;
          if (v < m1[x]) {
            m2[x] = m1[x];
            m1[x] = v;
            d1[x] = k;
          } else if (v < m2[x]) {
            m2[x] = v;
          }
        }
        const int d = dmin + k;
        for (int xr = 0; xr + d < w; ++xr) {
          const float v = c[xr + d];
          if (v < right_best_cost[xr]) {
            right_best_cost[xr] = v;
            right_best[xr] = k;
          }
        }
      }

      float* disp = out.disparity.ptr<float>(y);
      float* conf = out.confidence.ptr<float>(y);
      const float* sl = sd_l_.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        // The left strip, where the whole range does not fit: searched over the disparities that do
        // (options_.left_strip), unless the best lies on the truncated end (the match may lie beyond).
        const int k_fit = x - r - dmin;  // largest disparity index whose right window is inside the image
        const bool strip = x < x_first;
        if (y < r || y >= h - r || x > x_last || d1[x] < 0 ||
            (strip && (!options_.left_strip || k_fit < 2 || d1[x] >= k_fit))) {
          ++stats.unsearched;
          continue;
        }
        if (sl[x] < options_.texture_min_grey) {
          ++stats.bland;
          continue;
        }
        const float competing = std::isfinite(m2[x]) ? m2[x] : maxc[x];
        conf[x] = correlation_confidence(m1[x], competing, zncc);
        if (conf[x] < options_.min_confidence) {
          ++stats.low_confidence;
          continue;
        }
        const int k = d1[x];
        if (options_.lr_max_diff_px >= 0) {
          const int xr = x - (dmin + k);
          if (xr < 0 || right_best[xr] < 0 || std::abs(right_best[xr] - k) > options_.lr_max_diff_px) {
            ++stats.left_right;
            continue;
          }
        }
        float sub = 0.0f;
        if (options_.subpixel && k > 0 && k + 1 < nd) {
          sub = parabola_offset(cost_at(k - 1, yb, x), cost_at(k, yb, x), cost_at(k + 1, yb, x));
        }
        disp[x] = float(dmin + k) + sub;
        ++stats.valid;
      }
    }
  }
  return stats;
}

DisparityScore score_disparity(const cv::Mat& disparity, const cv::Mat& gt, const cv::Mat& mask) {
  CV_Assert(disparity.type() == CV_32F && gt.type() == CV_32F && mask.type() == CV_8U);
  CV_Assert(disparity.size() == gt.size() && gt.size() == mask.size());
  DisparityScore s;
  int matched = 0, b1 = 0, b2 = 0, b3 = 0;
  for (int y = 0; y < gt.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    const float* g = gt.ptr<float>(y);
    const unsigned char* m = mask.ptr<unsigned char>(y);
    for (int x = 0; x < gt.cols; ++x) {
      if (!m[x]) continue;
      ++s.evaluated;
      if (!std::isfinite(d[x])) continue;
      ++matched;
      const float e = std::abs(d[x] - g[x]);
      b1 += e > 1.0f;
      b2 += e > 2.0f;
      b3 += e > 3.0f;
    }
  }
  if (s.evaluated) s.density = double(matched) / s.evaluated;
  if (matched) {
    s.bad_1px = double(b1) / matched;
    s.bad_2px = double(b2) / matched;
    s.bad_3px = double(b3) / matched;
  }
  return s;
}

}  // namespace sleipnir::perception
