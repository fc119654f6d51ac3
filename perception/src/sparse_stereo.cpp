#include "sleipnir/perception/sparse_stereo.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"

namespace sleipnir::perception {

const core::ParamTable<SparseStereoOptions>& SparseStereoOptions::params() {
  using O = SparseStereoOptions;
  static const auto t = core::ParamTable<O>()
      .nest(SLEIPNIR_PARAM(features))
      .nest(SLEIPNIR_PARAM(matching))
      .nest(SLEIPNIR_PARAM(refinement))
      .nest(SLEIPNIR_PARAM(polylines))
      .add(SLEIPNIR_PARAM(build_polylines), "grow, match and fill polylines (II.C-II.E)")
      .add(SLEIPNIR_PARAM(keep_rough), "keep matches whose disparity is only the window's shift")
      .add(SLEIPNIR_PARAM(coarse_to_fine),
           "the paper's coarse grid as a prefilter: fine fields search only near its disparities")
      .add(SLEIPNIR_PARAM(coarse_diameter_px), "px", 5, 101, "the prefilter's field diameter")
      .add(SLEIPNIR_PARAM(coarse_spacing_px), "px", 1, 101, "the prefilter's grid spacing")
      .add(SLEIPNIR_PARAM(coarse_margin_px), "px", 0.0, 256.0,
           "fine search reaches this far beyond the coarse neighbours' disparities")
      .add(SLEIPNIR_PARAM(threads), "", 1, 64, "bands of the grid matched in parallel")
      .add(SLEIPNIR_PARAM(raster), "what the disparity image holds", {"points", "polylines"})
      .add(SLEIPNIR_PARAM(raster_radius_px), "px", 0, 20, "each point fills a (2 r + 1)^2 square");
  return t;
}

SparseStereoOptions SparseStereoOptions::paper() { return SparseStereoOptions{}; }

SparseStereoOptions SparseStereoOptions::accurate() {
  SparseStereoOptions o;
  o.features.diameter_px = 9;
  o.features.spacing_px = 3;
  o.features.decimation = 1;
  o.features.min_contrast = 6.0;
  o.refinement.enabled = true;
  o.refinement.radius_px = 3;
  o.refinement.min_correlation = 0.9;
  o.refinement.edge_subpixel = false;  // on natural images the correlation peak is the better estimate
  o.refinement.side_windows = true;
  o.refinement.side_windows_reject = true;
  o.refinement.uniqueness_margin = 0.05;
  return o;
}

void parallel_bands(int n, int threads, const std::function<void(int, int)>& fn) {
  threads = std::clamp(threads, 1, std::max(1, n));
  if (threads == 1) {
    fn(0, n);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(fn, n * t / threads, n * (t + 1) / threads);
  fn(0, n / threads);
  for (auto& th : pool) th.join();
}

namespace {
const SparseStereoOptions& validated(const SparseStereoOptions& o) {
  const std::string src = "sparse stereo options";
  SparseStereoOptions::params().validate(o, src);
  FeatureOptions::params().validate(o.features, src, "features");
  IsolatedStereoOptions::params().validate(o.matching, src, "matching");
  RefinementOptions::params().validate(o.refinement, src, "refinement");
  PolylineOptions::params().validate(o.polylines, src, "polylines");
  if (o.features.grid != "hexagonal" && o.features.grid != "rectangular")
    throw core::InputError(src, "features.grid", "'" + o.features.grid + "' is not one of: hexagonal, rectangular");
  if (o.raster != "points" && o.raster != "polylines")
    throw core::InputError(src, "raster", "'" + o.raster + "' is not one of: points, polylines");
  return o;
}

cv::Mat to_grey(const cv::Mat& in, const char* which) {
  if (in.empty()) throw core::InputError("sparse stereo", which, "empty image");
  if (in.channels() != 1 && in.channels() != 3 && in.channels() != 4)
    throw core::InputError("sparse stereo", which, "expected a grey or colour image");
  cv::Mat grey;
  if (in.channels() == 3) cv::cvtColor(in, grey, cv::COLOR_BGR2GRAY);
  else if (in.channels() == 4) cv::cvtColor(in, grey, cv::COLOR_BGRA2GRAY);
  else grey = in;
  return grey;
}

// Float copies live in per-thread scratch buffers that keep their memory between frames (no page
// faults on every frame); a result never refers to them.
struct Scratch {
  cv::Mat left, right, left_reduced8, right_reduced8, left_reduced, right_reduced;
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}
}  // namespace

SparseStereo::SparseStereo(SparseStereoOptions options)
    : options_(validated(options)),
      bank_(std::max(5, options_.features.diameter_px / options_.features.decimation) | 1),
      fine_bank_(std::min(options_.features.diameter_px, 9) | 1) {
  if (options_.coarse_to_fine) {
    SparseStereoOptions c = SparseStereoOptions::paper();
    c.features.diameter_px = options_.coarse_diameter_px;
    c.features.spacing_px = options_.coarse_spacing_px;
    c.features.decimation = options_.coarse_diameter_px >= 15 ? 2 : 1;
    c.matching = options_.matching;
    c.build_polylines = false;
    c.threads = options_.threads;
    coarse_ = std::make_shared<const SparseStereo>(c);
  }
}

namespace {
// Per field of `fine`, the disparity range of the matched coarse fields around it, widened by
// `margin`; an empty range (first > second) where the coarse level matched nothing nearby.
std::vector<std::pair<float, float>> coarse_ranges(const FeatureMap& fine, const FeatureMap& coarse,
                                                   const std::vector<FieldMatch>& coarse_matches, double margin) {
  const FieldGrid& fg = fine.grid;
  const FieldGrid& cg = coarse.grid;
  std::vector<std::pair<float, float>> out(std::size_t(fg.size()), {1.0f, 0.0f});
  for (int r = 0; r < fg.rows; ++r) {
    const int y = fg.centre_y(r);
    const int rc = int(std::lround(double(y - cg.origin_y_px) / cg.spacing_y_px));
    for (int c = 0; c < fg.cols; ++c) {
      const int x = fg.centre_x(r, c);
      float lo = 1e9f, hi = -1e9f;
      for (int rr = rc - 1; rr <= rc + 1; ++rr) {
        if (rr < 0 || rr >= cg.rows) continue;
        const int cc = int(std::lround(double(x - cg.centre_x(rr, 0)) / cg.spacing_x_px));
        for (int k = cc - 1; k <= cc + 1; ++k) {
          if (k < 0 || k >= cg.cols) continue;
          const FieldMatch& m = coarse_matches[std::size_t(cg.index(rr, k))];
          if (!m.matched) continue;
          lo = std::min(lo, m.disparity_px);
          hi = std::max(hi, m.disparity_px);
        }
      }
      if (lo <= hi) out[std::size_t(fg.index(r, c))] = {float(lo - margin), float(hi + margin)};
    }
  }
  return out;
}
}  // namespace

namespace {

// II.A: the fields' features in both views, on the images reduced `decimation` times when the
// fields are large (as the paper did). Fills left/right (full-resolution floats) when needed later.
void detect_fields(const cv::Mat& left8, const cv::Mat& right8, const SparseStereoOptions& o, const ReceptiveFieldBank& bank,
                   Scratch& buf, SparseStereoResult& res) {
  const int n = o.features.decimation;
  // Full-resolution floats: for the fields when not decimated, and for the refinement.
  if (n == 1 || o.refinement.enabled) {
    left8.convertTo(buf.left, CV_32F);
    right8.convertTo(buf.right, CV_32F);
  }
  FeatureOptions fo = o.features;
  cv::Mat left_r = buf.left, right_r = buf.right;
  if (n > 1) {
    fo.spacing_px = std::max(1, int(std::lround(double(fo.spacing_px) / n)));
    // Whole n x n blocks only: an exact integer scale takes OpenCV's fast area path.
    const cv::Size reduced(left8.cols / n, left8.rows / n);
    const cv::Rect whole(0, 0, reduced.width * n, reduced.height * n);
    cv::resize(left8(whole), buf.left_reduced8, reduced, 0, 0, cv::INTER_AREA);
    cv::resize(right8(whole), buf.right_reduced8, reduced, 0, 0, cv::INTER_AREA);
    buf.left_reduced8.convertTo(buf.left_reduced, CV_32F);
    buf.right_reduced8.convertTo(buf.right_reduced, CV_32F);
    left_r = buf.left_reduced;
    right_r = buf.right_reduced;
  }
  const FieldGrid reduced_grid = feature_grid(left_r.cols, left_r.rows, bank, fo);
  for (FeatureMap* fm : {&res.left_features, &res.right_features}) {
    fm->grid = reduced_grid;
    fm->fields.assign(std::size_t(reduced_grid.size()), FieldFeature{});
  }
  parallel_bands(reduced_grid.rows, o.threads, [&](int r0, int r1) {
    detect_features(left_r, bank, fo, res.left_features, r0, r1);
    detect_features(right_r, bank, fo, res.right_features, r0, r1);
  });
  if (n > 1) {
    res.left_features = upscale(res.left_features, n);
    res.right_features = upscale(res.right_features, n);
  }
}

// II.B: the two one-way searches by bands of grid rows (within the coarse pass's ranges when
// there is one), then uniqueness both ways.
void isolated_stereo(const cv::Mat& left8, const cv::Mat& right8, const SparseStereoOptions& o, const SparseStereo* coarse,
                     SparseStereoResult& res) {
  const FieldGrid& grid = res.left_features.grid;
  res.isolated.left.resize(std::size_t(grid.size()));
  res.isolated.right.resize(std::size_t(grid.size()));
  std::vector<std::pair<float, float>> left_range, right_range;
  if (coarse) {
    const SparseStereoResult c = coarse->compute(left8, right8, RectifiedStereo{});
    left_range = coarse_ranges(res.left_features, c.left_features, c.isolated.left, o.coarse_margin_px);
    right_range = coarse_ranges(res.right_features, c.right_features, c.isolated.right, o.coarse_margin_px);
  }
  parallel_bands(grid.rows, o.threads, [&](int r0, int r1) {
    search_one_way(res.left_features, res.right_features, -1, o.matching, res.isolated.left, r0, r1,
                   coarse ? &left_range : nullptr);
    search_one_way(res.right_features, res.left_features, +1, o.matching, res.isolated.right, r0, r1,
                   coarse ? &right_range : nullptr);
  });
  resolve_matches(res.left_features, res.right_features, res.isolated);
}

// Candidates: every isolated match of the reference view (rough ones only when asked for or refined).
std::vector<SparseMatch> match_candidates(const SparseStereoResult& res, const SparseStereoOptions& o) {
  const FieldGrid& grid = res.left_features.grid;
  std::vector<SparseMatch> candidates;
  for (int i = 0; i < grid.size(); ++i) {
    const FieldMatch& m = res.isolated.left[std::size_t(i)];
    if (!m.matched) continue;
    if (m.partner < 0 && !o.keep_rough && !o.refinement.enabled) continue;
    const int r = i / grid.cols, c = i % grid.cols;
    SparseMatch s;
    s.field = i;
    s.partner_field = m.partner;
    s.type = res.left_features.fields[std::size_t(i)].type;
    s.x_px = res.left_features.edge_x(r, c);
    s.y_px = float(grid.centre_y(r));
    s.disparity_px = m.disparity_px;
    s.confidence = m.mutual ? 0.9f : (m.partner >= 0 ? 0.6f : 0.3f);
    candidates.push_back(s);
  }
  return candidates;
}

// Past the paper: each candidate refined along the epipolar line (sparse_refinement.hpp).
std::vector<RefineStatus> refine_candidates(const cv::Mat& left, const cv::Mat& right, const SparseStereoOptions& o,
                                            int spacing_px, const ReceptiveFieldBank& fine_bank,
                                            std::vector<SparseMatch>& candidates) {
  std::vector<RefineStatus> status(candidates.size(), RefineStatus::kOk);
  if (!o.refinement.enabled) return status;
  const int radius = o.refinement.radius_px > 0 ? o.refinement.radius_px : spacing_px;
  parallel_bands(int(candidates.size()), o.threads, [&](int b, int e) {
    for (int k = b; k < e; ++k) {
      SparseMatch& s = candidates[std::size_t(k)];
      const RefinedDisparity rd = refine_disparity(left, right, int(std::lround(s.x_px)), int(s.y_px), s.disparity_px,
                                                   s.x_px, o.matching.max_disparity_px, radius, o.refinement, &fine_bank);
      status[std::size_t(k)] = rd.status;
      s.disparity_px = rd.disparity_px;
      s.x_px += float(rd.x_shift_px);
      s.confidence = std::clamp(rd.correlation, 0.0f, 1.0f);
    }
  });
  return status;
}

// The candidates that survived refinement become the result's matches; the rest are counted.
SparseStereoStats keep_matches(const std::vector<SparseMatch>& candidates, const std::vector<RefineStatus>& status,
                               const SparseStereoOptions& o, SparseStereoResult& res) {
  SparseStereoStats st;
  for (const auto& f : res.left_features.fields) {
    st.features_left += f.type != FeatureType::kNone;
    st.stereo_features_left += has_stereo_component(f.type);
  }
  st.isolated_matches = int(candidates.size());
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    st.mutual += res.isolated.left[std::size_t(candidates[k].field)].mutual;
    switch (status[k]) {
      case RefineStatus::kOk: res.matches.push_back(candidates[k]); break;
      case RefineStatus::kFlat:
      case RefineStatus::kWeak: ++st.weak; break;
      case RefineStatus::kInconsistent: ++st.inconsistent; break;
      case RefineStatus::kAtSearchEdge: ++st.at_search_edge; break;
      case RefineStatus::kAmbiguous: ++st.ambiguous; break;
      case RefineStatus::kOutside: break;
    }
  }
  st.refined = o.refinement.enabled ? int(res.matches.size()) : 0;
  return st;
}

// II.C to II.E: polylines grown in both views from the matched fields, matched as polylines,
// their disparities filled, and (with a geometry) turned into metres.
void build_polylines(const SparseStereoOptions& o, const RectifiedStereo& geometry, SparseStereoResult& res) {
  const FieldGrid& grid = res.left_features.grid;
  const float nan = DisparityImage::unknown();
  std::vector<float> left_d(std::size_t(grid.size()), nan), right_d(std::size_t(grid.size()), nan);
  std::vector<int> left_partner(std::size_t(grid.size()), -1);
  for (const auto& s : res.matches) {
    left_d[std::size_t(s.field)] = s.disparity_px;
    if (s.partner_field >= 0) {
      left_partner[std::size_t(s.field)] = s.partner_field;
      right_d[std::size_t(s.partner_field)] = s.disparity_px;
    }
  }
  for (int j = 0; j < grid.size(); ++j) {
    const FieldMatch& m = res.isolated.right[std::size_t(j)];
    if (std::isnan(right_d[std::size_t(j)]) && m.matched && m.partner < 0 && o.keep_rough)
      right_d[std::size_t(j)] = m.disparity_px;
  }
  res.polylines = grow_polylines(res.left_features, left_d, o.polylines);
  res.right_polylines = grow_polylines(res.right_features, right_d, o.polylines);
  // II.D in the paper's order: one-to-one by merging, readjusting and splitting; the fragments
  // reassembled; lines with no stereo of their own joined to their neighbours; the rest filled.
  match_polylines(res.polylines, res.right_polylines, left_partner, grid, o.polylines);
  reassemble_fragments(res.polylines, res.right_polylines, grid, o.polylines);
  for (auto* lines : {&res.polylines, &res.right_polylines}) {
    join_unmatched_polylines(*lines, grid, o.polylines.join_unmatched_reach_fields);
    for (auto& p : *lines) {
      fill_disparities(p);
      smooth_disparities(p, o.polylines.smooth_radius_vertices);  // II.E: depth smooth along the line
    }
  }
  if (geometry.fx_px > 0.0 && geometry.baseline_m > 0.0)
    res.polylines_m = polylines_to_metres(res.polylines, geometry, o.polylines.simplify_tolerance_m);
}

}  // namespace

SparseStereoResult SparseStereo::compute(const cv::Mat& left_in, const cv::Mat& right_in, const RectifiedStereo& geometry,
                                         SparseStereoStats* stats) const {
  if (left_in.size() != right_in.size()) {
    throw core::InputError("sparse stereo", "right", "size " + std::to_string(right_in.cols) + "x" +
                                                         std::to_string(right_in.rows) + " differs from the left's " +
                                                         std::to_string(left_in.cols) + "x" + std::to_string(left_in.rows));
  }
  const cv::Mat left8 = to_grey(left_in, "left"), right8 = to_grey(right_in, "right");
  Scratch& buf = scratch();
  SparseStereoResult res;
  res.geometry = geometry;
  detect_fields(left8, right8, options_, bank_, buf, res);
  isolated_stereo(left8, right8, options_, coarse_.get(), res);
  auto candidates = match_candidates(res, options_);
  const auto status = refine_candidates(buf.left, buf.right, options_, res.left_features.grid.spacing_x_px, fine_bank_, candidates);
  const SparseStereoStats st = keep_matches(candidates, status, options_, res);
  if (geometry.fx_px > 0.0 && geometry.baseline_m > 0.0)
    for (auto& s : res.matches) s.point_m = geometry.point_m(s.x_px, s.y_px, s.disparity_px);
  if (options_.build_polylines) build_polylines(options_, geometry, res);
  if (stats) *stats = st;
  return res;
}

DisparityImage SparseStereo::rasterize(const SparseStereoResult& result, int width_px, int height_px, double t_s) const {
  DisparityImage out;
  out.disparity = cv::Mat(height_px, width_px, CV_32FC1, cv::Scalar(DisparityImage::unknown()));
  out.confidence = cv::Mat(height_px, width_px, CV_32FC1, cv::Scalar(0.0f));
  out.geometry = result.geometry;
  out.t_s = t_s;
  const int rad = options_.raster_radius_px;
  const auto put = [&](float x, float y, float d, float conf) {
    const int cx = int(std::lround(x)), cy = int(std::lround(y));
    for (int v = cy - rad; v <= cy + rad; ++v) {
      if (v < 0 || v >= height_px) continue;
      for (int u = cx - rad; u <= cx + rad; ++u) {
        if (u < 0 || u >= width_px) continue;
        float& c = out.confidence.at<float>(v, u);
        if (conf < c) continue;
        c = conf;
        out.disparity.at<float>(v, u) = d;
      }
    }
  };
  if (options_.raster == "polylines") {
    for (const auto& p : result.polylines) {
      for (std::size_t k = 0; k + 1 < p.vertices.size(); ++k) {
        const auto& a = p.vertices[k];
        const auto& b = p.vertices[k + 1];
        if (!std::isfinite(a.disparity_px) || !std::isfinite(b.disparity_px)) continue;
        const int steps = std::max(1, int(std::ceil(std::max(std::fabs(b.x_px - a.x_px), std::fabs(b.y_px - a.y_px)))));
        for (int s = 0; s <= steps; ++s) {
          const float t = float(s) / float(steps);
          put(a.x_px + t * (b.x_px - a.x_px), a.y_px + t * (b.y_px - a.y_px),
              a.disparity_px + t * (b.disparity_px - a.disparity_px), 0.5f);
        }
      }
    }
  }
  for (const auto& s : result.matches) put(s.x_px, s.y_px, s.disparity_px, std::max(s.confidence, 0.51f));
  return out;
}

}  // namespace sleipnir::perception
