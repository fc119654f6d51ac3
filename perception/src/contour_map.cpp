#include "sleipnir/perception/contour_map.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace sleipnir::perception {

namespace {
ContourStatus check(const DisparityImage& img, const CuttingSurfaceTables& t) {
  if (img.disparity.type() != CV_32FC1) return ContourStatus::kNotFloat;
  if (img.disparity.cols != t.width() || img.disparity.rows != t.height()) return ContourStatus::kSizeMismatch;
  return ContourStatus::kOk;
}
}  // namespace

namespace {
// Pass 1 of one row, branch-free so that the compiler vectorises it (restrict-qualified parameters:
// the byte stores of the class image must not be taken to alias the float rows): the classes, the
// row's obstacle disparities (0 elsewhere) and the column sums.
template <bool kObstacleGreater, bool kOverheadGreater>
void classify_row(const float* __restrict d, const float* __restrict tob, const float* __restrict tov,
                  std::uint8_t* __restrict c, float* __restrict ob, float* __restrict weight, int w) {
  for (int u = 0; u < w; ++u) {
    const float dv = d[u];
    // NaN fails every comparison, so unknown pixels fall through to kUnknown.
    const int known = dv > 0.0f;
    const int above_obstacle = known & int(kObstacleGreater ? dv > tob[u] : dv < tob[u]);
    const int above_overhead = known & int(kOverheadGreater ? dv > tov[u] : dv < tov[u]);
    // unknown 0, ground 1, obstacle 2, overhead 3 (overhead wins: it may lie beyond the obstacle volume).
    c[u] = std::uint8_t(known * (1 + above_obstacle * (1 - above_overhead) + 2 * above_overhead));
    const float o = (above_obstacle & (above_overhead ^ 1)) ? dv : 0.0f;
    ob[u] = o;
    weight[u] += o;
  }
}

// Pass 2 of one row: the nearest obstacle cell per column, branch-free; returns the row's obstacle cells.
int nearest_obstacles(const float* __restrict ob, float* __restrict nearest, int* __restrict nearest_row, int v, int w) {
  int cells = 0;
  for (int u = 0; u < w; ++u) {
    // Non-negative floats order as their bit patterns do: integer compares vectorise.
    const std::int32_t o = std::bit_cast<std::int32_t>(ob[u]);
    const std::int32_t n = std::bit_cast<std::int32_t>(nearest[u]);
    const int nearer = o > n;
    nearest[u] = std::bit_cast<float>(nearer ? o : n);
    nearest_row[u] = nearer ? v : nearest_row[u];
    cells += o > 0;
  }
  return cells;
}

// The hot loop, specialised on the two surfaces' orientations (see CuttingSurfaceTable).
template <bool kObstacleGreater, bool kOverheadGreater>
int classify_rows(const DisparityImage& img, const CuttingSurfaceTables& tables, ContourMap& out) {
  const int w = tables.width(), h = tables.height();
  float* weight = out.column_weight.data();
  float* nearest = out.column_max_disparity_px.data();
  int* nearest_row = out.column_max_row.data();
  thread_local std::vector<float> row;  // reused between calls on this thread
  row.resize(std::size_t(w));
  float* ob = row.data();
  int cells = 0;
  for (int v = 0; v < h; ++v) {
    classify_row<kObstacleGreater, kOverheadGreater>(
        img.disparity.ptr<float>(v), tables.obstacle_surface().threshold_px.ptr<float>(v),
        tables.overhead_surface().threshold_px.ptr<float>(v), out.classes.ptr<std::uint8_t>(v), ob, weight, w);
    cells += nearest_obstacles(ob, nearest, nearest_row, v, w);
  }
  return cells;
}
// An obstacle stands up from the ground: in each image column its pixels form a vertical run, and a run
// spanning less than `extent_m` of height at its range (extent * d / B pixels, square pixels) is a
// mismatch, not an obstacle. Such runs become unknown. Returns the pixels demoted.
int drop_short_runs(const DisparityImage& img, double extent_m, double baseline_m, ContourMap& out) {
  const int w = out.classes.cols, h = out.classes.rows;
  const auto obstacle = std::uint8_t(ContourClass::kObstacle);
  std::vector<int> start(std::size_t(w), -1);
  std::vector<float> sum(std::size_t(w), 0.0f);
  int demoted = 0;
  const auto close = [&](int u, int end) {
    const int n = end - start[std::size_t(u)];
    const double mean_d = sum[std::size_t(u)] / float(n);
    if (n < std::max(2.0, extent_m * mean_d / baseline_m)) {
      for (int v = start[std::size_t(u)]; v < end; ++v) out.classes.ptr<std::uint8_t>(v)[u] = std::uint8_t(ContourClass::kUnknown);
      demoted += n;
    }
    start[std::size_t(u)] = -1;
    sum[std::size_t(u)] = 0.0f;
  };
  for (int v = 0; v < h; ++v) {
    const std::uint8_t* c = out.classes.ptr<std::uint8_t>(v);
    const float* d = img.disparity.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      if (c[u] == obstacle) {
        if (start[std::size_t(u)] < 0) start[std::size_t(u)] = v;
        sum[std::size_t(u)] += d[u];
      } else if (start[std::size_t(u)] >= 0) {
        close(u, v);
      }
    }
  }
  for (int u = 0; u < w; ++u)
    if (start[std::size_t(u)] >= 0) close(u, h);
  return demoted;
}

// The column statistics again from the classes (after runs were dropped).
void recount_columns(const DisparityImage& img, ContourMap& out) {
  const int w = out.classes.cols, h = out.classes.rows;
  std::fill(out.column_weight.begin(), out.column_weight.end(), 0.0f);
  std::fill(out.column_max_disparity_px.begin(), out.column_max_disparity_px.end(), 0.0f);
  std::fill(out.column_max_row.begin(), out.column_max_row.end(), -1);
  out.obstacle_cells = 0;
  for (int v = 0; v < h; ++v) {
    const std::uint8_t* c = out.classes.ptr<std::uint8_t>(v);
    const float* d = img.disparity.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      if (c[u] != std::uint8_t(ContourClass::kObstacle)) continue;
      out.column_weight[std::size_t(u)] += d[u];
      if (d[u] > out.column_max_disparity_px[std::size_t(u)]) {
        out.column_max_disparity_px[std::size_t(u)] = d[u];
        out.column_max_row[std::size_t(u)] = v;
      }
      ++out.obstacle_cells;
    }
  }
}
}  // namespace

ContourStatus classify_contours(const DisparityImage& img, const CuttingSurfaceTables& tables, ContourMap& out) {
  if (const auto s = check(img, tables); s != ContourStatus::kOk) return s;
  const int w = tables.width(), h = tables.height();
  out.classes.create(h, w, CV_8UC1);
  out.column_weight.assign(std::size_t(w), 0.0f);
  out.column_max_disparity_px.assign(std::size_t(w), 0.0f);
  out.column_max_row.assign(std::size_t(w), -1);
  out.t_s = img.t_s;
  const bool ob = tables.obstacle_surface().above_when_greater, ov = tables.overhead_surface().above_when_greater;
  out.obstacle_cells = ob ? (ov ? classify_rows<true, true>(img, tables, out) : classify_rows<true, false>(img, tables, out))
                          : (ov ? classify_rows<false, true>(img, tables, out) : classify_rows<false, false>(img, tables, out));
  const double extent = tables.options().min_obstacle_extent_m;
  if (extent > 0.0 && out.obstacle_cells > 0 && drop_short_runs(img, extent, tables.geometry().baseline_m, out) > 0) {
    recount_columns(img, out);
  }
  return ContourStatus::kOk;
}

ContourStatus quantise_range(const DisparityImage& img, const CuttingSurfaceTables& tables, cv::Mat& bands) {
  if (const auto s = check(img, tables); s != ContourStatus::kOk) return s;
  const int w = tables.width(), h = tables.height();
  const auto& thr = tables.range_thresholds();
  const int nb = int(thr.size());
  bands.create(h, w, CV_8UC1);
  for (int v = 0; v < h; ++v) {
    const float* d = img.disparity.ptr<float>(v);
    std::uint8_t* b = bands.ptr<std::uint8_t>(v);
    for (int u = 0; u < w; ++u) {
      if (!(d[u] > 0.0f)) {
        b[u] = 255;
        continue;
      }
      int k = 0;  // count of boundaries the point is beyond
      while (k < nb && !(d[u] > thr[std::size_t(k)].ptr<float>(v)[u])) ++k;
      b[u] = std::uint8_t(k);
    }
  }
  return ContourStatus::kOk;
}

}  // namespace sleipnir::perception
