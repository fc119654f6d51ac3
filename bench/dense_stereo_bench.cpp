// Dense area-correlation stereo (ours, with the confidence map) against OpenCV's StereoBM (the SRI
// Small Vision System algorithm) and StereoSGBM on the shared Middlebury and KITTI pairs, one
// thread, in the same run. Counters: density and bad-pixel rates over the evaluated pixels (nonocc
// mask where there is one, else gt > 0), as in ../shared/data/stereo/REFERENCE.md.
//
//   build/bench/dense_stereo_bench --benchmark_counters_tabular=true

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sleipnir/perception/dense_stereo.hpp"
#include "sleipnir/core/paths.hpp"

namespace {

using sleipnir::perception::DenseStereoMatcher;
using sleipnir::perception::DenseStereoOptions;
using sleipnir::perception::DisparityImage;

struct Pair {
  cv::Mat left, right, gt, mask;
  int num_disparities = 0;
  bool ok = false;
};

std::filesystem::path data_dir() {
  if (const char* e = std::getenv("SLEIPNIR_SHARED_DATA"); e && *e) return e;
  return sleipnir::core::source_dir().parent_path() / "shared" / "data";
}

const Pair& load(const std::string& name) {
  static std::map<std::string, Pair> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  Pair p;
  const auto dir = data_dir() / "stereo" / name;
  p.left = cv::imread((dir / "left.png").string(), cv::IMREAD_GRAYSCALE);
  p.right = cv::imread((dir / "right.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat raw = cv::imread((dir / "disp_gt.png").string(), cv::IMREAD_UNCHANGED);
  const std::map<std::string, std::pair<double, int>> info = {
      {"tsukuba", {16.0, 16}}, {"venus", {8.0, 32}}, {"teddy", {4.0, 64}}, {"kitti2015_000000", {256.0, 128}}};
  if (!p.left.empty() && !p.right.empty() && !raw.empty() && info.count(name)) {
    raw.convertTo(p.gt, CV_32F, 1.0 / info.at(name).first);
    p.num_disparities = info.at(name).second;
    if (std::filesystem::exists(dir / "nonocc.png")) p.mask = cv::imread((dir / "nonocc.png").string(), cv::IMREAD_GRAYSCALE);
    if (p.mask.empty()) p.mask = raw > 0;
    p.ok = true;
  }
  return cache[name] = p;
}

void report(benchmark::State& state, const cv::Mat& disparity, const Pair& p) {
  const auto s = sleipnir::perception::score_disparity(disparity, p.gt, p.mask);
  state.counters["density"] = s.density;
  state.counters["bad1"] = s.bad_1px;
  state.counters["bad2"] = s.bad_2px;
  state.counters["bad3"] = s.bad_3px;
}

sleipnir::perception::RectifiedStereo geometry_of(const Pair& p) {
  sleipnir::perception::RectifiedStereo g;
  g.width_px = p.left.cols;
  g.height_px = p.left.rows;
  g.fx_px = g.fy_px = 700.0;
  g.cx_px = g.width_px / 2.0;
  g.cy_px = g.height_px / 2.0;
  g.baseline_m = 0.5;
  return g;
}

void BM_Ours(benchmark::State& state, const std::string& name, const std::string& cost) {
  cv::setNumThreads(1);
  const Pair& p = load(name);
  if (!p.ok) {
    state.SkipWithError(("shared data missing: " + (data_dir() / "stereo" / name).string()).c_str());
    return;
  }
  DenseStereoOptions o;
  o.cost = cost;
  o.num_disparities = p.num_disparities;
  DenseStereoMatcher m(o);
  DisparityImage out;
  for (auto _ : state) {
    m.compute(p.left, p.right, geometry_of(p), out);
    benchmark::DoNotOptimize(out.disparity.data);
  }
  report(state, out.disparity, p);
}

cv::Mat opencv_float(const cv::Mat& fixed16) {
  cv::Mat d;
  fixed16.convertTo(d, CV_32F, 1.0 / 16.0);
  d.setTo(std::numeric_limits<float>::quiet_NaN(), fixed16 < 0);
  return d;
}

void BM_OpenCvBm(benchmark::State& state, const std::string& name) {
  cv::setNumThreads(1);
  const Pair& p = load(name);
  if (!p.ok) {
    state.SkipWithError("shared data missing");
    return;
  }
  auto bm = cv::StereoBM::create(p.num_disparities, 15);
  cv::Mat d16;
  for (auto _ : state) {
    bm->compute(p.left, p.right, d16);
    benchmark::DoNotOptimize(d16.data);
  }
  report(state, opencv_float(d16), p);
}

void BM_OpenCvSgbm(benchmark::State& state, const std::string& name) {
  cv::setNumThreads(1);
  const Pair& p = load(name);
  if (!p.ok) {
    state.SkipWithError("shared data missing");
    return;
  }
  auto sgbm = cv::StereoSGBM::create(0, p.num_disparities, 5, 200, 800, 0, 0, 10, 0, 0, cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat d16;
  for (auto _ : state) {
    sgbm->compute(p.left, p.right, d16);
    benchmark::DoNotOptimize(d16.data);
  }
  report(state, opencv_float(d16), p);
}

void register_all() {
  for (const std::string name : {"tsukuba", "venus", "teddy", "kitti2015_000000"}) {
    benchmark::RegisterBenchmark(("DenseStereo/ours_zncc/" + name).c_str(), BM_Ours, name, std::string("zncc"))
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("DenseStereo/ours_sad/" + name).c_str(), BM_Ours, name, std::string("sad"))
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("DenseStereo/opencv_bm/" + name).c_str(), BM_OpenCvBm, name)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("DenseStereo/opencv_sgbm/" + name).c_str(), BM_OpenCvSgbm, name)
        ->Unit(benchmark::kMillisecond);
  }
}

const int registered = (register_all(), 0);

}  // namespace
