#include "sleipnir/control/supervisor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include <opencv2/core.hpp>

#include "sleipnir/control/frame_health.hpp"
#include "sleipnir/core/error.hpp"

namespace sleipnir::control {
namespace {

using drivers::EcuMode;
using drivers::EstopState;
using S = SupervisorState;
using C = SupervisorCause;

// A stack's inputs at their real rates (GPS 10 Hz, camera 10 Hz, ECU feedback 50 Hz, e-stop
// 10 Hz) on a 20 Hz control cycle, with switches to withhold or spoil each one.
struct Bench {
  SupervisorOptions o;
  Supervisor sup;
  double t = 0.0;
  double speed_mps = 0.0;
  bool gps = true, gps_fix = true, camera = true, feedback = true, estop_reports = true;
  double hdop = 0.9;
  FrameHealth frame = FrameHealth::kGood;
  EstopState estop = EstopState::kRun;
  drivers::ActuatorFeedback fb;
  SupervisorDecision last;

  explicit Bench(SupervisorOptions opts = {}, bool camera_present = true) : o(opts), sup(opts, camera_present) {
    fb.mode = EcuMode::kActive;
  }
  static bool every(double t_s, double period_s) {
    const double k = t_s / period_s;
    return std::abs(k - std::round(k)) < 1e-6;
  }
  /// Runs the stack's inputs and the 20 Hz cycle until t_end; `each` after every cycle.
  void run_until(double t_end, const std::function<void()>& each = {}) {
    for (; t < t_end - 1e-9; t += 0.01) {
      const double now = std::round(t * 100.0) / 100.0;
      if (gps && every(now, 0.1)) sup.on_gps(now, GpsReport{gps_fix, false, false, hdop, 9});
      if (camera && every(now, 0.1)) sup.on_camera_frame(now, frame);
      if (feedback && every(now, 0.02)) sup.on_can_feedback(now, fb);
      if (estop_reports && every(now, 0.1)) sup.on_estop(now, estop);
      if (every(now, 0.05)) {
        last = sup.update(now, speed_mps);
        if (each) each();
      }
    }
  }
  /// The first time after `from` at which the state became `s` (from the log), or NaN.
  double entered(S s, double from = 0.0) const {
    for (const auto& e : sup.log()) {
      if (e.t_s >= from && e.to == s && e.from != s) return e.t_s;
    }
    return std::nan("");
  }
};

TEST(Supervisor, StartsStoppedAndRunsOnceEveryInputIsFreshForTheRecoveryTime) {
  Bench b;
  b.run_until(0.02);
  EXPECT_EQ(b.last.state, S::kStopped);
  EXPECT_TRUE(b.last.hold_brake);
  EXPECT_EQ(b.last.speed_cap_mps, 0.0);
  b.run_until(3.0);
  EXPECT_EQ(b.last.state, S::kRunning);
  EXPECT_FALSE(b.last.hold_brake);
  EXPECT_TRUE(std::isinf(b.last.speed_cap_mps));
  EXPECT_NEAR(b.entered(S::kRunning), b.o.recover_s, 0.051);
}

TEST(Supervisor, NoInputYetIsReportedAsSuch) {
  Bench b;
  b.gps = false;
  b.run_until(1.0);
  EXPECT_EQ(b.last.state, S::kStopped);
  EXPECT_EQ(b.last.cause, C::kGpsTimeout);
  EXPECT_EQ(b.sup.reason(), "no GPS fix yet");
}

// One row per input: withholding it while driving stops the vehicle within its deadline (plus
// one 50 ms cycle), with the right cause, and the vehicle resumes recover_s after it returns.
struct WatchdogCase {
  const char* name;
  std::function<void(Bench&, bool)> withhold;  // withhold(bench, true) stops the input
  double deadline_s;
  C cause;
};

class Watchdog : public ::testing::TestWithParam<WatchdogCase> {};

TEST_P(Watchdog, StopsWithinTheDeadlineAndRecovers) {
  const auto& c = GetParam();
  Bench b;
  b.speed_mps = 4.0;
  b.run_until(3.0);
  ASSERT_EQ(b.last.state, S::kRunning);
  c.withhold(b, true);
  const double fault_s = 3.0;
  b.run_until(3.0 + c.deadline_s + 0.5);
  const double stop_s = b.entered(S::kStopping, fault_s);
  ASSERT_FALSE(std::isnan(stop_s)) << c.name;
  EXPECT_LE(stop_s - fault_s, c.deadline_s + 0.05 + 1e-6) << c.name;
  EXPECT_GT(stop_s - fault_s, c.deadline_s - 0.1 - 1e-6) << c.name << ": not before the deadline";
  EXPECT_EQ(b.sup.log().back().cause, c.cause) << b.sup.reason();
  // Back: still stopping or stopped until the input has been fresh for recover_s.
  c.withhold(b, false);
  const double back_s = b.t;
  b.run_until(back_s + b.o.recover_s - 0.1);
  EXPECT_NE(b.last.state, S::kRunning) << c.name;
  b.run_until(back_s + b.o.recover_s + 0.2);
  EXPECT_EQ(b.last.state, S::kRunning) << c.name << ": " << b.sup.reason();
}

const SupervisorOptions kDefaults;
INSTANTIATE_TEST_SUITE_P(
    EveryInput, Watchdog,
    ::testing::Values(
        WatchdogCase{"gps_silent", [](Bench& b, bool on) { b.gps = !on; }, kDefaults.gps_deadline_s, C::kGpsTimeout},
        WatchdogCase{"gps_no_fix", [](Bench& b, bool on) { b.gps_fix = !on; }, kDefaults.gps_deadline_s, C::kGpsTimeout},
        WatchdogCase{"camera_dropped", [](Bench& b, bool on) { b.camera = !on; }, kDefaults.camera_deadline_s, C::kCameraTimeout},
        WatchdogCase{"camera_frozen", [](Bench& b, bool on) { b.frame = on ? FrameHealth::kFrozen : FrameHealth::kGood; },
                     kDefaults.camera_deadline_s, C::kCameraTimeout},
        WatchdogCase{"camera_black", [](Bench& b, bool on) { b.frame = on ? FrameHealth::kBlack : FrameHealth::kGood; },
                     kDefaults.camera_deadline_s, C::kCameraTimeout},
        WatchdogCase{"can_feedback", [](Bench& b, bool on) { b.feedback = !on; }, kDefaults.can_deadline_s, C::kCanTimeout},
        WatchdogCase{"estop_silent", [](Bench& b, bool on) { b.estop_reports = !on; }, kDefaults.estop_deadline_s,
                     C::kEstopTimeout}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(Supervisor, StaleCameraDegradesBeforeItStops) {
  Bench b;
  b.speed_mps = 4.0;
  b.run_until(3.0);
  b.camera = false;
  b.run_until(3.0 + b.o.camera_degraded_s + 0.1);
  EXPECT_EQ(b.last.state, S::kDegraded);
  EXPECT_EQ(b.last.cause, C::kCameraStale);
  EXPECT_DOUBLE_EQ(b.last.speed_cap_mps, b.o.degraded_speed_mps);
  b.run_until(3.0 + b.o.camera_deadline_s + 0.1);
  EXPECT_EQ(b.last.state, S::kStopping);
  // The ramp starts from the degraded cap, not from the measured 4 m/s.
  EXPECT_LE(b.last.speed_cap_mps, b.o.degraded_speed_mps);
}

TEST(Supervisor, WithoutACameraTheCameraIsNotWatched) {
  Bench b(SupervisorOptions{}, /*camera_present=*/false);
  b.camera = false;
  b.speed_mps = 4.0;
  b.run_until(5.0);
  EXPECT_EQ(b.last.state, S::kRunning);
  EXPECT_FALSE(b.sup.camera_watched());
  SupervisorOptions off;
  off.watch_camera = false;
  EXPECT_FALSE(Supervisor(off, true).camera_watched());
}

TEST(Supervisor, PoorGpsQualityAndDeadReckoningDegrade) {
  Bench b;
  b.speed_mps = 3.0;
  b.run_until(3.0);
  b.hdop = 6.0;  // above gps_max_hdop 4
  b.run_until(3.5);
  EXPECT_EQ(b.last.state, S::kDegraded);
  EXPECT_EQ(b.last.cause, C::kGpsQuality);
  EXPECT_FALSE(b.last.hold_brake);
  b.hdop = 0.9;
  b.run_until(4.0);
  EXPECT_EQ(b.last.state, S::kRunning);
  b.sup.on_localization(true, "dead reckoning: no fix for 0.40 s");
  b.run_until(4.2);
  EXPECT_EQ(b.last.state, S::kDegraded);
  EXPECT_EQ(b.sup.reason(), "localization degraded: dead reckoning: no fix for 0.40 s");
}

TEST(Supervisor, ControlledStopRampsAtTheDecelerationLimitThenHoldsTheBrake) {
  Bench b;
  b.speed_mps = 5.0;
  b.run_until(3.0);
  b.estop = EstopState::kPause;
  double prev_cap = 5.0, prev_t = -1.0;
  bool ramp_seen = false;
  b.run_until(6.0, [&] {
    if (b.last.state == S::kStopping) {
      EXPECT_FALSE(b.last.hold_brake);
      if (prev_t >= 0.0) {
        // Never faster than the limit, and exactly the limit while above zero.
        const double rate = (prev_cap - b.last.speed_cap_mps) / (b.t - prev_t);
        if (b.last.speed_cap_mps > 0.0) {
          EXPECT_NEAR(rate, b.o.stop_decel_mps2, 1e-6);
        }
        ramp_seen = true;
      }
      prev_cap = b.last.speed_cap_mps;
      prev_t = b.t;
      // The vehicle follows the cap.
      b.speed_mps = std::min(b.speed_mps, b.last.speed_cap_mps);
    }
  });
  EXPECT_TRUE(ramp_seen);
  EXPECT_EQ(b.last.state, S::kStopped);
  EXPECT_TRUE(b.last.hold_brake);
  EXPECT_EQ(b.last.speed_cap_mps, 0.0);
  EXPECT_EQ(b.last.cause, C::kEstopPause);
  // It took speed / decel (one cycle's slack).
  const double t_stop = b.entered(S::kStopping, 3.0), t_stand = b.entered(S::kStopped, 3.0);
  EXPECT_NEAR(t_stand - t_stop, 5.0 / b.o.stop_decel_mps2, 0.1);
  EXPECT_LE(t_stand - t_stop, stop_duration_limit_s(b.o, 5.0));
}

TEST(Supervisor, PauseStopsAndRunResumes) {
  Bench b;
  b.run_until(3.0);
  b.estop = EstopState::kPause;
  b.run_until(4.0);
  EXPECT_EQ(b.last.state, S::kStopped);
  EXPECT_EQ(b.last.cause, C::kEstopPause);
  EXPECT_EQ(b.sup.reason(), "e-stop PAUSE");
  b.estop = EstopState::kRun;
  b.run_until(4.0 + b.o.recover_s + 0.2);
  EXPECT_EQ(b.last.state, S::kRunning);
}

TEST(Supervisor, DisableStopsForGood) {
  Bench b;
  b.speed_mps = 4.0;
  b.run_until(3.0);
  b.estop = EstopState::kDisable;
  b.run_until(3.2);
  EXPECT_EQ(b.last.state, S::kDisabled);
  EXPECT_TRUE(b.last.hold_brake);
  EXPECT_EQ(b.last.speed_cap_mps, 0.0);
  b.speed_mps = 0.0;
  b.estop = EstopState::kRun;  // RUN after DISABLE changes nothing
  b.run_until(10.0);
  EXPECT_EQ(b.last.state, S::kDisabled);
  EXPECT_EQ(b.last.cause, C::kEstopDisable);
  EXPECT_FALSE(b.last.request_fault_reset);
}

TEST(Supervisor, EcuDisabledModeIsDisabledToo) {
  Bench b;
  b.run_until(3.0);
  b.fb.mode = EcuMode::kDisabled;
  b.run_until(3.2);
  EXPECT_EQ(b.last.state, S::kDisabled);
  EXPECT_EQ(b.last.cause, C::kEcuDisabled);
}

SupervisorOptions two_rejections() {
  SupervisorOptions o;
  o.gps_jump_rejections = 2;
  return o;
}

TEST(Supervisor, ByDefaultOneRejectedFixIsAJump) {
  Bench b;
  b.speed_mps = 4.0;
  b.run_until(3.0);
  b.sup.on_gps(3.0, GpsReport{true, true, false, 0.9, 9});
  b.run_until(3.06);
  EXPECT_EQ(b.last.state, S::kStopping);
  EXPECT_EQ(b.last.cause, C::kGpsJump);
}

TEST(Supervisor, AGpsJumpStopsAtOnceAndHolds) {
  Bench b(two_rejections());
  b.speed_mps = 4.0;
  b.run_until(3.0);
  b.gps = false;  // the receiver's fixes from now on are off the track
  GpsReport off{true, true, false, 0.9, 9};
  b.sup.on_gps(3.0, off);
  b.run_until(3.06);
  EXPECT_EQ(b.last.state, S::kRunning) << "one rejected fix is an outlier";
  b.sup.on_gps(3.1, off);  // the second in a row: the position jumped
  b.gps = true;
  b.run_until(3.11);
  EXPECT_EQ(b.last.state, S::kStopping);
  EXPECT_EQ(b.last.cause, C::kGpsJump);
  b.speed_mps = 0.0;
  // Held for gps_jump_hold_s, then recover_s of consistent fixes.
  b.run_until(3.1 + b.o.gps_jump_hold_s + b.o.recover_s - 0.1);
  EXPECT_EQ(b.last.state, S::kStopped);
  b.run_until(3.1 + b.o.gps_jump_hold_s + b.o.recover_s + 0.2);
  EXPECT_EQ(b.last.state, S::kRunning);
}

TEST(Supervisor, AnOutlierBetweenGoodFixesIsNoJumpButARestartIs) {
  Bench b(two_rejections());
  b.speed_mps = 4.0;
  b.run_until(3.0);
  for (double t = 3.05; t < 6.0; t += 0.5) {  // lone outliers between good fixes
    b.run_until(t);
    b.sup.on_gps(t, GpsReport{true, true, false, 0.9, 9});
  }
  b.run_until(6.0);
  EXPECT_EQ(b.last.state, S::kRunning) << b.sup.reason();
  b.sup.on_gps(6.0, GpsReport{true, false, true, 0.9, 9});  // localization restarted at a fix
  b.run_until(6.06);
  EXPECT_EQ(b.last.cause, C::kGpsJump);
  EXPECT_TRUE(b.last.stop_commanded());
}

TEST(Supervisor, EcuFaultAsksForTheResetOnlyStandingWithEverythingElseFresh) {
  Bench b;
  b.speed_mps = 4.0;
  b.run_until(3.0);
  b.fb.mode = EcuMode::kFault;
  b.fb.faults.command_timeout = true;
  b.run_until(3.1);
  EXPECT_EQ(b.last.state, S::kStopping);
  EXPECT_EQ(b.last.cause, C::kEcuFault);
  EXPECT_EQ(b.sup.reason(), "actuator ECU fault: command timeout");
  EXPECT_FALSE(b.last.request_fault_reset);  // still moving
  b.speed_mps = 0.0;
  b.gps = false;  // another input missing: no reset yet
  b.run_until(4.0);
  EXPECT_EQ(b.last.state, S::kStopped);
  EXPECT_FALSE(b.last.request_fault_reset);
  b.gps = true;
  b.run_until(4.2);
  EXPECT_TRUE(b.last.request_fault_reset);
  // The ECU clears its fault: recover_s later the vehicle runs.
  b.fb.mode = EcuMode::kActive;
  b.fb.faults = {};
  b.run_until(4.3);
  EXPECT_FALSE(b.last.request_fault_reset);
  b.run_until(4.3 + b.o.recover_s + 0.1);
  EXPECT_EQ(b.last.state, S::kRunning);
}

TEST(Supervisor, DriverOverrideStops) {
  Bench b;
  b.run_until(3.0);
  b.fb.driver_override = true;
  b.run_until(3.2);
  EXPECT_EQ(b.last.cause, C::kDriverOverride);
  EXPECT_TRUE(b.last.stop_commanded());
}

TEST(Supervisor, EveryStateChangeIsLoggedWithTimeAndReason) {
  Bench b;
  b.speed_mps = 4.0;
  b.run_until(3.0);
  b.gps = false;
  b.run_until(4.0, [&] { b.speed_mps = std::min(b.speed_mps, b.last.speed_cap_mps); });
  b.gps = true;
  b.run_until(6.0);
  const auto& log = b.sup.log();
  ASSERT_GE(log.size(), 3u);  // stopped -> running, running -> stopping, stopping -> running
  for (std::size_t i = 1; i < log.size(); ++i) {
    EXPECT_GE(log[i].t_s, log[i - 1].t_s);
    EXPECT_EQ(log[i].from, log[i - 1].to);  // a chain of changes
    EXPECT_FALSE(log[i].reason.empty());
  }
  bool saw = false;
  for (const auto& e : log) {
    if (e.to == S::kStopping) {
      saw = true;
      EXPECT_EQ(e.cause, C::kGpsTimeout);
      EXPECT_EQ(e.reason, "no GPS fix for 0.55 s (deadline 0.50 s)");
    }
  }
  EXPECT_TRUE(saw);
  EXPECT_EQ(log.back().to, S::kRunning);
}

TEST(Supervisor, StopDurationLimit) {
  SupervisorOptions o;
  o.stop_decel_mps2 = 2.0;
  o.stop_margin_s = 1.0;
  EXPECT_DOUBLE_EQ(stop_duration_limit_s(o, 4.0), 3.0);
  EXPECT_DOUBLE_EQ(stop_duration_limit_s(o, -1.0), 1.0);
}

TEST(Supervisor, OptionsOutOfRangeAreRefused) {
  SupervisorOptions o;
  o.gps_deadline_s = 0.0;
  EXPECT_THROW(Supervisor{o}, core::InputError);
  SupervisorOptions p;
  p.camera_degraded_s = 1.0;  // beyond camera_deadline_s
  EXPECT_THROW(Supervisor{p}, core::InputError);
  auto yaml = YAML::Load("stop_decel_mps2: 20");
  SupervisorOptions q;
  try {
    SupervisorOptions::params().apply(yaml, q, "c.yaml", "control.supervisor");
    FAIL() << "accepted 20 m/s^2";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'control.supervisor.stop_decel_mps2' = 20.0 m/s^2 is out of range"), std::string::npos)
        << e.what();
  }
}

TEST(FrameHealth, IdenticalFramesAreFrozenDarkFramesBlack) {
  cv::Mat a(64, 80, CV_8UC1), b(64, 80, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(a, cv::RNG::UNIFORM, 40, 200);
  b = a.clone();
  b.at<std::uint8_t>(10, 10) ^= 1;  // one grey level of sensor noise on one pixel
  const double floor = SupervisorOptions{}.black_mean_max;
  EXPECT_EQ(assess_frame(a, {}, floor), FrameHealth::kGood);
  EXPECT_EQ(assess_frame(b, a, floor), FrameHealth::kGood);
  EXPECT_EQ(assess_frame(a, a.clone(), floor), FrameHealth::kFrozen);
  EXPECT_EQ(assess_frame(cv::Mat::zeros(64, 80, CV_8UC1), a, floor), FrameHealth::kBlack);
  cv::Mat dim(64, 80, CV_8UC1);
  rng.fill(dim, cv::RNG::UNIFORM, 0, 12);  // mean about 5.5 grey levels: a covered lens
  EXPECT_EQ(assess_frame(dim, a, floor), FrameHealth::kBlack);
  EXPECT_EQ(assess_frame(cv::Mat(), a, floor), FrameHealth::kBlack);
  // A different size (a camera restarted at another resolution) is not "frozen".
  cv::Mat small(32, 40, CV_8UC1);
  rng.fill(small, cv::RNG::UNIFORM, 40, 200);
  EXPECT_EQ(assess_frame(small, a, floor), FrameHealth::kGood);
}

}  // namespace
}  // namespace sleipnir::control

namespace sleipnir::control {
namespace {

TEST(Supervisor, AnOperatorStopIsAControlledStopThatNeverResumes) {
  Bench b;
  b.speed_mps = 4.0;
  b.run_until(3.0);
  ASSERT_EQ(b.last.state, S::kRunning);
  b.sup.request_stop("interrupted (SIGINT)");
  b.run_until(3.1);
  EXPECT_EQ(b.last.state, S::kStopping) << "a ramp at the deceleration limit, not a brake slam";
  EXPECT_EQ(b.last.cause, C::kOperatorStop);
  EXPECT_EQ(b.sup.reason(), "operator stop: interrupted (SIGINT)");
  EXPECT_FALSE(b.last.hold_brake);
  EXPECT_LT(b.last.speed_cap_mps, 4.0);
  EXPECT_GT(b.last.speed_cap_mps, 3.0);
  b.speed_mps = 0.0;
  b.run_until(10.0);  // every input stays fresh: still no recovery
  EXPECT_EQ(b.last.state, S::kStopped);
  EXPECT_TRUE(b.last.hold_brake);
  EXPECT_EQ(b.last.cause, C::kOperatorStop);
}

}  // namespace
}  // namespace sleipnir::control

namespace sleipnir::control {
namespace {

TEST(Supervisor, SaysHowLongUntilItResumesOnceEveryInputIsFresh) {
  Bench b;
  b.gps = false;
  b.run_until(1.0);
  EXPECT_TRUE(std::isnan(b.last.resume_in_s)) << "a stop condition holds: no resumption to count down to";
  b.gps = true;
  b.run_until(1.3);
  EXPECT_EQ(b.last.state, S::kStopped);
  EXPECT_NEAR(b.last.resume_in_s, b.o.recover_s - 0.3, 0.06);
  b.run_until(2.5);
  EXPECT_EQ(b.last.state, S::kRunning);
  EXPECT_TRUE(std::isnan(b.last.resume_in_s));
}

}  // namespace
}  // namespace sleipnir::control
