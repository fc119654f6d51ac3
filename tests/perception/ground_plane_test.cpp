#include "sleipnir/perception/ground_plane.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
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

}  // namespace
}  // namespace sleipnir::perception
