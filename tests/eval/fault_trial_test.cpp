// Injected faults in site-visit trials, the whole stack in the loop: each answered with a
// controlled stop within its deadline, and recovery when the input returns (sim/faults.hpp,
// sim/fault_response.hpp, eval/site_visit.hpp).

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sleipnir/eval/site_visit.hpp"
#include "sleipnir/eval/trial_report.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/report/fault_timeline.hpp"
#include "test_data.hpp"

namespace sleipnir::eval {
namespace {

using namespace sleipnir::sim;

// ---- faults in site-visit trials: the whole stack in the loop ----

navigation::Corridor course() {
  return navigation::Corridor(navigation::load_rddf((sleipnir::testing::project_root() / "routes/site_visit.rddf").string()));
}

SiteVisitResult trial(const std::string& spec, double time_limit_s, control::Perception perception = control::Perception::kNone) {
  static const auto c = course();
  static const navigation::SpeedProfile profile(c, {});
  SiteVisitOptions o;
  o.camera_scale = 0.25;
  o.raw_frame.enabled = false;  // the ideal views: no chessboard is found at 320 x 256
  o.camera_rate_hz = 5.0;
  o.autopilot.perception = perception;
  o.time_limit_s = time_limit_s;
  o.faults = FaultSchedule::parse(spec);
  return run_site_visit(c, profile, {}, o, 3);
}

std::string describe(const SiteVisitResult& r) {
  std::string s = r.summary.to_json()["faults"].dump() + "\nsupervisor:";
  for (const auto& e : r.summary.supervisor_log) {
    s += "\n  " + std::to_string(e.t_s) + " " + control::to_string(e.from) + " -> " + control::to_string(e.to) + ": " + e.reason;
  }
  return s;
}

struct TrialCase {
  const char* name;
  const char* spec;
  double time_limit_s;
  bool recovery;  // expected to drive on once the input returns
};

void PrintTo(const TrialCase& c, std::ostream* os) { *os << c.spec; }

class FaultTrial : public ::testing::TestWithParam<TrialCase> {};

// Every fault type, injected while driving at speed: a stop command within the detection
// deadline, standing within the stop deadline, no collision or corridor exit, and driving again
// once the input returns (never after DISABLE).
TEST_P(FaultTrial, ControlledStopWithinTheDeadlineAndRecovery) {
  const auto& c = GetParam();
  const auto r = trial(c.spec, c.time_limit_s);
  const auto& s = r.summary;
  ASSERT_FALSE(s.faults.empty());
  const auto& f = s.faults.front();
  SCOPED_TRACE(describe(r));
  ASSERT_TRUE(f.injected);
  EXPECT_GT(f.speed_at_fault_mps, 3.0) << "the fault should come while driving";
  EXPECT_TRUE(f.stop_expected);
  ASSERT_TRUE(f.stop_command_after_s.has_value());
  EXPECT_LE(*f.stop_command_after_s, f.detection_deadline_s + 1e-6);
  if (f.fault.type == FaultType::kGpsJump) {
    EXPECT_LE(*f.stop_command_after_s, 0.1 + 0.05 + 1e-6) << "the first fix off the track (10 Hz) is the jump";
  }
  ASSERT_TRUE(f.stopped_after_s.has_value());
  EXPECT_LE(*f.stopped_after_s, f.stop_deadline_s + 1e-6);
  EXPECT_TRUE(f.stopped_in_time());
  // A controlled stop: it stood within the stop ramp's distance plus the reaction distance.
  const double v = f.speed_at_fault_mps;
  EXPECT_LE(f.distance_after_fault_m, v * f.detection_deadline_s + v * v / (2.0 * 2.0) + v * 0.5);
  EXPECT_EQ(f.recovery_expected, c.recovery);
  EXPECT_EQ(f.recovered(), c.recovery);
  EXPECT_TRUE(f.ok());
  for (const auto& g : s.faults) EXPECT_TRUE(g.ok()) << g.to_json().dump();
  EXPECT_EQ(s.collisions, 0);
  EXPECT_EQ(s.route.corridor_exits, 0);
  if (c.recovery) {
    EXPECT_LT(*f.recovered_after_s, 4.0);
    // It drove on well past the place it stood.
    double stood_station_m = 0.0;
    for (const auto& p : r.track) {
      if (p.truth.t_s <= f.fault.at_s + *f.stopped_after_s) stood_station_m = p.truth.station_m;
    }
    EXPECT_GT(r.track.back().truth.station_m - stood_station_m, 5.0);
  } else {
    EXPECT_TRUE(s.stopped_for_good);
    EXPECT_TRUE(s.succeeded()) << s.route.stop_reason;
    // After standing it never moved again.
    for (const auto& p : r.track) {
      if (p.truth.t_s > f.fault.at_s + *f.stopped_after_s) {
        EXPECT_LT(p.truth.speed_mps, 0.1) << p.truth.t_s;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    EveryType, FaultTrial,
    ::testing::Values(TrialCase{"gps_dropout", "gps_dropout@8+2", 16.0, true},
                      TrialCase{"gps_no_fix", "gps_no_fix@8+2", 16.0, true},
                      TrialCase{"gps_jump", "gps_jump@8+2:10", 18.0, true},
                      TrialCase{"can_loss", "can_loss@8+1", 16.0, true},
                      TrialCase{"can_delay", "can_delay@8+1:0.5", 16.0, true},
                      TrialCase{"ecu_fault", "ecu_fault@8+1", 16.0, true},
                      TrialCase{"estop_pause_run", "estop_pause@8,estop_run@11", 18.0, true},
                      TrialCase{"estop_disable", "estop_disable@8", 60.0, false}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(FaultRun, AFaultShorterThanItsDeadlineIsRiddenThrough) {
  const auto r = trial("gps_dropout@8+0.3,can_delay@10+1:0.1", 14.0);
  SCOPED_TRACE(describe(r));
  for (const auto& f : r.summary.faults) {
    EXPECT_FALSE(f.stop_expected);
    EXPECT_FALSE(f.stop_command_after_s.has_value()) << f.fault.to_string();
    EXPECT_TRUE(f.ok());
  }
  EXPECT_GT(r.summary.route.distance_m, 35.0);
}

TEST(FaultRun, AFaultWithoutEndStopsForGoodAndTheTrialEnds) {
  const auto r = trial("gps_dropout@8", 60.0);
  SCOPED_TRACE(describe(r));
  const auto& f = r.summary.faults.front();
  EXPECT_TRUE(f.stopped_in_time());
  EXPECT_FALSE(f.recovery_expected);
  EXPECT_FALSE(f.recovered());
  EXPECT_TRUE(r.summary.stopped_for_good);
  EXPECT_LT(r.summary.route.time_s, 20.0);  // ended once it stood, not at the time limit
  EXPECT_NE(r.summary.route.stop_reason.find("no GPS fix"), std::string::npos) << r.summary.route.stop_reason;
}

TEST(FaultRun, WithoutACameraCameraFaultsChangeNothing) {
  const auto r = trial("camera_black@8+2", 14.0, control::Perception::kNone);
  const auto& f = r.summary.faults.front();
  EXPECT_FALSE(f.stop_expected);
  EXPECT_FALSE(f.stop_command_after_s.has_value());
  EXPECT_TRUE(f.ok());
}

TEST(FaultRun, SummaryListsEachFaultAndTheSupervisorLog) {
  const auto r = trial("estop_pause@8,estop_run@11", 16.0);
  const auto j = r.summary.to_json();
  ASSERT_EQ(j["faults"].size(), 2u);
  const auto& p = j["faults"][0];
  EXPECT_EQ(p["type"], "estop_pause");
  EXPECT_EQ(p["spec"], "estop_pause@8");
  for (const char* key : {"at_s", "stop_command_after_s", "detection_deadline_s", "stopped_after_s", "stop_deadline_s",
                          "stopped_in_time", "distance_after_fault_m", "recovered", "recovered_after_s", "ok"}) {
    EXPECT_TRUE(p.contains(key)) << key;
  }
  EXPECT_TRUE(j["faults_ok"].get<bool>());
  bool paused = false;
  for (const auto& e : j["supervisor_log"]) paused = paused || (e["cause"] == "estop_pause" && e["reason"] == "e-stop PAUSE");
  EXPECT_TRUE(paused) << j["supervisor_log"].dump();
}

TEST(FaultRun, PictureShowsTheFaultWindowsAndTheSupervisorStates) {
  const auto r = trial("gps_dropout@8+2", 16.0);
  const cv::Mat img = report::plot_fault_timeline(fault_timeline(r), 1400);
  ASSERT_EQ(img.cols, 1400);
  ASSERT_EQ(img.type(), CV_8UC3);
  // Inside the dropout's window (8 to 10 s of 16 s, plot from x 70 to 1380) near the top: the GPS band's colour.
  const int x = 70 + int((1380 - 70) * 9.3 / r.summary.route.time_s);
  EXPECT_EQ(img.at<cv::Vec3b>(100, x), cv::Vec3b(235, 200, 160));
  // Outside it, white.
  EXPECT_EQ(img.at<cv::Vec3b>(100, 70 + int((1380 - 70) * 5.3 / r.summary.route.time_s)), cv::Vec3b(255, 255, 255));
}

// With the dense matcher in the loop the camera is watched: a frozen, black or missing camera
// stops the vehicle within the camera deadline and the supervisor resumes once frames return.
// (With perception in the loop the vehicle does not yet leave the start, issue 7, so this checks
// the supervisor's stop and resume; the stop from speed is checked with the other inputs above.)
TEST(FaultRun, CameraFaultsWithTheCameraInTheLoop) {
  const auto r = trial("camera_frozen@2+1,camera_black@4.5+1,camera_dropped@7+1", 9.5, control::Perception::kDense);
  SCOPED_TRACE(describe(r));
  ASSERT_EQ(r.summary.faults.size(), 3u);
  EXPECT_GT(r.summary.frames, 30);
  for (const auto& f : r.summary.faults) {
    EXPECT_TRUE(f.stop_expected);
    ASSERT_TRUE(f.stop_command_after_s.has_value()) << f.fault.to_string();
    EXPECT_LE(*f.stop_command_after_s, f.detection_deadline_s + 1e-6) << f.fault.to_string();
    EXPECT_GT(*f.stop_command_after_s, 0.2) << "not before the camera's frames went bad";
    // The supervisor stopped for the camera, and was running again within recover_s (+ a frame) of its return.
    bool camera_stop = false, resumed = false;
    for (const auto& e : r.summary.supervisor_log) {
      if (e.t_s >= f.fault.at_s && e.t_s <= f.fault.end_s() && e.cause == control::SupervisorCause::kCameraTimeout) camera_stop = true;
      if (e.t_s >= f.fault.end_s() && e.t_s <= f.fault.end_s() + 1.3 && e.to == control::SupervisorState::kRunning) resumed = true;
    }
    EXPECT_TRUE(camera_stop) << f.fault.to_string();
    EXPECT_TRUE(resumed) << f.fault.to_string();
  }
  EXPECT_EQ(r.summary.collisions, 0);
}

}  // namespace
}  // namespace sleipnir::eval
