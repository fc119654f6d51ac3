#include "sleipnir/navigation/obstacle_grid.hpp"

#include <cmath>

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

TEST(ObstacleGrid, CameraFramesEnterObstaclesAtTheirGroundPositionAndGroundClearsThem) {
  perception::RectifiedStereo rig;
  rig.width_px = 160;
  rig.height_px = 120;
  rig.fx_px = rig.fy_px = 115.0;
  rig.cx_px = 79.5;
  rig.cy_px = 59.5;
  rig.baseline_m = 0.3;
  const perception::CameraMount mount;
  const perception::CuttingSurfaceTables tables(rig, mount, {});
  perception::ContourScene scene;
  scene.cans.push_back({8.0, 0.0, 0.3, 1.0});  // body frame
  auto img = perception::render_scene_disparity(scene, rig, mount);
  perception::ContourMap map;
  perception::classify_contours(img, tables, map);
  // Vehicle at (100, 50) facing north: the can is 8 m north of it.
  Pose2D pose;
  pose.east_m = 100.0;
  pose.north_m = 50.0;
  pose.yaw_rad = M_PI / 2;
  ObstacleGridOptions o;
  o.ground_stride_px = 1;
  ObstacleGrid g(o);
  g.add_contour_map(img, map, tables, pose);
  g.add_contour_map(img, map, tables, pose);
  const auto cells = g.occupied_cells({100.0, 50.0}, 20.0);
  ASSERT_FALSE(cells.empty());
  for (const auto& c : cells) {
    EXPECT_NEAR(c.x(), 100.0, 0.5);
    EXPECT_GT(c.y(), 57.4);  // the can's near surface is at 7.7 m
    EXPECT_LT(c.y(), 58.5);
  }
  // The can is gone: the ground seen where it stood clears the cells that ground pixels fall in (at
  // 8 m a pixel row spans about 0.37 m of ground, so a few 0.25 m cells are never sampled).
  const auto empty = perception::render_scene_disparity(perception::ContourScene{}, rig, mount);
  perception::classify_contours(empty, tables, map);
  for (int i = 0; i < 4; ++i) g.add_contour_map(empty, map, tables, pose);
  EXPECT_LT(g.occupied_cells({100.0, 50.0}, 20.0).size(), cells.size() / 3) << cells.size();
}

}  // namespace
}  // namespace sleipnir::navigation
