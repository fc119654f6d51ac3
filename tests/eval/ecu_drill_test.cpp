#include "sleipnir/eval/ecu_drill.hpp"

#include <gtest/gtest.h>

#include "test_data.hpp"

namespace sleipnir::eval {
namespace {

using namespace sleipnir::sim;

using drivers::EcuMode;

const EcuDrillResult& drill() {
  static const EcuDrillResult d =
      run_ecu_drill(drivers::AtvProtocol::load((testing::project_root() / "config/atv.dbc").string()));
  return d;
}

EcuMode mode_at(double t_s) {
  for (const auto& s : drill().samples) {
    if (s.t_s >= t_s - 1e-9) return s.mode;
  }
  return EcuMode::kStandby;
}

TEST(EcuDrill, GoesThroughEachFailSafeCaseAndRecovers) {
  EXPECT_EQ(mode_at(1.0), EcuMode::kActive);
  EXPECT_EQ(mode_at(2.0), EcuMode::kFault) << "stale steering";
  EXPECT_EQ(mode_at(2.6), EcuMode::kActive) << "reset with fresh commands";
  EXPECT_EQ(mode_at(3.5), EcuMode::kFault) << "corrupt checksum";
  EXPECT_EQ(mode_at(4.5), EcuMode::kActive);
  EXPECT_EQ(mode_at(5.4), EcuMode::kPaused);
  EXPECT_EQ(mode_at(6.2), EcuMode::kActive) << "RUN resumes without a reset";
  EXPECT_EQ(mode_at(7.0), EcuMode::kFault) << "missing heartbeat";
  EXPECT_EQ(mode_at(7.6), EcuMode::kActive);
  EXPECT_EQ(mode_at(8.9), EcuMode::kDisabled);
}

TEST(EcuDrill, EveryStopBrakesWithinItsBudget) {
  int stops = 0;
  for (const auto& e : drill().events) {
    if (!e.expects_stop) continue;
    ++stops;
    ASSERT_GE(e.detect_s, 0.0) << e.what;
    ASSERT_GE(e.brake90_s, e.detect_s) << e.what;
    // Deadlines: 200 ms for commands and heartbeat (the last frame left up to 20 ms before).
    EXPECT_LE(e.detect_s, 0.201 + 1e-9) << e.what;
    EXPECT_LE(e.brake90_s - e.detect_s, 0.25) << e.what;
  }
  EXPECT_EQ(stops, 5);
  EXPECT_GT(drill().frames.size(), 2000u);
}

TEST(EcuDrill, ThePictureShowsTheModes) {
  const cv::Mat img = report::plot_actuator_trace(drill_trace(drill()), 1400);
  ASSERT_EQ(img.cols, 1400);
  ASSERT_GT(img.rows, 600);
  // A column inside the first fault (t = 2.0 s) is red-tinted somewhere in the brake panel's background.
  const int x = 90 + int(std::lround(2.0 / 9.0 * (1400 - 90 - 30)));
  int tinted = 0;
  for (int y = 0; y < img.rows; ++y) {
    const auto px = img.at<cv::Vec3b>(y, x);
    if (px[2] == 255 && px[0] == 215 && px[1] == 215) ++tinted;
  }
  EXPECT_GT(tinted, 300);
}

}  // namespace
}  // namespace sleipnir::eval
