// `sleipnir stereo`: matches one rectified pair with any perception::StereoMatcher (our dense area
// correlation, the sparse non-pixel method, OpenCV's StereoBM / StereoSGBM), prints timing and,
// with ground truth, the error rates; a sparse matcher's score sits beside its peers' on the very
// pixels it returned.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/params.hpp"
#include "sleipnir/core/limits.hpp"
#include "sleipnir/perception/calibration.hpp"
#include "sleipnir/perception/image_file.hpp"
#include "sleipnir/perception/mirror_box.hpp"
#include "sleipnir/perception/stereo_matcher.hpp"
#include "sleipnir/perception/stereo_metrics.hpp"
#include "sleipnir/report/depth_plot.hpp"
#include "sleipnir/report/sparse_stereo_plot.hpp"
#include "sleipnir/report/track_plot.hpp"
#include "sleipnir/vehicle/vehicle_config.hpp"

namespace sleipnir::apps {

namespace {

namespace p = sleipnir::perception;

struct StereoArgs {
  std::string left, right, frame, method = "sparse", gt, mask, out, viz, viz_segments, config, preset = "accurate";
  int max_disparity = 64;
  double gt_scale = 1.0;
  int repeat = 1;
  int threads = 1;
  bool json = false;
};

cv::Mat read_grey(const std::string& path, std::int64_t max_pixels) {
  return p::read_image(path, cv::IMREAD_GRAYSCALE, max_pixels, "image");
}

// What OpenCV's matchers need of a pair, checked here (an assertion inside StereoSGBM escapes its
// destructor and aborts): BM's 15-px window fits the image; SGBM searches fewer disparities than
// the image is wide.
void check_opencv_matcher(const std::string& method, const cv::Mat& left, int max_disparity, const std::string& source) {
  const int nd = std::max(16, (max_disparity + 15) / 16 * 16);
  if (method == "bm" && (left.cols < 16 || left.rows < 16)) {
    throw core::InputError(source, "", fmt::format("{}x{} px is smaller than StereoBM's 15 px window needs (16 x 16 px)",
                                                   left.cols, left.rows));
  }
  if (method == "sgbm" && left.cols <= nd) {
    throw core::InputError(source, "", fmt::format("{} px wide, but --max-disparity {} searches {} disparities (rounded "
                                                   "up to 16s): StereoSGBM needs an image wider than that",
                                                   left.cols, max_disparity, nd));
  }
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

void write_disparity_png(const std::string& path, const cv::Mat& d) {
  // 16-bit, value = disparity * 256, 0 = unknown (the KITTI encoding).
  cv::Mat out(d.size(), CV_16UC1, cv::Scalar(0));
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const float v = d.at<float>(y, x);
      if (std::isfinite(v) && v > 0.0f) out.at<std::uint16_t>(y, x) = cv::saturate_cast<std::uint16_t>(v * 256.0f);
    }
  report::write_png(path, out);
}

// The options of every matcher: the sparse preset, the search range, the threads, and the
// --config file's perception sections over them.
p::StereoOptions stereo_options(const StereoArgs& a) {
  p::StereoOptions o;
  o.sparse = a.preset == "paper" ? p::SparseStereoOptions::paper() : p::SparseStereoOptions::accurate();
  if (!a.config.empty()) {
    const auto cfg = core::ConfigFile::load(a.config);
    const YAML::Node root = cfg.root();
    if (root["perception"] && root["perception"]["sparse_stereo"])
      p::SparseStereoOptions::params().apply(root["perception"]["sparse_stereo"], o.sparse, cfg.source(),
                                             "perception.sparse_stereo");
    if (root["perception"] && root["perception"]["dense_stereo"])
      p::DenseStereoOptions::params().apply(root["perception"]["dense_stereo"], o.dense, cfg.source(),
                                            "perception.dense_stereo");
  }
  o.sparse.matching.max_disparity_px = a.max_disparity;
  o.sparse.threads = a.threads;
  // N disparities, 0 to N - 1 (as OpenCV's numDisparities; the peers round up to 16s).
  o.dense.min_disparity_px = 0;
  o.dense.num_disparities = std::max(2, a.max_disparity);
  o.opencv.num_disparities = a.max_disparity;
  return o;
}

// A sparse result's points as (x, y, disparity).
std::vector<cv::Point3f> points_of(const p::SparseStereoResult& r) {
  std::vector<cv::Point3f> pts;
  for (const auto& m : r.matches) pts.emplace_back(m.x_px, m.y_px, m.disparity_px);
  return pts;
}

// The reference view's polyline vertices that carry a disparity (measured or filled in), as (x, y, disparity).
std::vector<cv::Point3f> polyline_vertices_of(const p::SparseStereoResult& r) {
  std::vector<cv::Point3f> pts;
  for (const auto& line : r.polylines)
    for (const auto& v : line.vertices)
      if (std::isfinite(v.disparity_px)) pts.emplace_back(v.x_px, v.y_px, v.disparity_px);
  return pts;
}

void run_stereo(const StereoArgs& a) {
  // --config is read as the program reads a configuration (the root table: an unknown section or
  // a duplicate key is refused); its perception.sparse_stereo goes over the preset below.
  std::optional<core::ConfigFile> config;
  core::InputLimits limits;
  if (!a.config.empty()) {
    config = core::ConfigFile::load(a.config);
    limits = vehicle::vehicle_config(*config).limits;
  }
  cv::Mat left, right;
  if (!a.frame.empty()) {
    const auto pair = p::split_mirror_frame(read_grey(a.frame, limits.max_image_pixels), a.frame);
    left = pair.reference;
    right = pair.other;
  } else {
    if (a.left.empty() || a.right.empty()) throw core::InputError("sleipnir stereo", "", "give --left and --right, or --frame");
    left = read_grey(a.left, limits.max_image_pixels);
    right = read_grey(a.right, limits.max_image_pixels);
    if (left.size() != right.size())
      throw core::InputError(a.right, "", fmt::format("--right image is {}x{}, the --left image {}x{}", right.cols,
                                                      right.rows, left.cols, left.rows));
  }
  check_opencv_matcher(a.method, left, a.max_disparity, a.frame.empty() ? a.left : a.frame);
  if (a.max_disparity >= left.cols)
    throw core::InputError("--max-disparity", "",
                           fmt::format("{} px is not narrower than the image ({} px wide)", a.max_disparity, left.cols));
  cv::Mat gt, mask;
  if (!a.gt.empty()) {
    gt = p::load_ground_truth(a.gt, a.gt_scale, limits.max_image_pixels);
    if (gt.size() != left.size()) throw core::InputError(a.gt, "", "ground truth size differs from the images'");
    if (!a.mask.empty()) mask = p::load_mask(a.mask, left.size(), limits.max_image_pixels);
  }

  const p::StereoOptions options = stereo_options(a);
  const auto matcher = p::StereoMatcher::create(a.method, options, "--method");  // filter tables: set-up, not timed
  cv::setNumThreads(a.threads);
  p::StereoOutput out;
  core::SteadyClock clock;
  std::vector<double> times;
  for (int k = 0; k < a.repeat; ++k) {
    const double t0 = clock.now_s();
    matcher->compute(left, right, p::RectifiedStereo{}, out);
    times.push_back((clock.now_s() - t0) * 1e3);
  }
  const bool sparse = matcher->method() == p::StereoMethod::kSparse;

  nlohmann::json j;
  j["method"] = a.method;
  j["width"] = left.cols;
  j["height"] = left.rows;
  j["ms"] = median(times);
  j["points"] = out.matched;
  if (sparse) {
    j["polylines"] = out.sparse.polylines.size();
    int features = 0;
    for (const auto& f : out.sparse.left_features.fields) features += f.type != p::FeatureType::kNone;
    j["features"] = features;
  }
  p::DisparityErrors err;
  if (!gt.empty()) {
    const auto points = points_of(out.sparse);
    err = sparse ? p::evaluate_points(points, gt, mask) : p::evaluate_dense(out.disparity.disparity, gt, mask);
    j["evaluated"] = err.evaluated;
    j["scored"] = err.scored;
    j["density"] = err.density;
    j["bad1"] = err.bad1;
    j["bad2"] = err.bad2;
    j["bad3"] = err.bad3;
    j["median_abs_err_px"] = err.median_abs_err_px;
    j["rms_err_px"] = err.rms_err_px;
    // The polyline stage (II.C to II.E) on its own: its vertices with a disparity, scored alike.
    if (sparse) {
      const auto line_err = p::evaluate_points(polyline_vertices_of(out.sparse), gt, mask);
      j["polyline_scored"] = line_err.scored;
      j["polyline_bad1"] = line_err.bad1;
      j["polyline_median_abs_err_px"] = line_err.median_abs_err_px;
    }
    // A sparse matcher beside its peers on the very pixels it returned (like with like): both
    // scored over its points where the peer has a disparity too.
    if (sparse) {
      for (const p::StereoMethod peer : {p::StereoMethod::kSgbm, p::StereoMethod::kBm}) {
        p::StereoOutput peer_out;
        p::StereoMatcher::create(peer, options)->compute(left, right, p::RectifiedStereo{}, peer_out);
        const auto same = p::evaluate_same_pixels(points, peer_out.disparity.disparity, gt, mask);
        const std::string name = p::to_string(peer);
        j[name + "_scored_same_pixels"] = same.peer.scored;
        j[name + "_bad1_same_pixels"] = same.peer.bad1;
        j[name + "_bad2_same_pixels"] = same.peer.bad2;
        j["bad1_same_pixels_as_" + name] = same.points.bad1;  // this matcher over those pixels
        j["bad2_same_pixels_as_" + name] = same.points.bad2;
      }
    }
  }
  if (!a.out.empty()) write_disparity_png(a.out, out.disparity.disparity);
  if (!a.viz.empty()) {
    const cv::Mat picture = sparse ? report::draw_polylines_by_range(left, out.sparse, a.max_disparity)
                                   : report::colour_disparity(out.disparity.disparity, a.max_disparity);
    report::write_png(a.viz, picture);
  }
  if (!a.viz_segments.empty()) {
    if (!sparse) throw core::InputError("--viz-segments", "", "only the sparse method has line segments");
    report::write_png(a.viz_segments, report::draw_segments(left, out.sparse.left_features, options.sparse.features.diameter_px));
  }
  if (a.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << fmt::format("{}: {}x{} px, {:.2f} ms, {} {}", a.method, left.cols, left.rows, j["ms"].get<double>(),
                             out.matched, sparse ? "points" : "pixels with a disparity");
    if (!gt.empty()) {
      std::cout << fmt::format(", density {:.1f} %, bad>1 {:.2f} %, bad>2 {:.2f} %, bad>3 {:.2f} %, median error {:.3f} px",
                               100 * err.density, 100 * err.bad1, 100 * err.bad2, 100 * err.bad3, err.median_abs_err_px);
      if (j.contains("sgbm_bad1_same_pixels"))
        std::cout << fmt::format("; on the {} pixels SGBM matched too: this {:.2f} %, SGBM {:.2f} % bad>1",
                                 j["sgbm_scored_same_pixels"].get<int>(), 100 * j["bad1_same_pixels_as_sgbm"].get<double>(),
                                 100 * j["sgbm_bad1_same_pixels"].get<double>());
    }
    std::cout << "\n";
  }
}

}  // namespace

void register_stereo(CLI::App& app) {
  auto* cmd = app.add_subcommand("stereo", "Match a rectified stereo pair (dense, sparse non-pixel, or OpenCV BM/SGBM)");
  static StereoArgs a;
  std::vector<std::string> methods;
  for (const auto& [word, value] : p::stereo_method_words()) methods.push_back(word);
  cmd->add_option("--left", a.left, "reference (left) image");
  cmd->add_option("--right", a.right, "other (right) image");
  cmd->add_option("--frame", a.frame, "a mirror-box frame instead of --left/--right (split, unmirrored, transposed)");
  cmd->add_option("--method", a.method, "dense, sparse, bm or sgbm")->check(CLI::IsMember(methods));
  cmd->add_option("--max-disparity", a.max_disparity,
                  "disparities searched, 0 to N - 1 px (rounded up to 16s for bm/sgbm); less than the image width")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--gt", a.gt, "ground-truth disparity PNG (read unchanged; disparity = value / scale, 0 unknown)");
  cmd->add_option("--gt-scale", a.gt_scale, "ground-truth scale")->check(positive_number());
  cmd->add_option("--mask", a.mask, "evaluation mask PNG (255 = evaluated)");
  cmd->add_option("--repeat", a.repeat, "matching runs; ms is their median")->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", a.threads, "threads")->check(CLI::Range(1, 64));
  cmd->add_option("--preset", a.preset, "sparse settings: paper (D 21, no refinement) or accurate")
      ->check(CLI::IsMember({"paper", "accurate"}));
  cmd->add_option("--config", a.config, "YAML whose perception.sparse_stereo / dense_stereo sections apply over the preset");
  cmd->add_flag("--json", a.json, "print one JSON object");
  cmd->add_option("--out", a.out, "write the disparity as a 16-bit PNG (value = d * 256, 0 unknown)");
  cmd->add_option("--viz", a.viz, "write a picture: polylines coloured by range (sparse) or the colour-coded disparity");
  cmd->add_option("--viz-segments", a.viz_segments, "sparse: write the fields' line segments over the image");
  cmd->callback([cmd] {
    if (cmd->get_subcommands().empty()) run_stereo(a);
  });
  register_calibrate(*cmd);
  register_ground(*cmd);
}

}  // namespace sleipnir::apps
