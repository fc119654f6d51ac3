#include "sleipnir/perception/dense_detail.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"

namespace sleipnir::perception {

const core::ParamTable<DenseDetailOptions>& DenseDetailOptions::params() {
  using O = DenseDetailOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(enabled),
               "dense stereo at 1 / coarse_factor of the resolution everywhere, at the full one in the fovea")
          .add(SLEIPNIR_PARAM(coarse_factor), "", 2, 4,
               "the coarse pass bins the pair by this (the output's resolution)")
          .include(&O::band)
          .add(SLEIPNIR_PARAM(margin_px), "px", 0.0, 64.0,
               "the fine search reaches this far past the fovea's disparities (full-resolution pixels)");
  return t;
}

void DenseDetailOptions::validate(const std::string& source) const { params().validate(*this, source); }

RectifiedStereo binned_geometry(const RectifiedStereo& g, int factor) {
  RectifiedStereo b = g;
  const double f = double(factor);
  b.width_px = g.width_px / factor;
  b.height_px = g.height_px / factor;
  b.fx_px = g.fx_px / f;
  b.fy_px = g.fy_px / f;
  b.cx_px = (g.cx_px + 0.5) / f - 0.5;
  b.cy_px = (g.cy_px + 0.5) / f - 0.5;
  return b;
}

DenseStereoOptions coarse_options(const DenseStereoOptions& full, int factor) {
  DenseStereoOptions c = full;
  const int first = full.min_disparity_px, last = full.min_disparity_px + full.num_disparities - 1;
  c.min_disparity_px = first / factor;
  c.num_disparities = std::max(2, last / factor - c.min_disparity_px + 1);  // 0 to 127 -> 0 to 63
  c.window_px = std::max(3, 2 * (full.window_px / (2 * factor)) + 1);  // 17 -> 9, 9 -> 5
  return c;
}

namespace {

cv::Mat binned(const cv::Mat& image, int factor) {
  const cv::Rect whole(0, 0, image.cols / factor * factor, image.rows / factor * factor);
  cv::Mat out;
  cv::resize(image(whole), out, cv::Size(whole.width / factor, whole.height / factor), 0.0, 0.0, cv::INTER_AREA);
  return out;
}

}  // namespace

DenseDetailStereo::DenseDetailStereo(const DenseStereoOptions& full, const DenseDetailOptions& detail)
    : full_(full), detail_(detail), coarse_(coarse_options(full, detail.coarse_factor)) {
  full_.validate("perception.dense_stereo");
  detail_.validate();
}

DenseDetailStats DenseDetailStereo::compute(const cv::Mat& left, const cv::Mat& right, const RectifiedStereo& geometry,
                                            const cv::Rect& fovea_px, double min_depth_m, double max_depth_m,
                                            DisparityImage& out) const {
  const int f = detail_.coarse_factor;
  DenseDetailStats stats;
  stats.coarse = coarse_.compute(binned(left, f), binned(right, f), output_geometry(geometry), out);

  // The fine pass: the fovea's disparities, with a margin, inside the full-resolution search.
  const cv::Rect fovea = fovea_px & cv::Rect(0, 0, left.cols, left.rows);
  if (fovea.empty() || !(min_depth_m > 0.0) || !(max_depth_m >= min_depth_m)) return stats;
  const int full_last = full_.min_disparity_px + full_.num_disparities - 1;
  const int lo = std::max(full_.min_disparity_px,
                          int(std::floor(geometry.disparity_px(max_depth_m) - detail_.margin_px)));
  const int hi = std::min(full_last, int(std::ceil(geometry.disparity_px(min_depth_m) + detail_.margin_px)));
  if (hi - lo < 3) return stats;  // too narrow to tell a peak from an end of the search
  const int r = full_.window_px / 2;
  // The crop holds the fovea, its windows and, to their left, the right view's reach.
  const int x0 = std::max(0, fovea.x - hi - r), x1 = std::min(left.cols, fovea.br().x + r);
  const int y0 = std::max(0, fovea.y - r), y1 = std::min(left.rows, fovea.br().y + r);
  const cv::Rect crop(x0, y0, x1 - x0, y1 - y0);
  if (crop.width <= hi) return stats;
  DenseStereoOptions fine_options = full_;
  fine_options.min_disparity_px = lo;
  fine_options.num_disparities = hi - lo + 1;
  RectifiedStereo crop_geometry = geometry;
  crop_geometry.width_px = crop.width;
  crop_geometry.height_px = crop.height;
  crop_geometry.cx_px -= x0;
  crop_geometry.cy_px -= y0;
  DisparityImage fine;
  stats.fine = DenseStereoMatcher(fine_options).compute(left(crop), right(crop), crop_geometry, fine);
  stats.fine_px = fovea;
  stats.fine_min_disparity_px = lo;
  stats.fine_max_disparity_px = hi;

  // Each coarse pixel whose block lies inside the fovea: the mean of its block's fine matches
  // when at least half of them matched, off the ends of the search, within 1 px of each other.
  // Not where the coarse pass saw something nearer than the search within a fine window's reach:
  // a fine window that takes in a near object's texture can find a wrong peak inside the search
  // (the true one lies beyond it).
  const float accept_lo = float(lo + 1), accept_hi = float(hi - 1), nearer = float(hi - 1) / float(f);
  const int need = (f * f + 1) / 2;
  const int u0 = (fovea.x + f - 1) / f, u1 = std::min(out.disparity.cols, fovea.br().x / f);
  const int v0 = (fovea.y + f - 1) / f, v1 = std::min(out.disparity.rows, fovea.br().y / f);
  if (u1 <= u0 || v1 <= v0) return stats;
  const int reach = (r + f - 1) / f + 1;  // coarse pixels
  const cv::Rect region(u0, v0, u1 - u0, v1 - v0);
  const cv::Rect padded = cv::Rect(u0 - reach, v0 - reach, u1 - u0 + 2 * reach, v1 - v0 + 2 * reach) &
                          cv::Rect(0, 0, out.disparity.cols, out.disparity.rows);
  cv::Mat near_mask;
  cv::dilate(out.disparity(padded) > nearer, near_mask,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * reach + 1, 2 * reach + 1)));
  near_mask = near_mask(region - padded.tl());
  for (int v = v0; v < v1; ++v) {
    float* const d = out.disparity.ptr<float>(v);
    float* const c = out.confidence.ptr<float>(v);
    const std::uint8_t* const near_row = near_mask.ptr<std::uint8_t>(v - v0);
    for (int u = u0; u < u1; ++u) {
      if (near_row[u - u0]) continue;  // something nearer than the band around (NaN compares false)
      float sum = 0.0f, sum_conf = 0.0f, least = 1e9f, most = -1e9f;
      int n = 0;
      for (int j = 0; j < f; ++j) {
        const float* const fd = fine.disparity.ptr<float>(f * v + j - y0) + (f * u - x0);
        const float* const fc = fine.confidence.ptr<float>(f * v + j - y0) + (f * u - x0);
        for (int i = 0; i < f; ++i) {
          if (!(fd[i] >= accept_lo && fd[i] <= accept_hi)) continue;
          sum += fd[i];
          sum_conf += fc[i];
          least = std::min(least, fd[i]);
          most = std::max(most, fd[i]);
          ++n;
        }
      }
      if (n < need || most - least > 1.0f) continue;
      d[u] = sum / float(n * f);
      c[u] = sum_conf / float(n);
      ++stats.replaced;
    }
  }
  return stats;
}

}  // namespace sleipnir::perception
