#include "sleipnir/eval/raw_frame.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/rig_input.hpp"

#include "sleipnir/eval/site_visit.hpp"

namespace sleipnir::eval {
namespace {

TEST(RawFrame, OffByDefaultAndTheTrialCameraHasNoOptics) {
  const SiteVisitOptions o;
  EXPECT_FALSE(o.raw_frame.enabled);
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

}  // namespace
}  // namespace sleipnir::eval
