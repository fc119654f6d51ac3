#include "sleipnir/perception/ground_plane.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/contour_map.hpp"
#include "sleipnir/perception/cutting_surface.hpp"

namespace sleipnir::perception {
namespace {

// An upright 256 x 320 view (f 300 px, baseline 0.3 m) of flat ground seen from `mount`: each
// pixel below the horizon gets the disparity of the ground it sees, the rest stays unknown.
DisparityImage ground_disparity(const CameraMount& mount, double noise_px = 0.0) {
  DisparityImage img;
  auto& g = img.geometry;
  g.width_px = 256;
  g.height_px = 320;
  g.fx_px = g.fy_px = 300.0;
  g.cx_px = 127.5;
  g.cy_px = 159.5;
  g.baseline_m = 0.3;
  img.disparity.create(g.height_px, g.width_px, CV_32FC1);
  const Eigen::Matrix3d rot = body_from_camera_rotation(mount);
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, float(noise_px));
  for (int v = 0; v < g.height_px; ++v)
    for (int u = 0; u < g.width_px; ++u) {
      const Eigen::Vector3d ray((u - g.cx_px) / g.fx_px, (v - g.cy_px) / g.fy_px, 1.0);  // unit depth
      const double down = -(rot * ray).z();  // metres of descent per metre of depth
      img.disparity.at<float>(v, u) =
          down > 1e-3 ? float(g.fx_px * g.baseline_m * down / mount.height_m) + (noise_px > 0 ? noise(rng) : 0.0f)
                      : DisparityImage::unknown();
    }
  return img;
}

CameraMount tilted() {
  CameraMount m;
  m.height_m = 1.43;
  m.pitch_rad = 0.168;  // 1 degree more than the nominal 0.15
  m.roll_rad = -0.012;
  m.yaw_rad = 0.02;
  return m;
}

TEST(GroundPlane, RecoversPitchRollAndHeightOfTheMount) {
  const CameraMount truth = tilted();
  CameraMount nominal;  // 1.5 m, 0.15 rad, level
  nominal.yaw_rad = truth.yaw_rad;
  const auto fit = calibrate_mount_from_ground(ground_disparity(truth), nominal, {}, "test");
  EXPECT_NEAR(fit.mount.pitch_rad, truth.pitch_rad, 1e-4);
  EXPECT_NEAR(fit.mount.roll_rad, truth.roll_rad, 1e-4);
  EXPECT_NEAR(fit.mount.height_m, truth.height_m, 1e-3);
  EXPECT_EQ(fit.mount.yaw_rad, nominal.yaw_rad);  // not observed: kept
  EXPECT_EQ(fit.mount.x_m, nominal.x_m);
  EXPECT_GT(fit.points, 1000);
  EXPECT_EQ(fit.inliers, fit.points);
  EXPECT_LT(fit.rms_m, 1e-3);
  EXPECT_GT(fit.normal_up.dot(Eigen::Vector3d(0, -1, 0)), 0.9);  // up is the image's -y
}

TEST(GroundPlane, TheFittedMountPutsTheGroundAtHeightZeroForTheCuttingSurfaces) {
  const CameraMount truth = tilted();
  const auto img = ground_disparity(truth, 0.05);
  const auto fit = calibrate_mount_from_ground(img, CameraMount{}, {}, "test");
  const CuttingSurfaceTables nominal(img.geometry, CameraMount{}, {}), fitted(img.geometry, fit.mount, {});
  // A ground pixel about 25 m ahead: the nominal mount puts it half a metre high, the fitted one on the ground.
  int u = 128, v = 0;
  for (v = img.geometry.height_px - 1; v > 0; --v)
    if (img.geometry.depth_m(img.disparity.at<float>(v, u)) > 25.0) break;
  const float d = img.disparity.at<float>(v, u);
  EXPECT_GT(std::abs(nominal.body_point_m(u, v, d).z()), 0.3);
  EXPECT_NEAR(fitted.body_point_m(u, v, d).z(), 0.0, 0.05);
  EXPECT_LT(d, fitted.obstacle_surface().threshold_px.at<float>(v, u));  // not an obstacle
}

TEST(GroundPlane, ObstaclesAndMismatchesDoNotMoveThePlane) {
  const CameraMount truth = tilted();
  auto img = ground_disparity(truth, 0.05);
  // A wall 8 m ahead filling a quarter of the view, and a tenth of the pixels random mismatches.
  const float wall = float(img.geometry.fx_px * img.geometry.baseline_m / 8.0);
  img.disparity(cv::Rect(64, 120, 128, 120)).setTo(wall);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> any(1.0f, 40.0f);
  for (int i = 0; i < img.disparity.rows * img.disparity.cols / 10; ++i)
    img.disparity.at<float>(int(rng() % std::uint32_t(img.disparity.rows)), int(rng() % std::uint32_t(img.disparity.cols))) = any(rng);
  const auto fit = calibrate_mount_from_ground(img, CameraMount{}, {}, "test");
  EXPECT_NEAR(fit.mount.pitch_rad, truth.pitch_rad, 2e-3);
  EXPECT_NEAR(fit.mount.roll_rad, truth.roll_rad, 2e-3);
  EXPECT_NEAR(fit.mount.height_m, truth.height_m, 0.02);
  EXPECT_LT(fit.inliers, fit.points);
}

TEST(GroundPlane, RefusesAViewWithoutOneGroundPlane) {
  const CameraMount truth = tilted();
  // No disparity at all: too few points, naming the source.
  auto empty = ground_disparity(truth);
  empty.disparity.setTo(DisparityImage::unknown());
  try {
    calibrate_mount_from_ground(empty, CameraMount{}, {}, "pad.png");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pad.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ground points"), std::string::npos) << e.what();
  }
  // Every point a random disparity: no plane holds most of them.
  auto noise = ground_disparity(truth);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> any(1.0f, 40.0f);
  for (int v = 0; v < noise.disparity.rows; ++v)
    for (int u = 0; u < noise.disparity.cols; ++u) noise.disparity.at<float>(v, u) = any(rng);
  try {
    calibrate_mount_from_ground(noise, CameraMount{}, {}, "pad.png");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not one plane"), std::string::npos) << e.what();
  }
  // Options out of order are refused by name.
  GroundPlaneOptions o;
  o.min_range_m = 30.0;
  EXPECT_THROW(calibrate_mount_from_ground(ground_disparity(truth), CameraMount{}, o, "test"), core::InputError);
}

// The upright view of ground z = g(x, y) in the body frame of `mount` (the same camera as
// ground_disparity), with an optional box standing on it: a face across the view `box_x_m` ahead,
// 1 m wide about the centre line and `box_height_m` tall above the ground there.
DisparityImage plane_disparity(const CameraMount& mount, const LocalGround& g, double box_x_m = 0.0,
                               double box_height_m = 0.0) {
  DisparityImage img = ground_disparity(mount);
  const auto& geo = img.geometry;
  const Eigen::Matrix3d rot = body_from_camera_rotation(mount);
  const Eigen::Vector3d camera(mount.x_m, mount.y_m, mount.height_m);
  const double fb = geo.fx_px * geo.baseline_m;
  for (int v = 0; v < geo.height_px; ++v)
    for (int u = 0; u < geo.width_px; ++u) {
      const Eigen::Vector3d b = rot * Eigen::Vector3d((u - geo.cx_px) / geo.fx_px, (v - geo.cy_px) / geo.fy_px, 1.0);
      const double climb = b.z() - g.slope_x * b.x() - g.slope_y * b.y();  // relative to the plane, per unit depth
      double depth = climb < -1e-3 ? (camera.z() - g.at(camera.x(), camera.y())) / -climb : INFINITY;
      if (box_height_m > 0.0 && b.x() > 0.0) {
        const double z = (box_x_m - camera.x()) / b.x();
        const Eigen::Vector3d p = camera + z * b;
        const double above = p.z() - g.at(p.x(), p.y());
        if (z < depth && std::abs(p.y()) < 0.5 && above > 0.0 && above < box_height_m) depth = z;
      }
      img.disparity.at<float>(v, u) = std::isfinite(depth) ? float(fb / depth) : DisparityImage::unknown();
    }
  return img;
}

int obstacle_cells(const DisparityImage& img, const CuttingSurfaceTables& tables) {
  ContourMap map;
  EXPECT_EQ(classify_contours(img, tables, map), ContourStatus::kOk);
  return map.obstacle_cells;
}

TEST(GroundFollow, OptionsOutOfRangeOrOutOfOrderAreRefusedByName) {
  GroundFollowOptions o;
  EXPECT_NO_THROW(o.validate("perception.ground_follow"));
  o.min_range_m = 25.0;  // beyond max_range_m (20)
  try {
    o.validate("perception.ground_follow");
    FAIL() << "ranges out of order accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("perception.ground_follow:min_range_m: 25 m must be less than max_range_m (20 m)"),
              std::string::npos)
        << e.what();
  }
  o.enabled = false;  // off: the ranges are not used
  EXPECT_NO_THROW(o.validate("perception.ground_follow"));
  o = GroundFollowOptions{};
  o.sample_points = 10;  // under the table's 100
  EXPECT_THROW(o.validate("perception.ground_follow"), core::InputError);
}

TEST(GroundFollow, RecoversTheGroundAhead) {
  const CameraMount mount;  // 1.5 m, 0.15 rad
  const LocalGround truth{0.06, 0.05, -0.03};
  const auto img = plane_disparity(mount, truth);
  const CuttingSurfaceTables tables(img.geometry, mount, {});
  const auto fit = fit_local_ground(img, tables, {});
  ASSERT_TRUE(fit.accepted);
  EXPECT_NEAR(fit.ground.height_m, truth.height_m, 5e-3);
  EXPECT_NEAR(fit.ground.slope_x, truth.slope_x, 1e-3);
  EXPECT_NEAR(fit.ground.slope_y, truth.slope_y, 1e-3);
  EXPECT_GT(fit.points, 1000);
  EXPECT_EQ(fit.inliers, fit.points);
  // The same frame gives the same plane (a replay sees the same surfaces).
  const auto again = fit_local_ground(img, tables, {});
  EXPECT_EQ(again.ground, fit.ground);
}

TEST(GroundFollow, ARiseIsGroundOnceTheSurfacesAreCutAlongIt) {
  const CameraMount mount;
  // Rolling ground: the vehicle in a dip, the ground ahead climbing 0.06 (0.6 m at 10 m).
  const LocalGround rise{0.0, 0.06, 0.0};
  const auto img = plane_disparity(mount, rise);
  CuttingSurfaceTables tables(img.geometry, mount, {});
  EXPECT_GT(obstacle_cells(img, tables), 1000);  // against the vehicle's plane the rise is a wall
  const auto fit = fit_local_ground(img, tables, {});
  ASSERT_TRUE(fit.accepted);
  tables.set_ground(fit.ground);
  EXPECT_EQ(obstacle_cells(img, tables), 0);
  // A box 0.5 m tall on the rise 9 m ahead is still an obstacle, and only it is.
  const auto with_box = plane_disparity(mount, rise, 9.0, 0.5);
  const auto fit_box = fit_local_ground(with_box, tables, {});
  ASSERT_TRUE(fit_box.accepted);
  EXPECT_NEAR(fit_box.ground.slope_x, rise.slope_x, 2e-3);
  tables.set_ground(fit_box.ground);
  ContourMap map;
  ASSERT_EQ(classify_contours(with_box, tables, map), ContourStatus::kOk);
  EXPECT_GT(map.obstacle_cells, 100);
  for (int v = 0; v < map.classes.rows; ++v)
    for (int u = 0; u < map.classes.cols; ++u)
      if (map.classes.at<std::uint8_t>(v, u) == std::uint8_t(ContourClass::kObstacle)) {
        const auto p = tables.body_point_m(u, v, with_box.disparity.at<float>(v, u));
        ASSERT_NEAR(p.x(), 9.0, 0.05) << "obstacle pixel off the box at " << u << ", " << v;
        ASSERT_GT(tables.height_above_ground_m(p), 0.25 - 0.01);
      }
  // Heights are measured from the plane the surfaces were cut along.
  EXPECT_NEAR(tables.height_above_ground_m({10.0, 0.0, 0.6}), 0.0, 0.01);
}

TEST(GroundFollow, RefusesGroundTheVehicleCannotDriveOn) {
  const CameraMount mount;
  // A berm climbing at 17 degrees: beyond max_slope_change, so it stays an obstacle.
  const auto berm = plane_disparity(mount, {0.0, 0.3, 0.0});
  CuttingSurfaceTables tables(berm.geometry, mount, {});
  const auto fit = fit_local_ground(berm, tables, {});
  EXPECT_FALSE(fit.accepted);
  EXPECT_EQ(fit.ground, LocalGround{});
  tables.set_ground(fit.ground);
  EXPECT_GT(obstacle_cells(berm, tables), 1000);
  // No disparity at all: nothing to fit, the vehicle's plane.
  auto blank = berm;
  blank.disparity.setTo(DisparityImage::unknown());
  const auto none = fit_local_ground(blank, tables, {});
  EXPECT_FALSE(none.accepted);
  EXPECT_EQ(none.points, 0);
  EXPECT_EQ(none.ground, LocalGround{});
  // A frame of another size than the tables': no fit.
  DisparityImage small;
  small.disparity = cv::Mat(10, 10, CV_32FC1, cv::Scalar(5.0f));
  EXPECT_FALSE(fit_local_ground(small, tables, {}).accepted);
}

TEST(GroundFollow, BackOnTheVehiclesPlaneTheTablesAreTheOnesBuilt) {
  const CameraMount mount = tilted();
  const auto img = ground_disparity(mount);
  const CuttingSurfaceTables built(img.geometry, mount, {});
  CuttingSurfaceTables moved = built;
  moved.set_ground({0.1, 0.04, -0.02});
  EXPECT_GT(cv::norm(moved.obstacle_surface().threshold_px, built.obstacle_surface().threshold_px, cv::NORM_INF), 0.1);
  moved.set_ground({});
  EXPECT_EQ(cv::norm(moved.obstacle_surface().threshold_px, built.obstacle_surface().threshold_px, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(moved.overhead_surface().threshold_px, built.overhead_surface().threshold_px, cv::NORM_INF), 0.0);
  EXPECT_EQ(moved.obstacle_surface().above_when_greater, built.obstacle_surface().above_when_greater);
}

TEST(GroundFollow, TheSurfacesCutAlongAPlaneAreTheDirectComputations) {
  const CameraMount mount = tilted();
  const auto img = ground_disparity(mount);
  CuttingSurfaceTables tables(img.geometry, mount, {});
  const LocalGround g{0.12, 0.07, -0.04};
  tables.set_ground(g);
  const auto& o = tables.options();
  const double fb = img.geometry.fx_px * img.geometry.baseline_m;
  const Eigen::Matrix3d rot = body_from_camera_rotation(mount);
  const double camera_h = mount.height_m - g.at(mount.x_m, mount.y_m);
  for (int v = 0; v < img.geometry.height_px; v += 7)
    for (int u = 0; u < img.geometry.width_px; u += 5) {
      const Eigen::Vector3d b =
          rot * Eigen::Vector3d((u - img.geometry.cx_px) / img.geometry.fx_px, (v - img.geometry.cy_px) / img.geometry.fy_px, 1.0);
      const double up = b.z() - g.slope_x * b.x() - g.slope_y * b.y();
      // Above the obstacle surface (relative to g) and within the volume's range: d > both.
      const double ob = up < 0.0 ? -up * fb / (camera_h - o.obstacle_height_m) : 0.0;
      const double far = fb * std::hypot(b.x(), b.y()) / o.obstacle_max_range_m;
      EXPECT_NEAR(tables.obstacle_surface().threshold_px.at<float>(v, u), std::max(ob, far), 1e-4 * std::max(ob, far) + 1e-6);
      // Above the overhead surface: a climbing ray beyond the depth where it reaches it, d < threshold.
      const double ov = up > 0.0 ? up * fb / (o.overhead_clearance_m - camera_h) : 0.0;
      EXPECT_NEAR(tables.overhead_surface().threshold_px.at<float>(v, u), ov, 1e-4 * ov + 1e-6);
    }
  EXPECT_TRUE(tables.obstacle_surface().above_when_greater);
  EXPECT_FALSE(tables.overhead_surface().above_when_greater);
}

}  // namespace
}  // namespace sleipnir::perception
