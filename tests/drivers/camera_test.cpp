#include "sleipnir/drivers/camera.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "can_test_util.hpp"
#include "sleipnir/core/error.hpp"

namespace sleipnir::drivers {
namespace {

void write_grey(const std::string& path, int value, int w = 32, int h = 24) {
  ASSERT_TRUE(cv::imwrite(path, cv::Mat(h, w, CV_8UC1, cv::Scalar(value))));
}

std::string error_of(const CameraOptions& o) {
  core::SteadyClock clock;
  try {
    open_camera(o, clock);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Camera, NoneIsNoCamera) {
  core::SteadyClock clock;
  EXPECT_EQ(open_camera(CameraOptions{}, clock), nullptr);
}

TEST(Camera, AFolderPlaysItsImagesInNameOrderAtTheRateAndThenEnds) {
  testing::TempDir dir;
  write_grey(dir.file("frame_b.png"), 20);
  write_grey(dir.file("frame_a.png"), 10);
  write_grey(dir.file("frame_c.pgm"), 30);
  std::ofstream(dir.file("notes.txt")) << "not a frame\n";
  CameraOptions o;
  o.source = "folder:" + dir.path().string();
  o.rate_hz = 20.0;
  core::SteadyClock clock;
  auto cam = open_camera(o, clock);
  ASSERT_NE(cam, nullptr);
  EXPECT_FALSE(cam->pairs());
  std::vector<int> values;
  std::vector<double> times;
  CapturedFrame f;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(cam->grab(f, 1.0), CameraStatus::kOk) << cam->last_error();
    EXPECT_EQ(f.image.type(), CV_8UC1);
    EXPECT_TRUE(f.second.empty());
    values.push_back(f.image.at<std::uint8_t>(0, 0));
    times.push_back(f.t_s);
  }
  EXPECT_EQ(values, (std::vector<int>{10, 20, 30}));
  EXPECT_GE(times[1] - times[0], 0.045) << "frames come at 20 Hz, not as fast as they can be read";
  EXPECT_GE(times[2] - times[1], 0.045);
  EXPECT_LT(times[2] - times[0], 0.5);
  EXPECT_EQ(cam->grab(f, 1.0), CameraStatus::kEnd);
}

TEST(Camera, AFolderWithALogsIndexPlaysPairsAtTheirRecordedSpacing) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir.path() / "frames");
  write_grey(dir.file("frames/000000_left.png"), 50);
  write_grey(dir.file("frames/000000_right.png"), 60);
  write_grey(dir.file("frames/000001_left.png"), 70);
  write_grey(dir.file("frames/000001_right.png"), 80);
  std::ofstream(dir.file("frames.csv")) << "t_s,left,right\n"
                                           "100.000000,000000_left.png,000000_right.png\n"
                                           "100.150000,000001_left.png,000001_right.png\n";
  CameraOptions o;
  o.source = "folder:" + dir.path().string();
  core::SteadyClock clock;
  auto cam = open_camera(o, clock);
  ASSERT_NE(cam, nullptr);
  EXPECT_TRUE(cam->pairs());
  CapturedFrame a, b;
  ASSERT_EQ(cam->grab(a, 1.0), CameraStatus::kOk);
  ASSERT_EQ(cam->grab(b, 1.0), CameraStatus::kOk);
  EXPECT_EQ(a.image.at<std::uint8_t>(0, 0), 50);
  EXPECT_EQ(a.second.at<std::uint8_t>(0, 0), 60);
  EXPECT_EQ(b.second.at<std::uint8_t>(0, 0), 80);
  // Stamped when captured (due), not after decoding: the recorded 150 ms, on a busy machine too.
  EXPECT_NEAR(b.t_s - a.t_s, 0.150, 1e-9);
  EXPECT_LE(b.t_s, clock.now_s());
}

TEST(Camera, AFrameReadLateKeepsItsCaptureTime) {
  // On a simulated clock: the second frame is due 0.15 s after the first; read at 1 s, it still
  // says 0.15 s (the pose at its capture is what the obstacle grid needs).
  testing::TempDir dir;
  std::filesystem::create_directories(dir.path() / "frames");
  write_grey(dir.file("frames/a.png"), 1);
  write_grey(dir.file("frames/b.png"), 2);
  std::ofstream(dir.file("frames.csv")) << "t_s,left,right\n7.00,a.png,a.png\n7.15,b.png,b.png\n";
  CameraOptions o;
  o.source = "folder:" + dir.path().string();
  core::SimClock clock(0.0);
  auto cam = open_camera(o, clock);
  CapturedFrame f;
  ASSERT_EQ(cam->grab(f, 0.1), CameraStatus::kOk);
  EXPECT_DOUBLE_EQ(f.t_s, 0.0);
  EXPECT_EQ(cam->grab(f, 0.05), CameraStatus::kTimeout) << "not due yet on the simulated clock";
  clock.set(1.0);
  ASSERT_EQ(cam->grab(f, 0.1), CameraStatus::kOk);
  EXPECT_NEAR(f.t_s, 0.15, 1e-12) << "its due time, 7.15 - 7.00 s after the first";
  EXPECT_EQ(f.image.at<std::uint8_t>(0, 0), 2);
}

TEST(Camera, AFrameNotYetDueIsATimeout) {
  testing::TempDir dir;
  write_grey(dir.file("a.png"), 1);
  write_grey(dir.file("b.png"), 2);
  CameraOptions o;
  o.source = "folder:" + dir.path().string();
  o.rate_hz = 0.5;  // two seconds apart
  core::SteadyClock clock;
  auto cam = open_camera(o, clock);
  CapturedFrame f;
  ASSERT_EQ(cam->grab(f, 0.1), CameraStatus::kOk);
  EXPECT_EQ(cam->grab(f, 0.05), CameraStatus::kTimeout);
  EXPECT_EQ(f.image.at<std::uint8_t>(0, 0), 1);
}

TEST(Camera, AnUnreadableImageIsAnErrorAndTheNextFrameStillComes) {
  testing::TempDir dir;
  std::ofstream(dir.file("a.png")) << "not a png";
  write_grey(dir.file("b.png"), 9);
  CameraOptions o;
  o.source = "folder:" + dir.path().string();
  o.rate_hz = 50.0;
  core::SteadyClock clock;
  auto cam = open_camera(o, clock);
  CapturedFrame f;
  EXPECT_EQ(cam->grab(f, 1.0), CameraStatus::kError);
  EXPECT_NE(cam->last_error().find("a.png: cannot read the image"), std::string::npos) << cam->last_error();
  ASSERT_EQ(cam->grab(f, 1.0), CameraStatus::kOk);
  EXPECT_EQ(f.image.at<std::uint8_t>(0, 0), 9);
}

TEST(Camera, BadSourcesAreRefusedWithTheirNames) {
  testing::TempDir dir;
  CameraOptions o;
  o.source = "webcam";
  EXPECT_NE(error_of(o).find("camera.source: 'webcam' is not none, device:N"), std::string::npos) << error_of(o);
  o.source = "device:left";
  EXPECT_NE(error_of(o).find("expected device:N or device:N+M"), std::string::npos) << error_of(o);
  o.source = "folder:" + dir.file("missing");
  EXPECT_NE(error_of(o).find("is not a folder"), std::string::npos) << error_of(o);
  o.source = "folder:" + dir.path().string();
  EXPECT_NE(error_of(o).find("holds no frames"), std::string::npos) << error_of(o);
  o.source = "device:63";  // no machine has 64 capture devices
  EXPECT_NE(error_of(o).find("device:63: cannot open the capture device '63'"), std::string::npos) << error_of(o);
  o.source = "folder:" + dir.path().string();
  o.rate_hz = 0.0;
  EXPECT_NE(error_of(o).find("rate_hz"), std::string::npos) << error_of(o);
}

TEST(Camera, AMalformedIndexNamesItsLine) {
  testing::TempDir dir;
  std::ofstream(dir.file("frames.csv")) << "t_s,left,right\n1.0,a.png,\nsoon,b.png,\n";
  CameraOptions o;
  o.source = "folder:" + dir.path().string();
  const std::string e = error_of(o);
  EXPECT_NE(e.find("frames.csv:3: expected t_s,left,right"), std::string::npos) << e;
  std::ofstream(dir.file("frames.csv")) << "t_s,left,right\n2.0,a.png,\n1.0,b.png,\n";
  EXPECT_NE(error_of(o).find("frames.csv:3: time 1 s goes back from 2 s"), std::string::npos) << error_of(o);
}

}  // namespace
}  // namespace sleipnir::drivers
