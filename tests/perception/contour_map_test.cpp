#include "sleipnir/perception/contour_map.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sleipnir/perception/contour_scene.hpp"
#include "sleipnir/perception/cutting_surface.hpp"

namespace sleipnir::perception {
namespace {

RectifiedStereo rig(int w = 640, int h = 480, double fx = 460.0) {
  RectifiedStereo g;
  g.width_px = w;
  g.height_px = h;
  g.fx_px = g.fy_px = fx;
  g.cx_px = w / 2.0 - 0.5;
  g.cy_px = h / 2.0 + 3.0;
  g.baseline_m = 0.3;
  return g;
}

TEST(CuttingSurface, CameraLooksAlongBodyXWhenLevel) {
  CameraMount m;
  m.pitch_rad = m.yaw_rad = m.roll_rad = 0.0;
  const Eigen::Matrix3d r = body_from_camera_rotation(m);
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d::UnitX()));   // optical axis forward
  EXPECT_TRUE(r.col(0).isApprox(-Eigen::Vector3d::UnitY()));  // image right is body right
  EXPECT_TRUE(r.col(1).isApprox(-Eigen::Vector3d::UnitZ()));  // image down is body down
  m.pitch_rad = 0.2;  // positive pitch looks down
  EXPECT_LT((body_from_camera_rotation(m) * Eigen::Vector3d::UnitZ()).z(), -0.19);
}

// The tables agree with the direct 3-D computation (RectifiedStereo::point_m then the mounting)
// for random pixels and disparities, for several mountings.
TEST(CuttingSurface, TablesAgreeWithDirect3D) {
  const auto g = rig();
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> uu(0, g.width_px - 1), vv(0, g.height_px - 1);
  std::uniform_real_distribution<double> dd(0.3, 80.0);
  CuttingSurfaceOptions opt;
  // Mountings below, between and above the two surfaces (2.4 m: both planes below the camera).
  for (const CameraMount& m : {CameraMount{}, CameraMount{1.2, 0.1, 1.1, -0.05, 0.2, 0.03},
                               CameraMount{0.5, -0.2, 2.4, 0.35, -0.1, -0.04}}) {
    const CuttingSurfaceTables t(g, m, opt);
    int checked = 0, obstacles = 0, overheads = 0;
    for (int i = 0; i < 20000; ++i) {
      const int u = uu(rng), v = vv(rng);
      const float d = float(dd(rng));
      const Eigen::Vector3d p = camera_to_body(g.point_m(u, v, d), m);
      const double height = p.z();
      if (std::abs(height - opt.obstacle_height_m) < 1e-3 || std::abs(height - opt.overhead_clearance_m) < 1e-3) {
        continue;  // too close to a surface for float tables to be exact
      }
      const double range = std::hypot(p.x() - m.x_m, p.y() - m.y_m);
      if (std::abs(range - opt.obstacle_max_range_m) < 1e-3) continue;
      const bool near = range < opt.obstacle_max_range_m || !t.obstacle_surface().above_when_greater;
      EXPECT_EQ(t.obstacle_surface().above(u, v, d), height > opt.obstacle_height_m && near) << u << "," << v << " d=" << d;
      // The general interval form agrees with the one-threshold table.
      const Eigen::Vector3d ray = body_from_camera_rotation(m) * g.point_m(u, v, 1.0) / g.depth_m(1.0);
      const auto iv = above_plane_interval(ray.z(), m.height_m, opt.obstacle_height_m, g.fx_px * g.baseline_m);
      EXPECT_EQ(iv.contains(d), height > opt.obstacle_height_m);
      EXPECT_EQ(t.overhead_surface().above(u, v, d), height > opt.overhead_clearance_m);
      obstacles += height > opt.obstacle_height_m && height < opt.overhead_clearance_m && near;
      overheads += height > opt.overhead_clearance_m;
      // Range band boundaries: horizontal distance from the camera.
      for (std::size_t k = 0; k < t.range_thresholds().size(); ++k) {
        const double boundary = double(k + 1) * opt.range_band_m;
        if (std::abs(range - boundary) < 1e-3) continue;
        EXPECT_EQ(d > t.range_thresholds()[k].at<float>(v, u), range < boundary);
      }
      const Eigen::Vector2d gp = t.ground_point_m(u, v, d);
      EXPECT_NEAR(gp.x(), p.x(), 1e-3 * std::max(1.0, std::abs(p.x())));
      EXPECT_NEAR(gp.y(), p.y(), 1e-3 * std::max(1.0, std::abs(p.y())));
      ++checked;
    }
    EXPECT_GT(checked, 19000);
    EXPECT_GT(obstacles, 1000);  // the cases cover every class
    EXPECT_GT(overheads, 1000);
  }
}

TEST(CuttingSurface, RebuiltWhenMountingChanges) {
  const auto g = rig(64, 48);
  CameraMount m;
  const CuttingSurfaceTables t(g, m, {});
  EXPECT_TRUE(t.built_for(g, m));
  CameraMount tilted = m;
  tilted.pitch_rad += 0.01;
  EXPECT_FALSE(t.built_for(g, tilted));
  auto g2 = g;
  g2.baseline_m = 0.31;
  EXPECT_FALSE(t.built_for(g2, m));
  // A different mounting gives different thresholds for the same pixel.
  const CuttingSurfaceTables t2(g, tilted, {});
  EXPECT_NE(t.obstacle_surface().threshold_px.at<float>(40, 32), t2.obstacle_surface().threshold_px.at<float>(40, 32));
}

TEST(ContourMap, ClassifiesGroundCanAndOverhang) {
  const auto g = rig();
  const CameraMount m;
  ContourScene scene;
  scene.cans.push_back({6.0, 1.0, 0.3, 1.0});                   // a trash can ahead-left
  scene.boxes.push_back({10.0, 11.0, -8.0, -2.0, 2.6, 3.5});     // a branch overhead, right
  const auto img = render_scene_disparity(scene, g, m);
  const CuttingSurfaceTables t(g, m, {});
  ContourMap map;
  ASSERT_EQ(classify_contours(img, t, map), ContourStatus::kOk);

  int ground_as_obstacle = 0, can_cells = 0, overhead_cells = 0;
  for (int v = 0; v < g.height_px; ++v)
    for (int u = 0; u < g.width_px; ++u) {
      const float d = img.disparity.at<float>(v, u);
      const auto c = ContourClass(map.classes.at<std::uint8_t>(v, u));
      if (!std::isfinite(d)) {
        EXPECT_EQ(c, ContourClass::kUnknown);
        continue;
      }
      const double h = camera_to_body(g.point_m(u, v, d), m).z();
      if (h < 0.01) ground_as_obstacle += c != ContourClass::kGround;
      if (h > 0.3 && h < 1.9) can_cells += c == ContourClass::kObstacle;
      if (h > 2.1) overhead_cells += c == ContourClass::kOverhead;
      if (c == ContourClass::kObstacle) {
        // Every obstacle cell is on the can, whose column lies left of the image centre.
        EXPECT_LT(u, int(g.cx_px)) << v;
      }
    }
  EXPECT_EQ(ground_as_obstacle, 0);
  EXPECT_GT(can_cells, 1000);
  EXPECT_GT(overhead_cells, 500);
  // The can's columns: azimuth atan2(1, 6 - 1) = 11.3 deg left; nearest disparity f B / depth.
  int best = 0;
  for (int u = 0; u < g.width_px; ++u)
    if (map.column_weight[std::size_t(u)] > map.column_weight[std::size_t(best)]) best = u;
  EXPECT_NEAR(t.column_azimuth_rad(best), std::atan2(1.0, 5.0), 0.03);
  EXPECT_GT(map.column_max_disparity_px[std::size_t(best)], g.disparity_px(5.6));
  EXPECT_LT(map.column_max_disparity_px[std::size_t(best)], g.disparity_px(4.5));

  cv::Mat bands;
  ASSERT_EQ(quantise_range(img, t, bands), ContourStatus::kOk);
  // A ground pixel's band is its horizontal distance over the band width.
  for (int v = 300; v < g.height_px; v += 37) {
    const int u = 500;
    const float d = img.disparity.at<float>(v, u);
    const Eigen::Vector3d p = camera_to_body(g.point_m(u, v, d), m);
    const double range = std::hypot(p.x() - m.x_m, p.y() - m.y_m);
    EXPECT_EQ(bands.at<std::uint8_t>(v, u), std::min(7, int(range / 2.0))) << v;
  }
}

TEST(ContourMap, ReportsSizeMismatchAsStatus) {
  const CuttingSurfaceTables t(rig(64, 48), CameraMount{}, {});
  DisparityImage img;
  img.disparity = cv::Mat(40, 64, CV_32F, 1.0f);
  ContourMap map;
  EXPECT_EQ(classify_contours(img, t, map), ContourStatus::kSizeMismatch);
  img.disparity = cv::Mat(48, 64, CV_8U, 1);
  EXPECT_EQ(classify_contours(img, t, map), ContourStatus::kNotFloat);
}

}  // namespace
}  // namespace sleipnir::perception
