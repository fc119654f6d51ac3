#include "sleipnir/navigation/obstacle_grid.hpp"

#include <cmath>
#include <cstdint>
#include <algorithm>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "sleipnir/perception/contour_scene.hpp"

namespace sleipnir::navigation {
namespace {

TEST(ObstacleGrid, CertaintyDecaysExponentially) {
  ObstacleGridOptions o;
  o.decay_time_s = 4.0;
  ObstacleGrid g(o);
  g.decay_to(10.0);
  g.mark({3.1, -2.2});
  EXPECT_DOUBLE_EQ(g.certainty({3.1, -2.2}), 1.0);
  EXPECT_DOUBLE_EQ(g.certainty({3.6, -2.2}), 0.0);
  g.decay_to(14.0);
  EXPECT_NEAR(g.certainty({3.1, -2.2}), std::exp(-1.0), 1e-6);
  g.decay_to(13.0);  // time never runs backwards
  EXPECT_NEAR(g.certainty({3.1, -2.2}), std::exp(-1.0), 1e-6);
}

TEST(ObstacleGrid, RingBufferForgetsCellsLeftBehind) {
  ObstacleGridOptions o;
  o.size_m = 10.0;  // 40 cells of 0.25 m
  ObstacleGrid g(o);
  g.mark({1.0, 1.0});
  // 10 m east maps onto the same storage cell: a new position resets it.
  EXPECT_DOUBLE_EQ(g.certainty({11.0, 1.0}), 0.0);
  g.mark({11.0, 1.0}, 0.5);
  EXPECT_DOUBLE_EQ(g.certainty({11.0, 1.0}), 0.5);
  EXPECT_DOUBLE_EQ(g.certainty({1.0, 1.0}), 0.0);
  // Negative coordinates work too.
  g.mark({-3.3, -7.9});
  EXPECT_DOUBLE_EQ(g.certainty({-3.3, -7.9}), 1.0);
}

TEST(ObstacleGrid, PolarObstaclesUseUlrichMagnitude) {
  ObstacleGrid g;
  g.mark({4.125, 0.125});  // a cell centre 4 m east of the vehicle
  const auto obs = g.polar_obstacles({0.125, 0.125}, 10.0);
  ASSERT_EQ(obs.size(), 1u);
  EXPECT_NEAR(obs[0].direction_rad, 0.0, 1e-9);
  EXPECT_NEAR(obs[0].distance_m, 4.0, 1e-9);
  EXPECT_NEAR(obs[0].magnitude, cell_magnitude(1.0, 4.0, 10.0), 1e-9);
  EXPECT_DOUBLE_EQ(cell_magnitude(1.0, 10.0, 10.0), 1.0);  // a - b d_max = 1
  EXPECT_DOUBLE_EQ(cell_magnitude(0.5, 0.0, 10.0), 0.25 * 11.0);
  EXPECT_TRUE(g.polar_obstacles({0.125, 0.125}, 3.0).empty());
}

// The small rig facing north from (100, 50), with a can 8 m ahead or nothing.
struct NorthRig {
  perception::RectifiedStereo rig;
  perception::CameraMount mount;
  Pose2D pose;
  NorthRig() {
    rig.width_px = 160;
    rig.height_px = 120;
    rig.fx_px = rig.fy_px = 115.0;
    rig.cx_px = 79.5;
    rig.cy_px = 59.5;
    rig.baseline_m = 0.3;
    pose.east_m = 100.0;
    pose.north_m = 50.0;
    pose.yaw_rad = M_PI / 2;
  }
  void enter(ObstacleGrid& g, const perception::ContourScene& scene) const {
    const perception::CuttingSurfaceTables tables(rig, mount, {});
    const auto img = perception::render_scene_disparity(scene, rig, mount);
    perception::ContourMap map;
    perception::classify_contours(img, tables, map);
    g.add_contour_map(img, map, tables, pose);
  }
};

TEST(ObstacleGrid, CameraFramesEnterObstaclesAtTheirGroundPositionAndGroundClearsThem) {
  const NorthRig r;
  perception::ContourScene scene;
  scene.cans.push_back({8.0, 0.0, 0.3, 1.0});  // body frame: 8 m north of the vehicle
  ObstacleGridOptions o;
  o.ground_stride_px = 1;
  ObstacleGrid g(o);
  r.enter(g, scene);
  r.enter(g, scene);
  const auto cells = g.occupied_cells({100.0, 50.0}, 20.0);
  ASSERT_FALSE(cells.empty());
  for (const auto& c : cells) {
    EXPECT_NEAR(c.x(), 100.0, 0.5);
    EXPECT_GT(c.y(), 57.4);  // the can's near surface is at 7.7 m
    EXPECT_LT(c.y(), 58.5);
  }
  // The can is gone: the ground seen where it stood clears the cells that ground pixels fall in (at
  // 8 m a pixel row spans about 0.37 m of ground, so a few 0.25 m cells are never sampled).
  for (int i = 0; i < 4; ++i) r.enter(g, perception::ContourScene{});
  EXPECT_LT(g.occupied_cells({100.0, 50.0}, 20.0).size(), cells.size() / 3) << cells.size();
}

struct FreeSpaceCase {
  const char* name;
  Eigen::Vector3d camera, ground;
  double obstacle_height_m, cell_m;
  std::vector<Eigen::Vector2d> crossed;
};

TEST(ObstacleGrid, FreeSpaceIsWhereTheSightLineRanBelowTheObstacleHeightBeforeTheGroundCell) {
  const std::vector<FreeSpaceCase> cases = {
      // Below 0.25 m from 5/6 of the way: 4.33 .. 5 m; the cell holding the ground point is left out.
      {"ahead", {1.0, 0.125, 1.5}, {5.0, 0.125, 0.0}, 0.25, 0.25, {{4.375, 0.125}, {4.625, 0.125}, {4.875, 0.125}}},
      {"ground cell is never crossed", {0.0, 0.5, 1.5}, {6.0, 0.5, 0.0}, 0.25, 1.0, {{5.5, 0.5}}},
      // Below the obstacle height from x = 4.92 on: the cell [4, 5) is crossed only in its last 0.08 m.
      {"starts past a cell's core", {0.0, 0.5, 1.5}, {5.9, 0.5, 0.0}, 0.25, 1.0, {}},
      {"starts inside a cell's core", {0.0, 0.5, 1.5}, {5.3, 0.5, 0.0}, 0.25, 1.0, {{4.5, 0.5}}},
      {"diagonal", {0.0, 0.0, 1.5}, {6.0, 6.0, 0.0}, 0.25, 1.0, {{5.5, 5.5}}},
      {"camera below the obstacle height: the whole line", {0.0, 0.5, 0.2}, {2.5, 0.5, 0.0}, 0.25, 1.0,
       {{0.5, 0.5}, {1.5, 0.5}}},
      // The core is a quarter cell around the centre: 0.2 m off it passes, 0.3 m off clips the cell.
      {"through the core", {0.0, 0.7, 1.5}, {6.0, 0.7, 0.0}, 0.25, 1.0, {{5.5, 0.5}}},
      {"a line along a cell's edge crosses no core", {0.0, 0.0, 1.5}, {6.0, 0.0, 0.0}, 0.25, 1.0, {}},
      {"clipping a cell is not crossing it", {0.0, 0.8, 1.5}, {6.0, 0.8, 0.0}, 0.25, 1.0, {}},
      {"a point above the obstacle height shows nothing", {0.0, 0.0, 1.5}, {6.0, 0.0, 0.3}, 0.25, 1.0, {}},
  };
  std::vector<Eigen::Vector2d> crossed;
  for (const auto& c : cases) {
    free_space_cells(c.camera, c.ground, c.obstacle_height_m, c.cell_m, crossed);
    ASSERT_EQ(crossed.size(), c.crossed.size()) << c.name;
    for (std::size_t k = 0; k < crossed.size(); ++k) EXPECT_NEAR((crossed[k] - c.crossed[k]).norm(), 0.0, 1e-9) << c.name;
  }
}

// The walk along the sight line against a search of every cell near it: the cells whose core (a
// quarter cell around the centre) the part of the line below the obstacle height passes, without
// the ground point's cell, in order from the camera. Random lines at every angle, from cells of
// every sign, with cell sides that do not divide the coordinates.
TEST(ObstacleGrid, FreeSpaceCellsAreEveryCellWhoseCoreTheLineCrosses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-30.0, 30.0), height(0.3, 2.5), ground_z(-0.2, 0.2);
  std::vector<Eigen::Vector2d> crossed;
  int lines = 0, cells = 0;
  for (int n = 0; n < 3000; ++n) {
    const double cell_m = n % 3 == 0 ? 0.25 : n % 3 == 1 ? 0.3 : 0.17;
    const Eigen::Vector3d camera(xy(rng), xy(rng), height(rng));
    const Eigen::Vector3d ground(camera.x() + 0.8 * xy(rng), camera.y() + 0.8 * xy(rng), ground_z(rng));
    const double h = 0.25;
    free_space_cells(camera, ground, h, cell_m, crossed);
    // Brute force: the segment below h, then every cell in its bounding box.
    const double t0 = std::clamp((camera.z() - h) / (camera.z() - ground.z()), 0.0, 1.0);
    const Eigen::Vector2d a = camera.head<2>() + t0 * (ground.head<2>() - camera.head<2>()), g = ground.head<2>();
    const Eigen::Vector2d along = g - a;
    const auto index = [&](double c) { return std::int64_t(std::floor(c / cell_m)); };
    std::vector<std::pair<double, Eigen::Vector2d>> expected;
    for (std::int64_t i = index(std::min(a.x(), g.x())) - 1; i <= index(std::max(a.x(), g.x())) + 1; ++i)
      for (std::int64_t j = index(std::min(a.y(), g.y())) - 1; j <= index(std::max(a.y(), g.y())) + 1; ++j) {
        if (i == index(g.x()) && j == index(g.y())) continue;
        const Eigen::Vector2d centre((double(i) + 0.5) * cell_m, (double(j) + 0.5) * cell_m);
        const double t = std::clamp((centre - a).dot(along) / along.squaredNorm(), 0.0, 1.0);
        const double miss = (a + t * along - centre).norm();
        if (std::abs(miss - 0.25 * cell_m) < 1e-9) continue;  // on the core's rim: either answer is right
        if (miss < 0.25 * cell_m) expected.push_back({t, centre});
      }
    std::sort(expected.begin(), expected.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
    ASSERT_EQ(crossed.size(), expected.size()) << "line " << n << " cell " << cell_m;
    for (std::size_t k = 0; k < crossed.size(); ++k)
      ASSERT_NEAR((crossed[k] - expected[k].second).norm(), 0.0, 1e-9) << "line " << n << " cell " << k;
    ++lines;
    cells += int(crossed.size());
  }
  EXPECT_EQ(lines, 3000);
  EXPECT_GT(cells, 3000 * 5) << "the lines cross cells: the comparison is not empty";
}

// A dark, bland can gives no disparity on its face at close range (only its rim, or nothing), while
// the ground at its foot, which shares the can's front cells, is seen well. That ground is no
// evidence that the can has gone; the grid must keep it (the site-visit collisions: the can was
// erased 4 to 6 m ahead and VFH drove into it).
TEST(ObstacleGrid, GroundAtTheFootOfABlandObstacleDoesNotEraseIt) {
  perception::RectifiedStereo rig;
  rig.width_px = 320;
  rig.height_px = 240;
  rig.fx_px = rig.fy_px = 230.0;
  rig.cx_px = 159.5;
  rig.cy_px = 119.5;
  rig.baseline_m = 0.3;
  const perception::CameraMount mount;
  const perception::CuttingSurfaceTables tables(rig, mount, {});
  perception::ContourScene scene;
  scene.cans.push_back({5.0, 0.0, 0.3, 1.0});  // body frame: its face is 3.7 m from the camera
  const auto seen = perception::render_scene_disparity(scene, rig, mount);
  const auto ground = perception::render_scene_disparity(perception::ContourScene{}, rig, mount);
  // The bland can: its pixels unknown, everything else as seen.
  auto bland = seen;
  bland.disparity = seen.disparity.clone();
  for (int v = 0; v < rig.height_px; ++v)
    for (int u = 0; u < rig.width_px; ++u) {
      const float a = seen.disparity.at<float>(v, u), b = ground.disparity.at<float>(v, u);
      if (!(std::abs(a - b) < 1e-3f)) bland.disparity.at<float>(v, u) = std::numeric_limits<float>::quiet_NaN();
    }
  // Vehicle at (100, 50) facing north: the can stands at (100, 55), its face at north 54.7, in the
  // cells from 54.5 m that also hold 0.2 m of visible ground before it.
  Pose2D pose;
  pose.east_m = 100.0;
  pose.north_m = 50.0;
  pose.yaw_rad = M_PI / 2;
  ObstacleGrid g;
  perception::ContourMap map;
  perception::classify_contours(seen, tables, map);
  g.add_contour_map(seen, map, tables, pose);
  g.add_contour_map(seen, map, tables, pose);
  // The can's cells, and how near the vehicle's rear axle the nearest of them is (what VFH brakes for).
  const auto can_cells = [&] { return g.occupied_cells({100.0, 55.0}, 0.45); };
  const auto nearest_m = [&] {
    double d = 1e9;
    for (const auto& c : can_cells()) d = std::min(d, (c - Eigen::Vector2d(100.0, 50.0)).norm());
    return d;
  };
  const auto seen_cells = can_cells();
  ASSERT_GE(seen_cells.size(), 2u);
  const double seen_nearest = nearest_m();
  EXPECT_LT(seen_nearest, 4.7) << "the cells of the face hold ground before it";
  perception::classify_contours(bland, tables, map);
  for (int i = 0; i < 4; ++i) g.add_contour_map(bland, map, tables, pose);
  std::string cells;
  for (const auto& c : seen_cells) cells += fmt::format(" ({:.3f}, {:.3f}) {:.2f}", c.x(), c.y(), g.certainty(c));
  EXPECT_GE(can_cells().size(), 2u) << cells;
  EXPECT_LE(nearest_m(), seen_nearest + 1e-9) << "the can's near face is still where it was:" << cells;
}


// Dozens of ground pixels seen through one cell in one frame are one observation, not dozens: the
// cell loses miss_decrement once (at close range the lines beside a can number 50 to 100 a frame,
// and each used to take 0.3 off the can's few cells).
TEST(ObstacleGrid, AFrameClearsACellOnceHoweverManySightLinesCrossIt) {
  const NorthRig r;
  ObstacleGridOptions o;
  o.ground_stride_px = 1;
  ObstacleGrid g(o);
  const Eigen::Vector2d cell(100.125, 56.125);  // 6 m ahead, on the ground the camera sees
  g.mark(cell, 1.0);
  r.enter(g, perception::ContourScene{});
  EXPECT_NEAR(g.certainty(cell), 1.0 - o.miss_decrement, 1e-6);
  r.enter(g, perception::ContourScene{});
  EXPECT_NEAR(g.certainty(cell), 1.0 - 2 * o.miss_decrement, 1e-6);
}

// An obstacle's matched edges fall into neighbouring cells from frame to frame, and the lines that
// pass beside it cross the cells it stands in: a frame that hits a cell clears none of its neighbours.
TEST(ObstacleGrid, AFrameClearsNoCellBesideOneItHit) {
  const NorthRig r;
  perception::ContourScene scene;
  scene.cans.push_back({8.0, 0.0, 0.3, 1.0});  // body frame: at (100, 58)
  ObstacleGridOptions o;
  o.ground_stride_px = 1;
  ObstacleGrid probe(o);
  r.enter(probe, scene);
  r.enter(probe, scene);
  const auto hit = probe.occupied_cells({100.0, 58.0}, 1.0);
  ASSERT_FALSE(hit.empty());
  // The cell east of the easternmost hit cell, on the can's side, where lines pass beside it.
  Eigen::Vector2d side = hit.front();
  for (const auto& c : hit) if (c.x() > side.x() || (c.x() == side.x() && c.y() < side.y())) side = c;
  side.x() += o.cell_m;
  ASSERT_LT(probe.certainty(side), o.min_certainty);
  for (const int guard : {0, 1}) {
    o.hit_guard_cells = guard;
    ObstacleGrid g(o);
    g.mark(side, 1.0);
    r.enter(g, scene);
    if (guard == 0) {
      EXPECT_LT(g.certainty(side), 1.0) << "lines beside the can cross the cell next to it";
    } else {
      EXPECT_DOUBLE_EQ(g.certainty(side), 1.0) << "the cell beside a hit cell is kept";
    }
  }
}

}  // namespace
}  // namespace sleipnir::navigation
