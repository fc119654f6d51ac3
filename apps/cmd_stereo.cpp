// `sleipnir stereo`: matches one rectified pair with the sparse non-pixel method (or OpenCV's
// StereoBM / StereoSGBM for comparison), prints timing and, with ground truth, the error rates.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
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
#include "sleipnir/perception/sparse_stereo.hpp"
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

// The dense peers: OpenCV's matchers with the settings of stereo/REFERENCE.md.
cv::Mat opencv_disparity(const std::string& method, const cv::Mat& left, const cv::Mat& right, int max_disparity,
                         int repeat, double& ms) {
  const int nd = std::max(16, (max_disparity + 15) / 16 * 16);
  cv::Ptr<cv::StereoMatcher> m;
  if (method == "bm") {
    m = cv::StereoBM::create(nd, 15);
  } else {
    m = cv::StereoSGBM::create(0, nd, 5, 200, 800, 0, 0, 10, 0, 0, cv::StereoSGBM::MODE_SGBM_3WAY);
  }
  core::SteadyClock clock;
  std::vector<double> times;
  cv::Mat raw;
  for (int k = 0; k < repeat; ++k) {
    const double t0 = clock.now_s();
    m->compute(left, right, raw);
    times.push_back((clock.now_s() - t0) * 1e3);
  }
  ms = median(times);
  cv::Mat d;
  raw.convertTo(d, CV_32F, 1.0 / 16.0);
  d.setTo(std::numeric_limits<float>::quiet_NaN(), raw < 0);
  return d;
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
      throw core::InputError(a.right, "", fmt::format("size {}x{} differs from the left image's {}x{}", right.cols,
                                                       right.rows, left.cols, left.rows));
  }
  cv::Mat gt, mask;
  if (!a.gt.empty()) {
    for (const auto& path : {a.gt, a.mask}) {
      if (path.empty()) continue;
      if (const auto h = p::read_image_header(path)) p::check_image_pixels(h->width_px, h->height_px, limits.max_image_pixels, path);
    }
    gt = p::load_ground_truth(a.gt, a.gt_scale);
    if (gt.size() != left.size()) throw core::InputError(a.gt, "", "ground truth size differs from the images'");
    if (!a.mask.empty()) mask = p::load_mask(a.mask, left.size());
  }
  nlohmann::json j;
  j["method"] = a.method;
  j["width"] = left.cols;
  j["height"] = left.rows;
  double ms = 0.0;
  cv::Mat dense;
  p::DisparityErrors err;
  int points = 0;
  if (a.method == "sparse") {
    p::SparseStereoOptions o = a.preset == "paper" ? p::SparseStereoOptions::paper() : p::SparseStereoOptions::accurate();
    o.matching.max_disparity_px = a.max_disparity;
    o.threads = a.threads;
    if (config) {
      // Apply the file's section over the preset.
      const YAML::Node root = config->root();
      if (root["perception"] && root["perception"]["sparse_stereo"])
        p::SparseStereoOptions::params().apply(root["perception"]["sparse_stereo"], o, config->source(), "perception.sparse_stereo");
    }
    const p::SparseStereo matcher(o);  // filter tables: one-time set-up, not timed
    core::SteadyClock clock;
    std::vector<double> times;
    p::SparseStereoResult res;
    p::SparseStereoStats stats;
    try {
      for (int k = 0; k < a.repeat; ++k) {
        const double t0 = clock.now_s();
        res = matcher.compute(left, right, p::RectifiedStereo{}, &stats);
        times.push_back((clock.now_s() - t0) * 1e3);
      }
    } catch (const cv::Exception& e) {
      throw core::InputError(a.frame.empty() ? a.left : a.frame, "", "the sparse matcher cannot match it: OpenCV: " + e.err);
    }
    ms = median(times);
    points = int(res.matches.size());
    j["polylines"] = res.polylines.size();
    j["features"] = stats.features_left;
    j["isolated_matches"] = stats.isolated_matches;
    if (!gt.empty()) {
      std::vector<cv::Point3f> pts;
      for (const auto& m : res.matches) pts.emplace_back(m.x_px, m.y_px, m.disparity_px);
      err = p::evaluate_points(pts, gt, mask);
    }
    if (!a.out.empty()) write_disparity_png(a.out, matcher.rasterize(res, left.cols, left.rows).disparity);
    if (!a.viz.empty()) report::write_png(a.viz, report::draw_polylines_by_range(left, res, a.max_disparity));
    if (!a.viz_segments.empty()) report::write_png(a.viz_segments, report::draw_segments(left, res.left_features, o.features.diameter_px));
  } else {
    const std::string source = a.frame.empty() ? a.left : a.frame;
    check_opencv_matcher(a.method, left, a.max_disparity, source);
    cv::setNumThreads(a.threads);
    try {
      dense = opencv_disparity(a.method, left, right, a.max_disparity, a.repeat, ms);
    } catch (const cv::Exception& e) {
      throw core::InputError(source, "", "OpenCV's " + a.method + " cannot match it: " + e.err);
    }
    points = cv::countNonZero(dense == dense);  // NaN != NaN
    if (!gt.empty()) err = p::evaluate_dense(dense, gt, mask);
    if (!a.out.empty()) write_disparity_png(a.out, dense);
    if (!a.viz.empty()) report::write_png(a.viz, report::colour_disparity(dense, a.max_disparity));
  }
  j["ms"] = ms;
  j["points"] = points;
  if (!gt.empty()) {
    j["evaluated"] = err.evaluated;
    j["scored"] = err.scored;
    j["density"] = err.density;
    j["bad1"] = err.bad1;
    j["bad2"] = err.bad2;
    j["bad3"] = err.bad3;
    j["median_abs_err_px"] = err.median_abs_err_px;
    j["rms_err_px"] = err.rms_err_px;
  }
  if (a.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << fmt::format("{}: {}x{} px, {:.2f} ms, {} points", a.method, left.cols, left.rows, ms, points);
    if (!gt.empty())
      std::cout << fmt::format(", density {:.1f} %, bad>1 {:.2f} %, bad>2 {:.2f} %, bad>3 {:.2f} %, median error {:.3f} px",
                               100 * err.density, 100 * err.bad1, 100 * err.bad2, 100 * err.bad3, err.median_abs_err_px);
    std::cout << "\n";
  }
}

}  // namespace

void register_stereo(CLI::App& app) {
  auto* cmd = app.add_subcommand("stereo", "Match a rectified stereo pair (sparse non-pixel stereo, or OpenCV BM/SGBM)");
  static StereoArgs a;
  cmd->add_option("--left", a.left, "reference (left) image");
  cmd->add_option("--right", a.right, "other (right) image");
  cmd->add_option("--frame", a.frame, "a mirror-box frame instead of --left/--right (split, unmirrored, transposed)");
  cmd->add_option("--method", a.method, "sparse, bm or sgbm")->check(CLI::IsMember({"sparse", "bm", "sgbm"}));
  cmd->add_option("--max-disparity", a.max_disparity, "largest disparity searched, px (rounded up to 16s for bm/sgbm)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--gt", a.gt, "ground-truth disparity PNG (read unchanged; disparity = value / scale, 0 unknown)");
  cmd->add_option("--gt-scale", a.gt_scale, "ground-truth scale")->check(positive_number());
  cmd->add_option("--mask", a.mask, "evaluation mask PNG (255 = evaluated)");
  cmd->add_option("--repeat", a.repeat, "matching runs; ms is their median")->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", a.threads, "threads")->check(CLI::Range(1, 64));
  cmd->add_option("--preset", a.preset, "sparse settings: paper (D 21, no refinement) or accurate")
      ->check(CLI::IsMember({"paper", "accurate"}));
  cmd->add_option("--config", a.config, "YAML with a perception.sparse_stereo section applied over the preset");
  cmd->add_flag("--json", a.json, "print one JSON object");
  cmd->add_option("--out", a.out, "write the disparity as a 16-bit PNG (value = d * 256, 0 unknown)");
  cmd->add_option("--viz", a.viz, "write a picture: polylines coloured by range (sparse) or the colour-coded disparity");
  cmd->add_option("--viz-segments", a.viz_segments, "sparse: write the fields' line segments over the image");
  cmd->callback([cmd] {
    if (cmd->get_subcommands().empty()) run_stereo(a);
  });
  register_calibrate(*cmd);
}

}  // namespace sleipnir::apps
