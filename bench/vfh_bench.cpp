// The contour-map hot loop and VFH (Marti, sections 4 and 5): classification of a range image
// against the cutting-surface tables plus the column polar histogram and the VFH+ decision, for a
// 640 x 480 and a 1265 x 400 range image, one thread (goal: at most 0.5 ms; the paper: under 10 ms).
// Also the pieces around it: table building (offline), the quantised range image, the grid
// update, a heading-selector step and an OMPL plan.
//
//   build/bench/vfh_bench

#include <cmath>

#include <benchmark/benchmark.h>

#include "sleipnir/navigation/heading_selector.hpp"
#include "sleipnir/navigation/image_histogram.hpp"
#include "sleipnir/navigation/ompl_planner.hpp"
#include "sleipnir/navigation/vfh.hpp"
#include "sleipnir/perception/contour_map.hpp"
#include "sleipnir/perception/contour_scene.hpp"
#include "sleipnir/perception/ground_plane.hpp"

namespace {

using namespace sleipnir;

perception::RectifiedStereo rig(int w, int h) {
  perception::RectifiedStereo g;
  g.width_px = w;
  g.height_px = h;
  g.fx_px = g.fy_px = (w / 2.0) / std::tan(35.0 * M_PI / 180.0);  // 70 degrees across
  g.cx_px = w / 2.0 - 0.5;
  g.cy_px = h / 2.0 - 0.5;
  g.baseline_m = 0.3;
  return g;
}

// Two cans, a low wall to the right and open ground: a realistic share of obstacle cells.
perception::ContourScene scene() {
  perception::ContourScene s;
  s.cans.push_back({7.0, 1.2, 0.3, 1.0});
  s.cans.push_back({11.0, -1.5, 0.3, 1.0});
  s.boxes.push_back({15.0, 15.5, -20.0, -4.0, 0.0, 1.2});
  return s;
}

struct Frame {
  perception::RectifiedStereo g;
  perception::CameraMount mount;
  perception::CuttingSurfaceTables tables;
  perception::DisparityImage img;
  explicit Frame(int w, int h) : g(rig(w, h)), tables(g, mount, {}), img(render_scene_disparity(scene(), g, mount)) {}
};

void BM_ContourAndVfh(benchmark::State& state) {
  const Frame f(int(state.range(0)), int(state.range(1)));
  perception::ContourMap map;
  std::vector<navigation::PolarObstacle> obstacles;
  const navigation::ImageVfhOptions io;
  navigation::PolarHistogram h(io.sectors);
  navigation::mark_field_of_view(f.tables, h);
  navigation::VfhPlus vfh(io.apply({}));
  navigation::VfhResult r;
  for (auto _ : state) {
    perception::classify_contours(f.img, f.tables, map);
    navigation::image_polar_obstacles(map, f.tables, obstacles);
    r = vfh.step(obstacles, h, 0.0, 0.0, 3.0);
    benchmark::DoNotOptimize(r.direction_rad);
  }
  state.counters["obstacle_cells"] = map.obstacle_cells;
  state.counters["heading_deg"] = r.found ? r.direction_rad * 180.0 / M_PI : NAN;
}
BENCHMARK(BM_ContourAndVfh)->Args({640, 480})->Args({1265, 400})->Unit(benchmark::kMicrosecond);

void BM_ContourClassify(benchmark::State& state) {
  const Frame f(int(state.range(0)), int(state.range(1)));
  perception::ContourMap map;
  for (auto _ : state) {
    perception::classify_contours(f.img, f.tables, map);
    benchmark::DoNotOptimize(map.obstacle_cells);
  }
}
BENCHMARK(BM_ContourClassify)->Args({640, 480})->Args({1265, 400})->Unit(benchmark::kMicrosecond);

void BM_QuantiseRange(benchmark::State& state) {
  const Frame f(int(state.range(0)), int(state.range(1)));
  cv::Mat bands;
  for (auto _ : state) {
    perception::quantise_range(f.img, f.tables, bands);
    benchmark::DoNotOptimize(bands.data);
  }
}
BENCHMARK(BM_QuantiseRange)->Args({640, 480})->Args({1265, 400})->Unit(benchmark::kMicrosecond);

void BM_BuildTables(benchmark::State& state) {
  const auto g = rig(int(state.range(0)), int(state.range(1)));
  for (auto _ : state) {
    perception::CuttingSurfaceTables t(g, perception::CameraMount{}, {});
    benchmark::DoNotOptimize(t.width());
  }
}
BENCHMARK(BM_BuildTables)->Args({640, 480})->Unit(benchmark::kMillisecond);

// Following rolling ground, per frame: the fit of the ground ahead (perception/ground_plane.hpp) on
// the scene's frame, and the two surfaces cut again along a new plane (set_ground alternates two,
// so that every iteration recuts). Counters: the fit's candidates and whether it was accepted.
void BM_FitLocalGround(benchmark::State& state) {
  const Frame f(int(state.range(0)), int(state.range(1)));
  perception::LocalGroundFit fit;
  for (auto _ : state) {
    fit = perception::fit_local_ground(f.img, f.tables, {});
    benchmark::DoNotOptimize(fit.ground.slope_x);
  }
  state.counters["points"] = fit.points;
  state.counters["accepted"] = fit.accepted;
  if (!fit.accepted) state.SkipWithError("the scene's ground was not fitted");
}
BENCHMARK(BM_FitLocalGround)->Args({640, 480})->Args({1280, 512})->Unit(benchmark::kMicrosecond);

void BM_CutAlongGround(benchmark::State& state) {
  Frame f(int(state.range(0)), int(state.range(1)));
  const perception::LocalGround a{0.05, 0.02, 0.0}, b{-0.05, -0.02, 0.01};
  std::int64_t cuts = 0;
  for (auto _ : state) {
    f.tables.set_ground(cuts % 2 ? a : b);
    benchmark::DoNotOptimize(f.tables.obstacle_surface().threshold_px.data);
    ++cuts;
  }
  state.counters["px"] = double(f.g.width_px) * f.g.height_px;
}
BENCHMARK(BM_CutAlongGround)->Args({640, 480})->Args({1280, 512})->Unit(benchmark::kMicrosecond);

void BM_SelectorObserveAndStep(benchmark::State& state) {
  const Frame f(640, 480);
  perception::ContourMap map;
  perception::classify_contours(f.img, f.tables, map);
  navigation::HeadingSelector sel;
  navigation::Pose2D pose;
  navigation::CorridorView corridor;
  corridor.inside = [](const Eigen::Vector2d& q) { return std::abs(q.y()) < 6.0; };
  corridor.target_enu_m = {12.0, 0.0};
  navigation::SteeringDecision d;
  for (auto _ : state) {
    sel.observe(f.img, map, f.tables, pose);
    d = sel.step(pose, corridor, 5.0);
    benchmark::DoNotOptimize(d.heading_rad);
  }
  state.counters["mode_vfh"] = d.mode == navigation::SteeringMode::kVfh;
}
BENCHMARK(BM_SelectorObserveAndStep)->Unit(benchmark::kMicrosecond);

void BM_OmplWallGap(benchmark::State& state) {
  // A wall at 5 m with a gap far to the left; the budget is the option's 100 ms (RRT* uses all of it).
  std::vector<Eigen::Vector2d> wall;
  for (double y = -15.0; y <= 15.0; y += 0.2)
    if (y < 8.0 || y > 11.5) wall.push_back({5.0, y});
  navigation::OmplPlannerOptions o;
  o.planner = navigation::PlannerKind::kRrtStar;
  navigation::Pose2D start;
  int solved = 0, runs = 0;
  double length = 0.0;
  for (auto _ : state) {
    const auto plan = navigation::plan_local_path(start, {12.0, 0.0}, wall, {}, o);
    solved += plan.status == navigation::PlanStatus::kSolved;
    length += plan.length_m;
    ++runs;
  }
  state.counters["solved_share"] = double(solved) / runs;
  state.counters["mean_length_m"] = solved ? length / solved : 0.0;
}
BENCHMARK(BM_OmplWallGap)->Arg(0)->Unit(benchmark::kMillisecond)->Iterations(20);

}  // namespace
