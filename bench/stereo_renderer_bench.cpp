// Stereo renderer speed: the paper's 1280 x 1024 mirror-box frame (goal: at most 50 ms on one
// core) and lower resolutions for quick trials, on the site-visit-like scene (two cans, a rock, a
// box, a post, sun shadows), and with a band of tall grass and a bush added (traced blade by blade). OpenCV's StereoBM on the same frame's rectified pair is the peer in
// the same run, to make the figures comparable across machines.

#include <numbers>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>

#include "sleipnir/sim/stereo_renderer.hpp"

namespace {

using namespace sleipnir;

sim::World scene(double undulation_m, bool vegetation = false) {
  sim::WorldOptions w;
  w.terrain.undulation_m = undulation_m;
  std::vector<sim::Obstacle> obstacles{sim::trash_can(7.5, 0.9), sim::trash_can(16.5, -1.6), sim::rock(5.5, -2.2),
                                       sim::box(11.0, 3.2, 0.8, 0.6, 0.6, 0.4), sim::post(22.0, 2.5)};
  if (vegetation) {  // a band of grass across the view between the cans (3 m deep, 0.5 m tall) and a bush beyond
    obstacles.push_back(sim::grass(12.5, 0.0, 10.0, 3.0, 0.5, std::numbers::pi / 2));
    obstacles.push_back(sim::bush(19.0, 1.5, 0.5, 0.9));
  }
  return sim::World(w, obstacles);
}

sim::StereoCameraOptions camera(const std::string& layout, int width, int height, int threads) {
  sim::StereoCameraOptions o;
  o.layout = layout;
  o.width_px = width;
  o.height_px = height;
  o.focal_px = 1100.0 * width / 1280.0;
  o.threads = threads;
  return o;
}

void render(benchmark::State& state, const std::string& layout, double undulation_m, bool optics = false,
            bool vegetation = false) {
  const sim::World world = scene(undulation_m, vegetation);
  const int w = int(state.range(0)), h = int(state.range(1)), threads = int(state.range(2));
  sim::StereoCameraOptions cam = camera(layout, w, h, threads);
  if (optics) {  // an 8 mm lens's barrel and a few tenths of a degree of mirror error: the margin and the warp
    cam.optics.k1 = -0.12;
    cam.optics.k2 = 0.03;
    cam.optics.upper_rx_deg = 0.3;
    cam.optics.lower_ry_deg = 0.2;
    cam.optics.lower_rz_deg = -0.1;
  }
  const sim::StereoRenderer r(cam);
  std::uint64_t frame = 0;
  double pixels = 0.0;
  for (auto _ : state) {
    auto f = r.render(world, {}, 0.0, frame++);
    benchmark::DoNotOptimize(f.frame.data);
    // The work happened: both views rendered, and the scene's obstacles are in the labels.
    pixels += double(f.left.total() + f.right.total());
    if (f.boxes.empty()) {
      state.SkipWithError("no obstacle in the rendered view");
      break;
    }
    if (vegetation && f.boxes.size() < world.obstacles().size()) {  // the grass and the bush were traced too
      state.SkipWithError("the grass or the bush is not in the rendered view");
      break;
    }
  }
  state.counters["px_per_frame"] = benchmark::Counter(pixels, benchmark::Counter::kAvgIterations);
  state.counters["Mpx_per_s"] = benchmark::Counter(double(w) * h * (layout == "pair" ? 2 : 1),
                                                   benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
}

void BM_MirrorBoxFrame(benchmark::State& state) { render(state, "mirror_box", 0.0); }
void BM_MirrorBoxFrameRollingHills(benchmark::State& state) { render(state, "mirror_box", 0.3); }
void BM_PairFrame(benchmark::State& state) { render(state, "pair", 0.0); }
void BM_MirrorBoxFrameWithOptics(benchmark::State& state) { render(state, "mirror_box", 0.0, true); }
void BM_MirrorBoxFrameVegetation(benchmark::State& state) { render(state, "mirror_box", 0.0, false, true); }

// Peer: OpenCV block matching (one thread) on the rectified pair of the same mirror-box frame.
void BM_OpenCvStereoBmOnTheFrame(benchmark::State& state) {
  const sim::World world = scene(0.0);
  const sim::StereoRenderer r(camera("mirror_box", int(state.range(0)), int(state.range(1)), 1));
  const auto f = r.render(world, {});
  cv::setNumThreads(1);
  auto bm = cv::StereoBM::create(112, 15);
  cv::Mat disparity;
  for (auto _ : state) {
    bm->compute(f.left, f.right, disparity);
    benchmark::DoNotOptimize(disparity.data);
  }
}

void BM_WorldBuild(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(scene(0.0, state.range(0) != 0).obstacles().data());
}

}  // namespace

BENCHMARK(BM_MirrorBoxFrame)->Args({1280, 1024, 1})->Args({640, 512, 1})->Args({320, 256, 1})->Args({1280, 1024, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MirrorBoxFrameWithOptics)->Args({1280, 1024, 1})->Args({640, 512, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MirrorBoxFrameRollingHills)->Args({1280, 1024, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MirrorBoxFrameVegetation)->Args({1280, 1024, 1})->Args({640, 512, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PairFrame)->Args({640, 480, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OpenCvStereoBmOnTheFrame)->Args({1280, 1024})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WorldBuild)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);  // 1: with the grass and the bush (their shadow maps)
