// Dense area-correlation stereo (ours, with the confidence map) against OpenCV's StereoBM (the SRI
// Small Vision System algorithm) and StereoSGBM on the shared Middlebury and KITTI pairs and a
// rendered 1280 x 1024 mirror-box frame, every matcher through perception::StereoMatcher, one
// thread unless the name says otherwise, in the same run. Counters: density and bad-pixel rates
// over the evaluated pixels (nonocc mask where there is one, else gt > 0), as in
// ../shared/data/stereo/REFERENCE.md; `px` the pixels matched per iteration, so a ratio of times
// compares equal work.
//
//   build/bench/dense_stereo_bench --benchmark_counters_tabular=true

#include <cstdlib>
#include <filesystem>
#include <map>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sleipnir/core/paths.hpp"
#include "sleipnir/eval/site_visit.hpp"
#include "sleipnir/perception/stereo_matcher.hpp"
#include "sleipnir/perception/stereo_metrics.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"

namespace {

namespace p = sleipnir::perception;

struct Pair {
  cv::Mat left, right, gt, mask;
  int num_disparities = 0;
  bool ok = false;
};

std::filesystem::path data_dir() {
  if (const char* e = std::getenv("SLEIPNIR_SHARED_DATA"); e && *e) return e;
  return sleipnir::core::source_dir().parent_path() / "shared" / "data";
}

// The shared pairs (stereo/REFERENCE.md's ranges), and "mirror1280": the rectified pair of a
// rendered 1280 x 1024 mirror-box frame of the site-visit world (64 disparities, no ground truth).
const Pair& load(const std::string& name) {
  static std::map<std::string, Pair> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  Pair p;
  if (name == "mirror1280") {
    const sleipnir::eval::SiteVisitOptions o;
    const sleipnir::sim::StereoRenderer renderer(o.camera);
    const sleipnir::sim::World world(o.world, {sleipnir::sim::trash_can(9.0, 0.5)});
    const auto frame = renderer.render(world, world.settle(0.0, 0.0, 0.0), 0.0);
    p.left = frame.left;
    p.right = frame.right;
    p.num_disparities = 64;
    p.ok = true;
    return cache[name] = p;
  }
  const auto dir = data_dir() / "stereo" / name;
  const std::string ext = name == "aloe" ? ".jpg" : ".png";
  p.left = cv::imread((dir / ("left" + ext)).string(), cv::IMREAD_GRAYSCALE);
  p.right = cv::imread((dir / ("right" + ext)).string(), cv::IMREAD_GRAYSCALE);
  const std::map<std::string, std::pair<double, int>> info = {{"tsukuba", {16.0, 16}},
                                                              {"venus", {8.0, 32}},
                                                              {"teddy", {4.0, 64}},
                                                              {"aloe", {1.0, 256}},
                                                              {"kitti2015_000000", {256.0, 128}}};
  if (!p.left.empty() && !p.right.empty() && info.count(name)) {
    p.gt = p::load_ground_truth((dir / "disp_gt.png").string(), info.at(name).first);
    p.num_disparities = info.at(name).second;
    if (std::filesystem::exists(dir / "nonocc.png")) p.mask = p::load_mask((dir / "nonocc.png").string(), p.left.size());
    p.ok = true;
  }
  return cache[name] = p;
}

void run(benchmark::State& state, const std::string& name, p::StereoMethod method, p::CorrelationCost cost, int threads) {
  cv::setNumThreads(threads);
  const Pair& pair = load(name);
  if (!pair.ok) {
    state.SkipWithError(("shared data missing: " + (data_dir() / "stereo" / name).string()).c_str());
    return;
  }
  p::StereoOptions o;
  o.dense.cost = cost;
  o.dense.num_disparities = pair.num_disparities;
  o.opencv.num_disparities = pair.num_disparities;
  const auto matcher = p::StereoMatcher::create(method, o);
  p::StereoOutput out;
  p::RectifiedStereo g;
  g.width_px = pair.left.cols;
  g.height_px = pair.left.rows;
  for (auto _ : state) {
    matcher->compute(pair.left, pair.right, g, out);
    benchmark::DoNotOptimize(out.disparity.disparity.data);
  }
  state.counters["px"] = double(pair.left.total());
  state.counters["matched"] = out.matched;
  if (!pair.gt.empty()) {
    const auto s = p::evaluate_dense(out.disparity.disparity, pair.gt, pair.mask);
    state.counters["density"] = s.density;
    state.counters["bad1"] = s.bad1;
    state.counters["bad2"] = s.bad2;
    state.counters["bad3"] = s.bad3;
  }
}

void register_all() {
  using M = p::StereoMethod;
  using C = p::CorrelationCost;
  for (const std::string name : {"tsukuba", "venus", "teddy", "aloe", "kitti2015_000000", "mirror1280"}) {
    const auto add = [&](const std::string& label, M m, C c, int threads) {
      benchmark::RegisterBenchmark(("DenseStereo/" + label + "/" + name).c_str(), run, name, m, c, threads)
          ->Unit(benchmark::kMillisecond);
    };
    add("ours_zncc", M::kDense, C::kZncc, 1);
    add("ours_sad", M::kDense, C::kSad, 1);
    add("opencv_bm", M::kBm, C::kZncc, 1);
    add("opencv_sgbm", M::kSgbm, C::kZncc, 1);
    if (name == "mirror1280" || name == "kitti2015_000000") {
      add("ours_zncc_2threads", M::kDense, C::kZncc, 2);
      add("opencv_bm_2threads", M::kBm, C::kZncc, 2);
    }
  }
}

const int registered = (register_all(), 0);

}  // namespace
