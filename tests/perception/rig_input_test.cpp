#include "sleipnir/perception/rig_input.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/mirror_box.hpp"

namespace sleipnir::perception {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(RigInput, TheMirrorBoxSplitsItsFrameIntoTheTransposedPair) {
  RigOptions o;  // config/rig_mirror_box.yaml
  o.mount.height_m = 1.7;
  const auto rig = RigInput::load(o);
  ASSERT_TRUE(rig.mirror_box());
  EXPECT_TRUE(rig.transposed());
  EXPECT_EQ(rig.capture_size(), cv::Size(1280, 1024));
  EXPECT_EQ(rig.geometry().width_px, 512) << "transposed: a half's rows become columns";
  EXPECT_EQ(rig.geometry().height_px, 1280);
  EXPECT_DOUBLE_EQ(rig.geometry().baseline_m, 0.30);
  EXPECT_DOUBLE_EQ(rig.mount().height_m, 1.7);

  cv::Mat upper(512, 1280, CV_8UC1), lower(512, 1280, CV_8UC1);
  cv::randu(upper, 0, 255);
  cv::randu(lower, 0, 255);
  const cv::Mat frame = compose_mirror_frame(upper, lower);
  cv::Mat reference, other;
  rig.rectify(frame, {}, reference, other, "frame 1");
  cv::Mat upper_t, lower_t;
  cv::transpose(upper, upper_t);
  cv::transpose(lower, lower_t);
  EXPECT_EQ(cv::norm(reference, upper_t, cv::NORM_INF), 0.0) << "the upper view is the reference";
  EXPECT_EQ(cv::norm(other, lower_t, cv::NORM_INF), 0.0);
}

TEST(RigInput, AScaledRigGivesTheSmallerPairWithItsGeometry) {
  RigOptions o;
  o.scale = 0.5;
  const auto full = RigInput::load(RigOptions{});
  const auto half = RigInput::load(o);
  EXPECT_EQ(half.capture_size(), full.capture_size()) << "the camera still delivers its whole frame";
  EXPECT_EQ(half.geometry().width_px, 256);
  EXPECT_EQ(half.geometry().height_px, 640);
  EXPECT_DOUBLE_EQ(half.geometry().fx_px, full.geometry().fx_px / 2);
  EXPECT_DOUBLE_EQ(half.geometry().cx_px, (full.geometry().cx_px + 0.5) / 2 - 0.5);
  EXPECT_DOUBLE_EQ(half.geometry().baseline_m, full.geometry().baseline_m);
  // Same range from the same point: Z = f B / d with f and d both halved.
  const double d_full = 24.0;
  EXPECT_NEAR(half.geometry().depth_m(d_full / 2), full.geometry().depth_m(d_full), 1e-9);

  cv::Mat upper(512, 1280, CV_8UC1, cv::Scalar(100)), lower(512, 1280, CV_8UC1, cv::Scalar(50));
  cv::Mat a, b;
  half.rectify(compose_mirror_frame(upper, lower), {}, a, b, "frame");
  EXPECT_EQ(a.size(), cv::Size(256, 640));
  EXPECT_EQ(b.size(), a.size());
  EXPECT_EQ(a.at<std::uint8_t>(10, 10), 100);
  EXPECT_EQ(b.at<std::uint8_t>(10, 10), 50);
}

TEST(RigInput, ACaptureOfTheWrongSizeOrKindIsRefusedNamingIt) {
  const auto rig = RigInput::load(RigOptions{});
  cv::Mat a, b;
  EXPECT_NE(error_of([&] { rig.rectify(cv::Mat(480, 640, CV_8UC1), {}, a, b, "device:0 frame 3"); })
                .find("device:0 frame 3: a 640 x 480 capture, but the rig is calibrated for 1280 x 1024"),
            std::string::npos);
  const cv::Mat f(1024, 1280, CV_8UC1, cv::Scalar(0));
  EXPECT_NE(error_of([&] { rig.rectify(f, f, a, b, "x"); }).find("the mirror box gives one frame"), std::string::npos);
}

TEST(RigInput, ATwoCameraRigRemapsBothImagesToItsRectifiedGeometry) {
  RigOptions o;
  o.file = "config/rig_two_cameras.yaml";
  const auto rig = RigInput::load(o);
  ASSERT_FALSE(rig.mirror_box());
  EXPECT_EQ(rig.capture_size(), cv::Size(640, 480));
  EXPECT_GT(rig.geometry().baseline_m, 0.0);
  cv::Mat left(480, 640, CV_8UC1), right(480, 640, CV_8UC1), a, b;
  cv::randu(left, 0, 255);
  cv::randu(right, 0, 255);
  rig.rectify(left, right, a, b, "pair");
  EXPECT_EQ(a.size(), cv::Size(rig.geometry().width_px, rig.geometry().height_px));
  EXPECT_EQ(b.size(), a.size());
  EXPECT_GT(cv::norm(a, left, cv::NORM_L1), 0.0) << "distortion and rectification move pixels";
  EXPECT_NE(error_of([&] { rig.rectify(left, {}, a, b, "pair 2"); }).find("pair 2: a two-camera rig needs a left and a right"),
            std::string::npos);
}

TEST(RigInput, AFileOfAnotherKindIsRefusedNamingTheFileAndKey) {
  const auto path = (std::filesystem::temp_directory_path() / "sleipnir-rig-kind.yaml").string();
  std::ofstream(path) << "%YAML:1.0\n---\nrig: periscope\n";
  RigOptions o;
  o.file = path;
  EXPECT_NE(error_of([&] { RigInput::load(o); }).find(path + ":rig: expected 'rig: mirror_box' or 'rig: two_cameras', not 'periscope'"),
            std::string::npos);
  o.file = path + ".missing";
  EXPECT_NE(error_of([&] { RigInput::load(o); }).find("cannot open the rig file"), std::string::npos);
  std::filesystem::remove(path);
}


// A mirror-box rig with a calibration of its half-views: nominal intrinsics, a small distortion,
// the lower view a baseline below the upper and pitched by 0.2 degree.
MirrorBox calibrated_box() {
  MirrorBox box;
  box.frame_width_px = 640;
  box.frame_height_px = 512;
  box.fx_px = box.fy_px = 550.0;
  box.cx_px = 319.5;
  box.cy_px = 127.5;
  StereoRig rig;
  for (PinholeCamera* c : {&rig.left, &rig.right}) {
    c->width_px = 640;
    c->height_px = 256;
    c->camera_matrix = cv::Matx33d(550, 0, 319.5, 0, 550, 127.5, 0, 0, 1);
    c->distortion = cv::Vec<double, 5>(-0.1, 0.02, 0, 0, 0);
  }
  const double a = 0.2 * 3.14159265358979 / 180.0;
  rig.rotation = cv::Matx33d(1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a));
  rig.translation_m = cv::Vec3d(0, -0.3, 0);
  rig.rectify();
  box.calibration = rig;
  return box;
}

TEST(RigInput, ACalibratedMirrorBoxRoundTripsAndRectifiesByItsCalibration) {
  const std::string path = (std::filesystem::path(::testing::TempDir()) / "calibrated_box.yaml").string();
  calibrated_box().save(path);
  const MirrorBox back = MirrorBox::load(path);
  ASSERT_TRUE(back.calibration.has_value());
  EXPECT_NEAR(back.calibration->right.distortion[0], -0.1, 1e-12);
  EXPECT_NEAR(back.calibration->translation_m[1], -0.3, 1e-12);
  RigOptions o;
  o.file = path;
  const auto rig = RigInput::load(o);
  EXPECT_EQ(rig.capture_size(), cv::Size(640, 512));
  EXPECT_EQ(rig.geometry().width_px, 256);
  EXPECT_EQ(rig.geometry().height_px, 640);
  EXPECT_NEAR(rig.geometry().baseline_m, 0.3, 1e-9) << "from P2(1, 3): the vertical baseline";
  // Not the plain split: the remap undistorts and rotates (a flat frame stays flat inside).
  cv::Mat upper(256, 640, CV_8UC1), lower(256, 640, CV_8UC1);
  cv::randu(upper, 0, 255);
  cv::randu(lower, 0, 255);
  cv::Mat reference, other, upper_t;
  rig.rectify(compose_mirror_frame(upper, lower), {}, reference, other, "frame");
  cv::transpose(upper, upper_t);
  EXPECT_EQ(reference.size(), upper_t.size());
  EXPECT_GT(cv::norm(reference, upper_t, cv::NORM_L1) / double(reference.total()), 10.0);
}

TEST(RigInput, ACalibrationOfTheWrongSizeOrBaselineIsRefusedNamingTheKey) {
  const std::string path = (std::filesystem::path(::testing::TempDir()) / "bad_box.yaml").string();
  MirrorBox box = calibrated_box();
  box.calibration->left.height_px = 512;
  box.save(path);
  EXPECT_NE(error_of([&] { MirrorBox::load(path); }).find("upper_image_width"), std::string::npos)
      << error_of([&] { MirrorBox::load(path); });
  box = calibrated_box();
  box.calibration->translation_m = cv::Vec3d(-0.3, 0, 0);
  box.save(path);
  const std::string e = error_of([&] { MirrorBox::load(path); });
  EXPECT_NE(e.find("T"), std::string::npos) << e;
  EXPECT_NE(e.find("below the upper"), std::string::npos) << e;
}

}  // namespace
}  // namespace sleipnir::perception
