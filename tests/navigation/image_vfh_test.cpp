// VFH+ on single synthetic range images with known right answers (the paper's Fig. 9 setting:
// sectors straight from image columns).
#include <cmath>

#include <gtest/gtest.h>

#include "sleipnir/core/units.hpp"
#include "sleipnir/navigation/image_histogram.hpp"
#include "sleipnir/navigation/vfh.hpp"
#include "sleipnir/perception/contour_scene.hpp"

namespace sleipnir::navigation {
namespace {

using perception::ContourScene;
using perception::SceneBox;
using perception::SceneCan;

perception::RectifiedStereo rig() {
  perception::RectifiedStereo g;
  g.width_px = 640;
  g.height_px = 480;
  g.fx_px = g.fy_px = 460.0;  // about 70 degrees across
  g.cx_px = 319.5;
  g.cy_px = 239.5;
  g.baseline_m = 0.3;
  return g;
}

struct Outcome {
  VfhResult r;
  PolarHistogram h{720};
};

Outcome decide(const ContourScene& scene) {
  const auto g = rig();
  const perception::CameraMount mount;
  const perception::CuttingSurfaceTables tables(g, mount, {});
  const auto img = perception::render_scene_disparity(scene, g, mount);
  perception::ContourMap map;
  EXPECT_EQ(perception::classify_contours(img, tables, map), perception::ContourStatus::kOk);
  std::vector<PolarObstacle> obstacles;
  image_polar_obstacles(map, tables, obstacles);
  const ImageVfhOptions io;
  Outcome o{VfhResult{}, PolarHistogram(io.sectors)};
  mark_field_of_view(tables, o.h);
  VfhPlus vfh(io.apply(VfhOptions{}));
  o.r = vfh.step(obstacles, o.h, 0.0, 0.0, 2.0);
  return o;
}

TEST(ImageVfh, OpenGroundGoesStraight) {
  const auto o = decide(ContourScene{});
  ASSERT_TRUE(o.r.found);
  EXPECT_NEAR(o.r.direction_rad, 0.0, 1e-9);
  // Only the camera's ~70 degrees are known.
  EXPECT_NEAR(o.r.valley_width_rad, 2.0 * std::atan(320.0 / 460.0), core::deg_to_rad(1.5));
}

TEST(ImageVfh, WallAcrossTheViewLeavesNoValley) {
  ContourScene s;
  s.boxes.push_back({6.0, 6.4, -40.0, 40.0, 0.0, 1.5});
  const auto o = decide(s);
  EXPECT_FALSE(o.r.found);
  EXPECT_TRUE(o.r.valleys.empty());
}

TEST(ImageVfh, CanToTheLeftSteersRightOfIt) {
  ContourScene s;
  s.cans.push_back({8.0, 0.8, 0.3, 1.0});
  const auto o = decide(s);
  ASSERT_TRUE(o.r.found);
  // The can blocks straight ahead once enlarged by half-width + margin (1.2 m): go right of it.
  EXPECT_LT(o.r.direction_rad, 0.0);
  const double edge = std::atan2(0.8 - 0.3, 8.0) - std::asin(1.2 / 7.7);
  EXPECT_LT(o.r.direction_rad, edge);
  EXPECT_GT(o.r.direction_rad, edge - core::deg_to_rad(15));
  EXPECT_GT(o.r.obstacle_distance_m, 7.0);  // nothing nearer than the can in that direction
}

TEST(ImageVfh, GapNarrowerThanTheVehicleIsNotTaken) {
  ContourScene s;
  const double gap = 1.6;  // < 2 * (0.7 + 0.5)
  s.cans.push_back({8.0, gap / 2 + 0.3, 0.3, 1.0});
  s.cans.push_back({8.0, -gap / 2 - 0.3, 0.3, 1.0});
  const auto o = decide(s);
  ASSERT_TRUE(o.r.found);
  EXPECT_GT(std::abs(o.r.direction_rad), std::atan2(gap / 2 + 0.6, 8.0)) << "goes around, not through";
}

TEST(ImageVfh, GapWiderThanTheVehicleIsTaken) {
  ContourScene s;
  const double gap = 4.5;
  s.cans.push_back({8.0, gap / 2 + 0.3, 0.3, 1.0});
  s.cans.push_back({8.0, -gap / 2 - 0.3, 0.3, 1.0});
  const auto o = decide(s);
  ASSERT_TRUE(o.r.found);
  EXPECT_LT(std::abs(o.r.direction_rad), core::deg_to_rad(3)) << "through the gap";
  // The gap is a valley of its own, narrower than the view.
  EXPECT_LT(o.r.valley_width_rad, core::deg_to_rad(20));
}

}  // namespace
}  // namespace sleipnir::navigation
