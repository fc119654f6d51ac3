// Sparse non-pixel stereo against OpenCV's StereoBM in the same run (one thread each unless the
// name says otherwise). The pair is Middlebury Aloe resized to the paper's 1265 x 400 (its
// footnote 1); the size sweep resizes the same pair. Compare times only as ratios within a run.
//
//   build/bench/sparse_stereo_bench --benchmark_min_time=0.5

#include <benchmark/benchmark.h>

#include <map>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/perception/sparse_stereo.hpp"
#include "sleipnir/core/paths.hpp"

namespace {

namespace p = sleipnir::perception;

std::string shared_stereo(const std::string& name) {
  const char* env = std::getenv("SLEIPNIR_SHARED_DATA");
  const std::string root = env && *env ? env : sleipnir::core::source_dir().string() + "/../shared/data";
  return root + "/stereo/aloe/" + name;
}

// The Aloe pair at `size`, grey; a textured synthetic pair when the shared data is absent.
const std::pair<cv::Mat, cv::Mat>& aloe(cv::Size size) {
  static std::map<std::pair<int, int>, std::pair<cv::Mat, cv::Mat>> cache;
  auto& slot = cache[{size.width, size.height}];
  if (!slot.first.empty()) return slot;
  cv::Mat l = cv::imread(shared_stereo("left.jpg"), cv::IMREAD_GRAYSCALE);
  cv::Mat r = cv::imread(shared_stereo("right.jpg"), cv::IMREAD_GRAYSCALE);
  if (l.empty() || r.empty()) {
    l = cv::Mat(1110, 1282, CV_8UC1);
    cv::randu(l, 0, 255);
    cv::GaussianBlur(l, l, cv::Size(0, 0), 2.0);
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -40, 0, 1, 0);
    cv::warpAffine(l, r, shift, l.size());
  }
  cv::resize(l, slot.first, size, 0, 0, cv::INTER_AREA);
  cv::resize(r, slot.second, size, 0, 0, cv::INTER_AREA);
  return slot;
}

const cv::Size kPaperSize(1265, 400);

void BM_StereoBM(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Size size(int(state.range(0)), int(state.range(1)));
  const auto& [l, r] = aloe(size);
  auto bm = cv::StereoBM::create(112, 15);
  cv::Mat d;
  for (auto _ : state) {
    bm->compute(l, r, d);
    benchmark::DoNotOptimize(d.data);
  }
  state.SetLabel("OpenCV StereoBM, 112 disparities, block 15");
}
BENCHMARK(BM_StereoBM)->Args({1265, 400})->Args({640, 480})->Args({1280, 1024})->Unit(benchmark::kMillisecond);

// The paper's method through polylines: D from the argument, spacing 0.76 D (the density of the paper's
// Fig. 2: 36 x 18 fields of D = 21 on 480 x 300 px),
// fields of D >= 21 decimated 2x as the paper did.
void BM_SparsePaper(benchmark::State& state) {
  const int diameter = int(state.range(0));
  const int threads = int(state.range(1));
  const cv::Size size(int(state.range(2)), int(state.range(3)));
  p::SparseStereoOptions o = p::SparseStereoOptions::paper();
  o.features.diameter_px = diameter;
  o.features.spacing_px = std::max(3, int(std::lround(0.76 * diameter)));
  o.features.decimation = diameter >= 21 ? 2 : 1;  // the paper decimated its large filters
  o.matching.max_disparity_px = 112;
  o.threads = threads;
  const p::SparseStereo matcher(o);  // filter tables built once, outside the timing
  const auto& [l, r] = aloe(size);
  std::size_t points = 0, polylines = 0;
  for (auto _ : state) {
    const auto res = matcher.compute(l, r, p::RectifiedStereo{});
    points = res.matches.size();
    polylines = res.polylines.size();
    benchmark::DoNotOptimize(res.matches.data());
  }
  state.counters["points"] = double(points);
  state.counters["polylines"] = double(polylines);
}
BENCHMARK(BM_SparsePaper)
    ->ArgNames({"D", "threads", "w", "h"})
    ->Args({21, 1, 1265, 400})
    ->Args({11, 1, 1265, 400})
    ->Args({31, 1, 1265, 400})
    ->Args({21, 2, 1265, 400})
    ->Args({21, 1, 640, 480})
    ->Args({21, 1, 1280, 1024})
    ->Args({21, 1, 2560, 2048})
    ->Unit(benchmark::kMillisecond);

// Past the paper: the accurate preset (D 9 on a 3 px grid, refined matches) on the same pair.
void BM_SparseAccurate(benchmark::State& state) {
  p::SparseStereoOptions o = p::SparseStereoOptions::accurate();
  o.matching.max_disparity_px = 112;
  o.threads = int(state.range(0));
  const p::SparseStereo matcher(o);
  const auto& [l, r] = aloe(kPaperSize);
  std::size_t points = 0;
  for (auto _ : state) {
    const auto res = matcher.compute(l, r, p::RectifiedStereo{});
    points = res.matches.size();
    benchmark::DoNotOptimize(res.matches.data());
  }
  state.counters["points"] = double(points);
}
BENCHMARK(BM_SparseAccurate)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
