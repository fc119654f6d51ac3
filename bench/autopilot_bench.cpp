// Per-frame latency of the stack on the vehicle, camera frame to CAN command: a rendered stereo pair
// into control::Autopilot (stereo, contour map, obstacle grid) and the control cycle that follows it
// (VFH+ over the grid and the corridor, route follower, the CAN frames out). The goal of issue 13 is
// at most 15 ms on one core for the paper's 1280 x 1024 mirror-box frame. The front end rejects a
// frame identical to the one before as frozen, so the iterations alternate between two frames
// rendered half a metre apart; the counter `matched` (pairs the front end matched per iteration)
// is 1 when every frame was matched. The pieces are timed alone as well, and OpenCV's StereoBM on
// the same pair is the peer in the same run.
//
//   build/bench/autopilot_bench --benchmark_min_time=2

#include <cstdint>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/perception/stereo_matcher.hpp"
#include "sleipnir/sim/gps_emulator.hpp"
#include "sleipnir/eval/site_visit.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"
#include "sleipnir/vehicle/vehicle_config.hpp"

namespace {

using namespace sleipnir;

// The site-visit course, the stack on a memory bus and a memory serial line, driven straight along
// the first leg for a few seconds of GPS so that it has a pose and a heading; then one frame.
struct Stack {
  navigation::Corridor corridor;
  navigation::SpeedProfile profile;
  drivers::AtvProtocol protocol = drivers::AtvProtocol::load();
  core::SimClock clock;
  drivers::MemoryCanNetwork bus{clock};
  std::unique_ptr<drivers::CanBus> computer = bus.attach("computer");
  drivers::MemoryStream gps_line{"bench-gps"};
  eval::SiteVisitOptions options;
  std::unique_ptr<sim::StereoRenderer> renderer;
  std::unique_ptr<control::Autopilot> autopilot;
  sim::StereoFrame frame, next;  // two poses half a metre apart: consecutive frames differ

  // perception: "dense" or "sparse" with the trials' options, or "vehicle": config/vehicle.yaml's
  // autopilot, what `sleipnir drive` runs on the full sensor (dense, 128 disparities, 17 px window,
  // half scale but for the fovea: perception.dense_detail), or "vehicle-full": that without the
  // detail (the full sensor's resolution everywhere).
  explicit Stack(double camera_scale, const std::string& perception = "dense")
      : corridor(navigation::load_rddf(core::resolve_project_file("routes/site_visit.rddf").string())),
        profile(corridor, {}) {
    if (perception == "vehicle" || perception == "vehicle-full") {
      options.autopilot =
          vehicle::vehicle_config(vehicle::load_config_file(core::resolve_project_file("config/vehicle.yaml").string()))
              .autopilot();
      if (perception == "vehicle-full") options.autopilot.stereo.dense_detail.enabled = false;
    } else {
      options.autopilot.perception = control::parse_perception(perception, "bench");
    }
    auto cam = options.camera;
    cam.width_px = int(cam.width_px * camera_scale) / 2 * 2;
    cam.height_px = int(cam.height_px * camera_scale) / 2 * 2;
    cam.focal_px *= camera_scale;
    renderer = std::make_unique<sim::StereoRenderer>(cam);
    const control::CameraRig rig{renderer->geometry(), options.camera.mount, renderer->mirror_box()};
    autopilot = std::make_unique<control::Autopilot>(corridor, profile, protocol, *computer, gps_line, clock, rig,
                                                     options.autopilot);
    sim::GpsEmulator receiver(corridor.to_geodetic(Eigen::Vector2d::Zero()), options.gps);
    const double yaw = corridor.heading_at_station_rad(0.0), v = 3.0;
    for (int i = 0; i < 80; ++i) {  // 4 s at the 20 Hz control rate
      const double t = clock.now_s(), s = v * t;
      const sim::GpsTruth truth{s * std::cos(yaw), s * std::sin(yaw), 1.6, v * std::cos(yaw), v * std::sin(yaw), 0.0};
      const auto bytes = receiver.step(t, truth);
      if (!bytes.empty()) gps_line.push(bytes);
      receiver.receive_from_host(gps_line.take_written());
      autopilot->step();
      clock.advance(0.05);
    }
    const sim::World world(options.world, {sim::trash_can(12.0 * std::cos(yaw), 12.0 * std::sin(yaw))});
    const double s = v * clock.now_s();
    frame = renderer->render(world, world.settle(s * std::cos(yaw), s * std::sin(yaw), yaw), clock.now_s());
    const double s2 = s + 0.5;
    next = renderer->render(world, world.settle(s2 * std::cos(yaw), s2 * std::sin(yaw), yaw), clock.now_s());
  }
};

// The second argument: 0 the trials' dense options, 2 the vehicle's, 3 the vehicle's without the
// dense detail (1, FrameToCanCommand's sparse, is handled there).
const char* dense_options(std::int64_t arg) { return arg == 2 ? "vehicle" : arg == 3 ? "vehicle-full" : "dense"; }

void frame_to_command(benchmark::State& state) {
  cv::setNumThreads(1);
  const char* perception = state.range(1) == 1 ? "sparse" : dense_options(state.range(1));
  Stack st(double(state.range(0)) / 100.0, perception);
  state.SetLabel(perception);
  if (!st.autopilot->status().heading_known) state.SkipWithError("the stack has no heading after the warm-up");
  const std::uint64_t before = st.autopilot->frames_matched();
  std::int64_t k = 0;
  for (auto _ : state) {
    const sim::StereoFrame& f = k++ % 2 == 0 ? st.frame : st.next;
    st.autopilot->on_stereo_pair(f.left, f.right, st.clock.now_s());
    const auto cmd = st.autopilot->step();
    benchmark::DoNotOptimize(cmd.steering_angle_rad);
  }
  state.counters["px"] = double(st.frame.left.total());
  const double matched = double(st.autopilot->frames_matched() - before);
  state.counters["matched"] = k > 0 ? matched / double(k) : 0.0;
  if (matched < double(k)) state.SkipWithError("a frame was not matched (frozen or black): the time is not a frame's");
}

void matcher_only(benchmark::State& state) {
  cv::setNumThreads(1);
  Stack st(double(state.range(0)) / 100.0, dense_options(state.range(1)));
  const auto m = perception::StereoMatcher::create(perception::StereoMethod::kDense, st.options.autopilot.stereo);
  // The fovea of the vehicle standing (the front end's at the bench's wheel speed, 0).
  const auto context = perception::stereo_context(*m, st.renderer->geometry(), st.renderer->mirror_box(),
                                                  st.options.camera.mount, 0.0);
  perception::StereoOutput d;
  for (auto _ : state) {
    m->compute(st.frame.left, st.frame.right, st.renderer->geometry(), d, context);
    benchmark::DoNotOptimize(d.disparity.disparity.data);
  }
  state.counters["matched_px"] = d.matched;
}

void control_cycle_only(benchmark::State& state) {
  Stack st(double(state.range(0)) / 100.0);
  st.autopilot->on_stereo_pair(st.frame.left, st.frame.right, st.clock.now_s());
  for (auto _ : state) {
    const auto cmd = st.autopilot->step();
    benchmark::DoNotOptimize(cmd.steering_angle_rad);
  }
}

void opencv_stereo_bm(benchmark::State& state) {
  cv::setNumThreads(1);
  Stack st(double(state.range(0)) / 100.0, dense_options(state.range(1)));
  // StereoBM with stereo/REFERENCE.md's settings (block 15) over the dense matcher's range.
  perception::StereoOptions o;
  o.opencv.num_disparities = st.options.autopilot.stereo.dense.num_disparities;
  const auto bm = perception::StereoMatcher::create(perception::StereoMethod::kBm, o);
  perception::StereoOutput d;
  for (auto _ : state) {
    bm->compute(st.frame.left, st.frame.right, st.renderer->geometry(), d);
    benchmark::DoNotOptimize(d.disparity.disparity.data);
  }
  state.counters["matched_px"] = d.matched;
}

}  // namespace

// Argument: camera scale in percent (100: the paper's 1280 x 1024 frame; 50: the trials' default).
// Second argument of FrameToCanCommand: 0 dense stereo, 1 the paper's sparse (non-pixel) stereo,
// both as the trials run them; 2 config/vehicle.yaml's stack (dense with the full sensor's options,
// at half scale but for the fovea); 3 that stack matching the whole frame at the full sensor.
BENCHMARK(frame_to_command)->Name("FrameToCanCommand")->Args({100, 0})->Args({50, 0})->Args({100, 1})->Args({50, 1})
    ->Args({100, 2})->Args({100, 3})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(matcher_only)->Name("DenseStereoAlone")->Args({100, 0})->Args({50, 0})->Args({100, 2})->Args({100, 3})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(control_cycle_only)->Name("ControlCycleAlone")->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(opencv_stereo_bm)->Name("OpenCvStereoBmPeer")->Args({100, 0})->Args({50, 0})->Args({100, 2})
    ->Unit(benchmark::kMillisecond);
