#include "sleipnir/sim/stereo_renderer.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace sleipnir::sim {
namespace {

constexpr double kNorth = std::numbers::pi / 2;  // yaw looking north

// A small, level, noise-free camera: test sizes, not the vehicle's.
StereoCameraOptions small_camera(const std::string& layout) {
  StereoCameraOptions o;
  o.layout = layout;
  o.width_px = 160;
  o.height_px = layout == "mirror_box" ? 256 : 120;
  o.focal_px = 150.0;
  o.baseline_m = 0.3;
  o.mount.x_m = 0.0;
  o.mount.y_m = 0.0;
  o.mount.height_m = 1.5;
  o.mount.pitch_rad = 0.0;
  o.read_noise_dn = 0.0;
  o.full_well_e = 0.0;
  return o;
}

VehiclePose at(double east_m, double north_m, double yaw_rad) {
  VehiclePose p;
  p.east_m = east_m;
  p.north_m = north_m;
  p.yaw_rad = yaw_rad;
  return p;
}

// A wall 20 m wide and 6 m tall whose face (towards the camera at the origin) is at north = face_m.
World wall_world(double face_m) {
  return World({}, {box(0.0, face_m + 0.1, 20.0, 0.2, 6.0, 0.0)});
}

// Mean |left(v, u) - right(v, u - d)| over pixels with a true disparity whose match is inside the
// right image; the right image is sampled with linear interpolation along the row.
double photometric_error(const StereoFrame& f, double extra_shift_px) {
  double sum = 0.0;
  int n = 0;
  for (int v = 0; v < f.left.rows; ++v) {
    for (int u = 0; u < f.left.cols; ++u) {
      const float d = f.truth.disparity.at<float>(v, u);
      if (std::isnan(d)) continue;
      const double x = u - d - extra_shift_px;
      const int x0 = int(std::floor(x));
      if (x0 < 0 || x0 + 1 >= f.right.cols) continue;
      const double w = x - x0;
      const double r = (1 - w) * f.right.at<std::uint8_t>(v, x0) + w * f.right.at<std::uint8_t>(v, x0 + 1);
      sum += std::abs(double(f.left.at<std::uint8_t>(v, u)) - r);
      ++n;
    }
  }
  return n > 0 ? sum / n : 1e9;
}

TEST(StereoRenderer, FlatGroundDisparityFollowsTheCameraModel) {
  // Level camera h above a flat plane: row v below the horizon sees depth Z = f h / (v - cy),
  // so d = f B / Z = B (v - cy) / h; rows above the horizon see the sky (NaN).
  const World world;
  const StereoRenderer r(small_camera("pair"));
  const StereoFrame f = r.render(world, at(3.0, -2.0, 0.7));
  const auto g = r.geometry();
  ASSERT_EQ(f.truth.disparity.rows, 120);
  ASSERT_EQ(f.truth.disparity.cols, 160);
  EXPECT_DOUBLE_EQ(g.cy_px, 59.5);
  double worst = 0.0;
  int sky = 0;
  for (int v = 0; v < 120; ++v) {
    const float d = f.truth.disparity.at<float>(v, 80);
    if (v < g.cy_px) {
      EXPECT_TRUE(std::isnan(d)) << "row " << v << " is above the horizon";
      sky += std::isnan(d) ? 1 : 0;
      continue;
    }
    const double expected = g.baseline_m * (v - g.cy_px) / 1.5;
    if (expected < g.disparity_px(400.0)) continue;  // beyond visibility: sky
    for (int u = 0; u < 160; u += 17) worst = std::max(worst, std::abs(f.truth.disparity.at<float>(v, u) - expected));
  }
  EXPECT_EQ(sky, 60);
  EXPECT_LT(worst, 1e-3);
}

TEST(StereoRenderer, WallAtKnownDistanceHasDisparityFBOverZAndTheImagesAgree) {
  const double z_m = 8.0;
  const World world = wall_world(z_m);
  const StereoRenderer r(small_camera("pair"));
  const StereoFrame f = r.render(world, at(0.0, 0.0, kNorth));
  const double expected = 150.0 * 0.3 / z_m;
  // The wall fills the centre of the view.
  for (int v = 30; v < 90; v += 7) {
    for (int u = 20; u < 140; u += 11) {
      ASSERT_EQ(f.labels.at<int>(v, u), 0) << v << "," << u;
      EXPECT_NEAR(f.truth.disparity.at<float>(v, u), expected, 1e-4);
    }
  }
  // The right image really is the left one shifted by the true disparity, and not by another.
  const double right_shift = photometric_error(f, 0.0);
  const double wrong_shift = photometric_error(f, 2.0);
  EXPECT_LT(right_shift, 1.5);
  EXPECT_GT(wrong_shift, 2.0 * right_shift);
}

TEST(StereoRenderer, MirrorBoxSplitGivesBackTheTwoViews) {
  const World world({}, {trash_can(0.4, 6.0), trash_can(-1.0, 11.0)});
  const StereoRenderer r(small_camera("mirror_box"));
  const StereoFrame f = r.render(world, at(0.0, 0.0, kNorth));
  ASSERT_EQ(f.frame.rows, 256);
  ASSERT_EQ(f.frame.cols, 160);
  // The split the perception side implements: upper = flip LR of the top half, lower = flip LR and
  // TB of the bottom half; the rectified pair is their transpose.
  cv::Mat upper, lower, left, right;
  cv::flip(f.frame.rowRange(0, 128), upper, 1);
  cv::flip(f.frame.rowRange(128, 256), lower, -1);
  cv::transpose(upper, left);
  cv::transpose(lower, right);
  EXPECT_EQ(cv::norm(left, f.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(right, f.right, cv::NORM_INF), 0.0);
  const auto g = r.geometry();
  EXPECT_EQ(g.width_px, 128);
  EXPECT_EQ(g.height_px, 160);
  EXPECT_EQ(f.truth.disparity.cols, 128);
  EXPECT_EQ(f.truth.disparity.rows, 160);
  ASSERT_FALSE(f.boxes.empty());
  const auto& near_can = f.boxes.front();
  EXPECT_EQ(near_can.obstacle, 0);
  const float d = f.truth.disparity.at<float>(near_can.box_px.y + near_can.box_px.height / 2,
                                               near_can.box_px.x + near_can.box_px.width / 2);
  EXPECT_NEAR(g.depth_m(d), 6.0 - 0.28, 0.05);  // the body's front, 6 m away
}

TEST(StereoRenderer, MirrorBoxLowerViewIsTheUpperShiftedByTheTrueDisparity) {
  // Upper above lower: along rows of the transposed views the lower view is the upper one shifted
  // by d = y_upper - y_lower >= 0, with d = f B / Z (a wall 8 m away, ground in front of it).
  const World world = wall_world(8.0);
  const StereoRenderer r(small_camera("mirror_box"));
  const StereoFrame f = r.render(world, at(0.0, 0.0, kNorth));
  EXPECT_NEAR(f.truth.disparity.at<float>(80, 64), 150.0 * 0.3 / 8.0, 1e-4);
  const double right_shift = photometric_error(f, 0.0);
  EXPECT_LT(right_shift, 3.0);
  EXPECT_GT(photometric_error(f, 2.0), 2.0 * right_shift);
  EXPECT_GT(photometric_error(f, -2.0), 2.0 * right_shift);  // the lower camera is not above
}

TEST(StereoRenderer, MirrorBoxGroundTruthOnAFlatPlane) {
  // In the transposed reference view, column x_t is the upper view's row: d = B (x_t - cx) / h.
  const World world;
  const StereoRenderer r(small_camera("mirror_box"));
  const StereoFrame f = r.render(world, at(0.0, 0.0, 0.0));
  const auto g = r.geometry();
  for (int x = 0; x < g.width_px; ++x) {
    const float d = f.truth.disparity.at<float>(40, x);
    if (x < g.cx_px + g.disparity_px(400.0) * 1.5 / 0.3) {  // above the horizon, or beyond visibility
      EXPECT_TRUE(std::isnan(d));
    } else {
      EXPECT_NEAR(d, 0.3 * (x - g.cx_px) / 1.5, 1e-3) << "column " << x;
    }
  }
}

TEST(StereoRenderer, ShadowDarkensTheGroundBehindACanAwayFromTheSun) {
  WorldOptions w;
  w.sun_azimuth_rad = std::numbers::pi;  // the sun in the west: shadows fall to the east
  w.sun_elevation_rad = 0.5;
  w.terrain.texture_contrast = 0.0;  // plain ground, so only light differs
  const World world(w, {trash_can(0.0, 6.0)});
  // The world's own shadow map: east of the can is dark, west is lit.
  EXPECT_EQ(world.ground_sunlight(0.6, 6.0), 0.0);
  EXPECT_EQ(world.ground_sunlight(-0.6, 6.0), 1.0);
  EXPECT_EQ(world.ground_sunlight(0.0, 3.0), 1.0);

  StereoCameraOptions cam = small_camera("pair");
  cam.mount.pitch_rad = 0.2;
  const StereoRenderer r(cam);
  const StereoFrame f = r.render(world, at(0.0, 0.0, kNorth));
  // Project the ground points 0.6 m east and west of the can's foot into the left view.
  const double c = std::cos(0.2), s = std::sin(0.2);
  auto pixel = [&](double east, double north) {
    const double x = east, y_down = 1.5, z_fwd = north;  // camera frame before the pitch
    const double y = c * y_down - s * z_fwd, z = s * y_down + c * z_fwd;
    return cv::Point(int(std::lround(79.5 + 150.0 * x / z)), int(std::lround(59.5 + 150.0 * y / z)));
  };
  const cv::Point shadow = pixel(0.6, 6.0), sunny = pixel(-0.6, 6.0);
  ASSERT_EQ(f.labels.at<int>(shadow), RaySample::kGround);
  ASSERT_EQ(f.labels.at<int>(sunny), RaySample::kGround);
  const double dark = f.left.at<std::uint8_t>(shadow), lit = f.left.at<std::uint8_t>(sunny);
  // Shadow keeps only the sky light: ambient / (ambient + sin(elevation)).
  EXPECT_NEAR(dark / lit, 0.3 / (0.3 + std::sin(0.5)), 0.03);
}

TEST(StereoRenderer, SameSeedSameFrameAtAnyThreadCount) {
  const World world({}, {trash_can(0.5, 7.0), rock(-1.5, 5.0)});
  StereoCameraOptions cam = small_camera("mirror_box");
  cam.read_noise_dn = 2.0;
  cam.full_well_e = 5000.0;
  const StereoFrame a = StereoRenderer(cam).render(world, at(0.0, 0.0, kNorth), 0.0, 5);
  cam.threads = 3;
  const StereoFrame b = StereoRenderer(cam).render(world, at(0.0, 0.0, kNorth), 0.0, 5);
  EXPECT_EQ(cv::norm(a.frame, b.frame, cv::NORM_INF), 0.0);
  // Everything else bit for bit too (the truth is NaN for the sky, so bytes, not values).
  const auto same_bytes = [](const cv::Mat& x, const cv::Mat& y) {
    return x.size() == y.size() && x.type() == y.type() && x.isContinuous() && y.isContinuous() &&
           std::memcmp(x.data, y.data, x.total() * x.elemSize()) == 0;
  };
  EXPECT_TRUE(same_bytes(a.left, b.left));
  EXPECT_TRUE(same_bytes(a.right, b.right));
  EXPECT_TRUE(same_bytes(a.truth.disparity, b.truth.disparity));
  EXPECT_TRUE(same_bytes(a.labels, b.labels));
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (std::size_t i = 0; i < a.boxes.size(); ++i) {
    EXPECT_EQ(a.boxes[i].box_px, b.boxes[i].box_px);
    EXPECT_EQ(a.boxes[i].visible_px, b.boxes[i].visible_px);
    EXPECT_EQ(a.boxes[i].median_depth_m, b.boxes[i].median_depth_m);
  }
  const StereoFrame next = StereoRenderer(cam).render(world, at(0.0, 0.0, kNorth), 0.0, 6);
  EXPECT_GT(cv::norm(a.frame, next.frame, cv::NORM_L1), 0.0);
  cam.seed = 2;
  const StereoFrame other = StereoRenderer(cam).render(world, at(0.0, 0.0, kNorth), 0.0, 5);
  EXPECT_GT(cv::norm(a.frame, other.frame, cv::NORM_L1), 0.0);
}

// On rolling ground each row's search starts where the row below met the ground, within bands of
// rows that do not depend on the thread count: the frame is still the same for any.
TEST(StereoRenderer, RollingGroundSameFrameAtAnyThreadCount) {
  WorldOptions o;
  o.terrain.undulation_m = 0.3;
  o.terrain.undulation_wavelength_m = 20.0;
  const World world(o, {trash_can(0.5, 7.0), rock(-1.5, 5.0)});
  StereoCameraOptions cam = small_camera("mirror_box");
  cam.height_px = 300;  // views of 150 rows: bands of 16 that the threads do not split evenly
  cam.read_noise_dn = 2.0;
  const StereoFrame a = StereoRenderer(cam).render(world, at(0.0, 0.0, kNorth), 0.0, 3);
  for (const int threads : {2, 3, 7}) {
    SCOPED_TRACE(threads);
    cam.threads = threads;
    const StereoFrame b = StereoRenderer(cam).render(world, at(0.0, 0.0, kNorth), 0.0, 3);
    EXPECT_EQ(cv::norm(a.frame, b.frame, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.left, b.left, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.labels, b.labels, cv::NORM_INF), 0.0);
    const std::size_t bytes = a.truth.disparity.total() * sizeof(float);
    EXPECT_EQ(std::memcmp(a.truth.disparity.data, b.truth.disparity.data, bytes), 0);
  }
}

// Frames' buffers are recycled (frame_pool.hpp): a frame the caller still holds is never written
// into, and one it let go gives its memory to the next frame of the same size.
TEST(StereoRenderer, AHeldFrameIsNeverOverwrittenAndALetGoOneIsReused) {
  const World world({}, {trash_can(0.5, 7.0)});
  StereoCameraOptions cam = small_camera("mirror_box");
  cam.read_noise_dn = 2.0;
  const StereoRenderer r(cam);
  StereoFrame held = r.render(world, at(0.0, 0.0, kNorth), 0.0, 1);
  const cv::Mat frame_copy = held.frame.clone(), left_copy = held.left.clone();
  const cv::Mat truth_copy = held.truth.disparity.clone(), labels_copy = held.labels.clone();
  const cv::Mat shared_left = held.left;  // a second reference to the same pixels
  const std::uint8_t* released_left = nullptr;
  for (std::uint64_t i = 2; i < 6; ++i) {
    StereoFrame next = r.render(world, at(0.0, 0.5 * double(i), kNorth), 0.0, i);
    EXPECT_NE(next.left.data, held.left.data);
    EXPECT_NE(next.frame.data, held.frame.data);
    EXPECT_NE(next.labels.data, held.labels.data);
    EXPECT_NE(next.truth.disparity.data, held.truth.disparity.data);
    if (released_left) {
      EXPECT_EQ(next.left.data, released_left) << "frame " << i << ": the let-go frame's buffer was not reused";
    }
    released_left = next.left.data;
  }
  EXPECT_EQ(cv::norm(held.frame, frame_copy, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(held.left, left_copy, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(shared_left, left_copy, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(held.labels, labels_copy, cv::NORM_INF), 0.0);
  EXPECT_EQ(std::memcmp(held.truth.disparity.data, truth_copy.data, truth_copy.total() * truth_copy.elemSize()), 0);
  // A recycled buffer holds the new frame, not leftovers: the same new frame rendered twice, into
  // two buffers that held different earlier frames, is the same.
  const StereoFrame a = r.render(world, at(0.0, 9.0, kNorth), 0.0, 9);
  const StereoFrame b = r.render(world, at(0.0, 9.0, kNorth), 0.0, 9);
  EXPECT_EQ(cv::norm(a.frame, b.frame, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.left, b.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.right, b.right, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.labels, b.labels, cv::NORM_INF), 0.0);
  EXPECT_EQ(std::memcmp(a.truth.disparity.data, b.truth.disparity.data, b.truth.disparity.total() * sizeof(float)), 0);
}

TEST(StereoRenderer, SensorNoiseAndExposureAreAsConfigured) {
  WorldOptions w;
  w.terrain.texture_contrast = 0.0;
  const World world(w);
  StereoCameraOptions cam = small_camera("pair");
  cam.mount.pitch_rad = 0.4;  // ground only
  cam.read_noise_dn = 2.0;
  cam.full_well_e = 4000.0;
  const StereoRenderer r(cam);
  const StereoFrame a = r.render(world, at(0.0, 0.0, 0.0), 0.0, 1);
  const StereoFrame b = r.render(world, at(0.0, 0.0, 0.0), 0.0, 2);
  cv::Mat diff;
  a.left.convertTo(diff, CV_32F);
  cv::Mat bf;
  b.left.convertTo(bf, CV_32F);
  diff -= bf;
  cv::Scalar mean, sd;
  cv::meanStdDev(diff, mean, sd);
  const double signal = cv::mean(a.left)[0];
  EXPECT_NEAR(signal, cam.exposure_target_dn, 2.0);  // lit plain ground at 0 EV
  const double expected_sd = std::sqrt(2.0 * (4.0 + signal * 255.0 / 4000.0));  // two independent frames
  EXPECT_NEAR(sd[0], expected_sd, 0.1 * expected_sd);

  cam.exposure_ev = -1.0;
  cam.read_noise_dn = 0.0;
  cam.full_well_e = 0.0;
  const StereoFrame dim = StereoRenderer(cam).render(world, at(0.0, 0.0, 0.0));
  EXPECT_NEAR(cv::mean(dim.left)[0], 0.5 * cam.exposure_target_dn, 1.0);
}

TEST(StereoRenderer, ObstacleBoxesCoverEachVisibleObstacle) {
  const World world({}, {trash_can(0.0, 8.0), post(2.0, 12.0), trash_can(0.0, -5.0)});
  const StereoRenderer r(small_camera("pair"));
  const StereoFrame f = r.render(world, at(0.0, 0.0, kNorth));
  ASSERT_EQ(f.boxes.size(), 2u);  // the can behind the camera is not in view
  const auto& can = f.boxes[0];
  EXPECT_EQ(can.obstacle, 0);
  EXPECT_NEAR(can.range_m, 8.0, 1e-9);
  // Width: 0.6 m at 7.7 m (lid front) is about 150 * 0.6 / 7.7 = 11.7 px; the can stands on the
  // ground 1.5 m below the camera, so its foot is at cy + 150 * 1.5 / 7.72.
  EXPECT_NEAR(can.box_px.width, 150.0 * 0.6 / 7.75, 1.5);
  EXPECT_NEAR(can.box_px.y + can.box_px.height, 59.5 + 150.0 * 1.5 / 7.72, 1.5);
  EXPECT_NEAR(can.median_depth_m, 7.8, 0.1);
  for (int v = can.box_px.y; v < can.box_px.y + can.box_px.height; ++v) {
    for (int u = 0; u < f.labels.cols; ++u) {
      if (f.labels.at<int>(v, u) == 0) {
        EXPECT_TRUE(can.box_px.contains({u, v}));
      }
    }
  }
  EXPECT_EQ(f.boxes[1].obstacle, 1);
}

TEST(StereoRenderer, RejectsBadOptions) {
  StereoCameraOptions o;
  o.height_px = 1023;
  EXPECT_THROW(StereoRenderer{o}, core::InputError);
  o = {};
  o.layout = "fisheye";
  EXPECT_THROW(StereoRenderer{o}, core::InputError);
  o = {};
  o.focal_px = -5.0;
  try {
    StereoRenderer{o};
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("focal_px"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sleipnir::sim

namespace sleipnir::sim {
namespace {

TEST(StereoRenderer, NonFinitePoseRendersNothingAndDoesNotThrow) {
  const World world({}, {trash_can(5.0, 0.0)});
  const StereoRenderer r(small_camera("mirror_box"));
  const StereoFrame f = r.render(world, at(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0));
  EXPECT_TRUE(f.boxes.empty());
  EXPECT_EQ(cv::countNonZero(f.truth.disparity == f.truth.disparity), 0);  // all NaN
  EXPECT_EQ(f.frame.rows, 256);
}

TEST(StereoRenderer, CameraInsideAnObstacleOrBelowGroundDoesNotCrash) {
  const World world({}, {box(0.0, 0.0, 4.0, 4.0, 3.0)});
  const StereoRenderer r(small_camera("pair"));
  const StereoFrame f = r.render(world, at(0.0, 0.0, 0.0));
  EXPECT_EQ(f.left.rows, 120);
}

}  // namespace
}  // namespace sleipnir::sim
