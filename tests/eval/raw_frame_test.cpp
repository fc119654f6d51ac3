#include "sleipnir/eval/raw_frame.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "sleipnir/control/stereo_front_end.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/cutting_surface.hpp"
#include "sleipnir/perception/rig_input.hpp"
#include "sleipnir/sim/world.hpp"

#include "sleipnir/eval/site_visit.hpp"

namespace sleipnir::eval {
namespace {

TEST(RawFrame, OnByDefaultForTheMirrorBoxWithACamera) {
  SiteVisitOptions o;
  EXPECT_TRUE(o.raw_frame.enabled);
  EXPECT_TRUE(uses_raw_frame(o));
  EXPECT_FALSE(trial_camera(o, 7).optics.ideal());
  o.autopilot.perception = control::Perception::kNone;  // no camera: nothing to calibrate
  EXPECT_FALSE(uses_raw_frame(o));
  EXPECT_TRUE(trial_camera(o, 7).optics.ideal());
  o.autopilot.perception = control::Perception::kDense;
  o.camera.layout = "pair";  // the optics are the mirror box's
  EXPECT_FALSE(uses_raw_frame(o));
  EXPECT_TRUE(trial_camera(o, 7).optics.ideal());
  o.camera.layout = "mirror_box";
  o.raw_frame.enabled = false;
  EXPECT_FALSE(uses_raw_frame(o));
  EXPECT_TRUE(trial_camera(o, 7).optics.ideal());
}

TEST(RawFrame, OpticsAreDrawnFromTheSeedWithinTheirRanges) {
  RawFrameOptions o;
  const auto a = draw_trial_optics(o, 11), b = draw_trial_optics(o, 11), c = draw_trial_optics(o, 12);
  EXPECT_EQ(a.k1, b.k1);
  EXPECT_EQ(a.lower_rz_deg, b.lower_rz_deg);
  EXPECT_NE(a.k1, c.k1);
  for (std::uint32_t seed = 1; seed < 50; ++seed) {
    const auto m = draw_trial_optics(o, seed);
    EXPECT_LE(m.k1, -o.k1_max / 3);
    EXPECT_GE(m.k1, -o.k1_max);
    EXPECT_GE(m.k2, 0.0);
    EXPECT_LE(m.k2, o.k2_max);
    for (double t : {m.upper_rx_deg, m.upper_ry_deg, m.upper_rz_deg, m.lower_rx_deg, m.lower_ry_deg, m.lower_rz_deg})
      EXPECT_LE(std::abs(t), o.tilt_max_deg);
  }
}

TEST(RawFrame, TheTrialsRigIsCalibratedAtTheTrialsResolution) {
  SiteVisitOptions o;
  o.raw_frame.enabled = true;
  const auto cam = trial_camera(o, 5);
  EXPECT_FALSE(cam.optics.ideal());
  const auto rig = perception::RigInput::from_mirror_box(trial_mirror_box(o.raw_frame, cam, 5), {});
  ASSERT_TRUE(rig.mirror_box());
  EXPECT_EQ(rig.capture_size(), cv::Size(cam.width_px, cam.height_px));
  EXPECT_EQ(rig.geometry().width_px, cam.height_px / 2);
  EXPECT_EQ(rig.geometry().height_px, cam.width_px);
  EXPECT_NEAR(rig.geometry().baseline_m, cam.baseline_m, 0.02 * cam.baseline_m);
  EXPECT_NEAR(rig.geometry().fx_px, cam.focal_px, 0.03 * cam.focal_px);
  // A rig file of another size is refused naming the option.
  RawFrameOptions wrong = o.raw_frame;
  wrong.rig_file = "config/rig_mirror_box.yaml";  // 1280 x 1024
  try {
    trial_mirror_box(wrong, cam, 5);
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sim.site_visit.raw_frame"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rig_file"), std::string::npos) << e.what();
  }
}

// The median height (m) that `mount` gives the ground 20 to 30 m ahead in a frame of flat ground
// rendered at (east, 0) and seen through `rig`.
double far_ground_height_m(const sim::StereoCameraOptions& cam, const perception::RigInput& rig,
                           const perception::CameraMount& mount, double east_m) {
  sim::WorldOptions flat;
  const sim::World world(flat, {});
  const auto frame = sim::StereoRenderer(cam).render(world, world.settle(east_m, 0.0, 0.0), 1.0, 77);
  cv::Mat a, b;
  rig.rectify(frame.frame, cv::Mat(), a, b, "test");
  perception::StereoOutput out;
  perception::StereoMatcher::create(perception::StereoMethod::kDense)->compute(a, b, rig.geometry(), out);
  const auto up = control::untranspose(out.disparity);
  const perception::CuttingSurfaceTables tables(up.geometry, mount, {});
  std::vector<double> z;
  for (int v = 0; v < up.disparity.rows; ++v)
    for (int u = 0; u < up.disparity.cols; ++u) {
      const float d = up.disparity.at<float>(v, u);
      if (!(d > 0.0f)) continue;
      const auto p = tables.body_point_m(u, v, d);
      if (p.x() > 20.0 && p.x() < 30.0 && std::abs(p.y()) < 3.0) z.push_back(p.z());
    }
  EXPECT_GT(z.size(), 200u);
  if (z.empty()) return 1e9;
  std::nth_element(z.begin(), z.begin() + std::ptrdiff_t(z.size() / 2), z.end());
  return z[z.size() / 2];
}

// Seed 2's upper view alone calibrates 0.6 % short; with the intrinsics frozen before the stereo
// fit the views came out 31 mm apart along the optical axis, and stereoRectify turned the
// reference view 5.5 degrees to align with that baseline (every trial on it stood still).
TEST(RawFrame, TheStereoFitRefinesBothViewsTogether) {
  SiteVisitOptions o;
  o.raw_frame.enabled = true;
  const auto box = trial_mirror_box(o.raw_frame, trial_camera(o, 2), 2);
  ASSERT_TRUE(box.calibration);
  const auto& t = box.calibration->translation_m;
  EXPECT_LT(std::abs(t[2]), 0.002) << "baseline " << t[0] << " " << t[1] << " " << t[2];
  EXPECT_NEAR(t[1], -0.3, 0.002);
  cv::Mat r1;
  cv::Rodrigues(box.calibration->rect_left, r1);
  EXPECT_LT(cv::norm(r1), 1.0 * M_PI / 180.0) << "stereoRectify turns the reference view by " << cv::norm(r1) * 180 / M_PI << " deg";
}

// Seed 4's rectified reference view looks 0.4 degrees higher than the configured mount: the far
// ground comes out 0.2 m low. The mount from the ground plane (a frame on the calibration pad)
// puts it back on the ground in another frame, elsewhere.
TEST(RawFrame, TheStacksMountComesFromTheGroundSeenThroughTheRig) {
  SiteVisitOptions o;
  o.raw_frame.enabled = true;
  const auto cam = trial_camera(o, 4);
  const auto rig = perception::RigInput::from_mirror_box(trial_mirror_box(o.raw_frame, cam, 4), {});
  const auto fit = trial_mount(o.raw_frame, cam, rig, o.autopilot.stereo, o.camera.mount, 4);
  EXPECT_GT(fit.inliers, fit.points * 9 / 10);
  EXPECT_NEAR(fit.mount.height_m, o.camera.mount.height_m, 0.02);
  EXPECT_EQ(fit.mount.yaw_rad, o.camera.mount.yaw_rad);
  const double nominal = far_ground_height_m(cam, rig, o.camera.mount, 12.0);
  const double fitted = far_ground_height_m(cam, rig, fit.mount, 12.0);
  EXPECT_GT(std::abs(nominal), 0.1) << "the configured mount already fits: the test shows nothing";
  EXPECT_LT(std::abs(fitted), 0.05);
}

}  // namespace
}  // namespace sleipnir::eval
