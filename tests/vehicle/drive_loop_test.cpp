#include "sleipnir/vehicle/drive_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <unistd.h>
#include <vector>

#include "sleipnir/core/clock.hpp"
#include "fake_can_socket.hpp"
#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/drivers/socketcan.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/navigation/route_section.hpp"
#include "sleipnir/record/replay.hpp"
#include "sleipnir/sim/vehicle_world.hpp"
#include "test_data.hpp"

// The vehicle's control loop on a simulated clock: the world side (plant, ECU, e-stop, receiver)
// is sim::VehicleWorld on an in-memory bus and serial line, exactly as the stack meets a vehicle;
// the loop runs its real rules (finish, operator stop, DISABLE, stop timeout) cycle by cycle.

namespace sleipnir::vehicle {
namespace {

namespace fs = std::filesystem;

navigation::Corridor first_leg(double distance_m) {
  const navigation::Corridor full(
      navigation::load_rddf((sleipnir::testing::project_root() / "routes/site_visit.rddf").string()));
  // Through the RDDF text, as a log keeps it, so that a replay drives the very same corridor.
  const auto section = navigation::route_section(full, 0.0, distance_m);
  return navigation::Corridor(navigation::parse_rddf(navigation::format_rddf(section), "first leg"));
}

struct LoopOptions {
  double distance_m = 30.0;
  std::string faults{};      // the world's fault schedule (sim/faults.hpp)
  bool with_world = true;    // false: nothing answers on the bus (no ECU, no receiver)
  bool with_camera = false;  // a camera mailbox (perception none: frames are only counted)
  record::LogWriter* log = nullptr;
  bool socketcan = false;    // the computer on a SocketCanBus over a stand-in socket layer, bridged to the bus
};

// The vehicle in memory and the loop driving it, lock-step: physics at 200 Hz, the loop at 20 Hz.
class DrivenVehicle {
 public:
  explicit DrivenVehicle(const LoopOptions& o = {})
      : corridor_(first_leg(o.distance_m)),
        profile_(corridor_, {}),
        protocol_(drivers::AtvProtocol::load()),
        bus_(clock_),
        computer_(bus_.attach("computer")),
        gps_("drive-loop-test-gps") {
    if (o.with_world) {
      sim::VehicleWorldOptions w;
      w.faults = sim::FaultSchedule::parse(o.faults, "faults");
      world_.emplace(corridor_, bus_, protocol_, w);
    }
    auto options = control::lock_step({});
    options.perception = control::Perception::kNone;
    drivers::CanBus* can = computer_.get();
    if (o.socketcan) {
      socket_ = std::make_unique<testing::FakeCanSocket>(computer_.get());
      socketcan_ = std::make_unique<drivers::SocketCanBus>("can0", clock_, *socket_);
      can = socketcan_.get();
    }
    loop_ = std::make_unique<DriveLoop>(corridor_, profile_, protocol_, *can, gps_, clock_, control::CameraRig{},
                                        options, DriveOptions{}, o.with_camera ? &mailbox_ : nullptr, o.log);
    loop_->on_message([this](const std::string& line) { messages_.push_back(line); });
  }

  /// Runs until the loop ends or `seconds` of simulated time pass; `at` is called before each cycle.
  void run(double seconds, const std::function<void(double t_s)>& at = {}) {
    constexpr long long kDtUs = 5000;  // 5 ms physics
    const double end_s = clock_.now_s() + seconds;
    while (loop_->running() && clock_.now_s() < end_s) {
      const double t = clock_.now_s();
      if (world_) {
        const auto bytes = world_->step_inputs(t, t, step_ % 20 == 0);
        if (!bytes.empty()) gps_.push(bytes);
        const auto host = gps_.take_written();
        if (!host.empty()) world_->receive_from_host(host);
      }
      if (step_ % 10 == 0) {
        if (at) at(t);
        loop_->step();
      }
      if (world_) world_->step_plant(double(kDtUs) / 1e6);
      ++step_;
      clock_.set(double(step_ * kDtUs) / 1e6);
    }
  }

  DriveLoop& loop() { return *loop_; }
  FrameMailbox& mailbox() { return mailbox_; }
  testing::FakeCanSocket& socket() { return *socket_; }
  const sim::VehicleWorld& world() const { return *world_; }
  const std::vector<std::string>& messages() const { return messages_; }
  const navigation::Corridor& corridor() const { return corridor_; }
  double now_s() const { return clock_.now_s(); }

 private:
  core::SimClock clock_;
  navigation::Corridor corridor_;
  navigation::SpeedProfile profile_;
  drivers::AtvProtocol protocol_;
  drivers::MemoryCanNetwork bus_;
  std::unique_ptr<drivers::MemoryCanNode> computer_;
  std::unique_ptr<testing::FakeCanSocket> socket_;
  std::unique_ptr<drivers::SocketCanBus> socketcan_;
  drivers::MemoryStream gps_;
  std::optional<sim::VehicleWorld> world_;
  FrameMailbox mailbox_;
  std::unique_ptr<DriveLoop> loop_;
  std::vector<std::string> messages_;
  long long step_ = 0;
};

bool logged_cause(const DriveLoop& loop, control::SupervisorCause cause) {
  const auto& log = loop.autopilot().supervisor().log();
  return std::any_of(log.begin(), log.end(), [&](const control::SupervisorEvent& e) { return e.cause == cause; });
}

TEST(DriveLoop, CompletesTheCourseAndEndsStandingAtItsEnd) {
  DrivenVehicle v;
  v.run(60.0);
  const auto& loop = v.loop();
  ASSERT_FALSE(loop.running()) << "still running after 60 s; " << loop.status_line();
  EXPECT_TRUE(loop.completed());
  EXPECT_EQ(loop.end_reason(), "route complete");
  EXPECT_LT(std::abs(v.world().state().speed_mps), 0.05);
  const auto q = v.corridor().query({v.world().state().east_m, v.world().state().north_m});
  EXPECT_GT(q.station_m, v.corridor().length_m() - 3.0);
  EXPECT_TRUE(q.inside);
  // One cycle per 50 ms, each one recorded with a pose once the GPS gave one.
  EXPECT_NEAR(double(loop.cycles().size()), v.now_s() * 20.0, 2.0);
  EXPECT_TRUE(loop.cycles().back().pose.has_value());
  EXPECT_EQ(loop.summary()["completed"], true);
}

double first_event(const DriveLoop& loop, control::SupervisorCause cause, control::SupervisorState to, double after_s = 0.0) {
  for (const auto& e : loop.autopilot().supervisor().log())
    if (e.cause == cause && e.to == to && e.t_s >= after_s) return e.t_s;
  return -1.0;
}

TEST(DriveLoop, OnSocketCanABusOffStopsTheVehicleAtOnceAndARestartLetsItFinish) {
  // The vehicle on SocketCAN, through SocketCanBus's own code over a stand-in for the kernel's
  // socket layer (no vcan here). At 8 s the controller goes bus-off: the error frame reaches the
  // supervisor in the next cycle, which stops the vehicle without waiting for the feedback's
  // deadline; nothing reaches the ECU, whose command timeout brakes. At 11 s the controller
  // restarts: the ECU's latched fault is reset over the bus and the run completes.
  DrivenVehicle v({.distance_m = 60.0, .socketcan = true});
  double off_s = -1.0, speed_at_off = 0.0, stood_s = -1.0;
  bool restarted = false;
  v.run(90.0, [&](double t) {
    if (off_s >= 0.0 && stood_s < 0.0 && std::abs(v.world().state().speed_mps) <= 0.1) stood_s = t;
    if (t >= 8.0 && off_s < 0.0) {
      off_s = t;
      speed_at_off = v.world().state().speed_mps;
      v.socket().deliver_error(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING);  // the warning that comes before
      v.socket().go_bus_off();
    }
    if (t >= 11.0 && !restarted) {
      restarted = true;
      v.socket().restart();
    }
  });
  const auto& loop = v.loop();
  ASSERT_GT(speed_at_off, 2.0) << "the bus went off while driving";
  const double stop_s = first_event(loop, control::SupervisorCause::kCanBusOff, control::SupervisorState::kStopping);
  ASSERT_GE(stop_s, off_s) << loop.summary()["supervisor_log"].dump();
  EXPECT_LE(stop_s - off_s, 0.05 + 1e-9) << "the cycle that read the error frame; the feedback deadline is 0.2 s";
  EXPECT_GE(loop.summary()["can_error_frames"].get<int>(), 3) << "warning, bus-off, restarted";
  // Standing within the stop's deadline from that speed (the ECU's own timeout braked it).
  ASSERT_GT(stood_s, off_s);
  EXPECT_LE(stood_s - off_s, 0.05 + control::stop_duration_limit_s({}, speed_at_off));
  EXPECT_TRUE(loop.completed()) << loop.end_reason() << "; " << loop.summary()["supervisor_log"].dump();
  const auto log = loop.summary()["supervisor_log"];
  bool resumed = false;
  for (const auto& e : log) resumed = resumed || (e["to"] == "running" && e["t_s"].get<double>() > 11.0);
  EXPECT_TRUE(resumed) << log.dump();
  EXPECT_FALSE(loop.summary()["can_bus_off"].get<bool>());
}

TEST(DriveLoop, OperatorStopBringsTheVehicleToAControlledStopAndEndsTheRun) {
  DrivenVehicle v({.distance_m = 120.0});
  double requested_s = -1.0, speed_at_request = 0.0;
  v.run(60.0, [&](double t) {
    if (t >= 8.0 && requested_s < 0.0) {
      requested_s = t;
      speed_at_request = v.world().state().speed_mps;
      v.loop().request_stop("interrupted (SIGINT)");
    }
  });
  const auto& loop = v.loop();
  ASSERT_FALSE(loop.running());
  EXPECT_FALSE(loop.completed());
  EXPECT_EQ(loop.end_reason(), "interrupted (SIGINT)");
  EXPECT_GT(speed_at_request, 2.0) << "the stop should come while driving";
  EXPECT_LT(std::abs(v.world().state().speed_mps), 0.05) << "the run ends with the vehicle standing";
  EXPECT_TRUE(logged_cause(loop, control::SupervisorCause::kOperatorStop));
  EXPECT_EQ(loop.autopilot().status().supervisor.state, control::SupervisorState::kStopped);
  // Within the supervisor's stop duration for that speed, plus the cycle that sees it standing.
  EXPECT_LE(v.now_s() - requested_s, control::stop_duration_limit_s({}, speed_at_request) + 0.1);
  EXPECT_NE(std::find(v.messages().begin(), v.messages().end(), "drive: interrupted (SIGINT): stopping"), v.messages().end());
}

TEST(DriveLoop, DurationAsksForTheSameControlledStop) {
  DrivenVehicle v({.distance_m = 120.0});
  v.loop().stop_at(6.0);
  v.run(60.0);
  ASSERT_FALSE(v.loop().running());
  EXPECT_FALSE(v.loop().completed());
  EXPECT_EQ(v.loop().end_reason(), "--duration 6 s reached");
  EXPECT_LT(std::abs(v.world().state().speed_mps), 0.05);
  EXPECT_GT(v.now_s(), 6.0);
}

TEST(DriveLoop, EstopDisableEndsTheRunOnceTheVehicleHasStoodForGood) {
  DrivenVehicle v({.distance_m = 120.0, .faults = "estop_disable@7"});
  v.run(60.0);
  const auto& loop = v.loop();
  ASSERT_FALSE(loop.running());
  EXPECT_FALSE(loop.completed());
  EXPECT_EQ(loop.end_reason().rfind("stopped for good: ", 0), 0u) << loop.end_reason();
  EXPECT_EQ(loop.autopilot().status().supervisor.state, control::SupervisorState::kDisabled);
  EXPECT_LT(std::abs(v.world().state().speed_mps), 0.05);
  // It stood DriveOptions::stood_for_good_s (2 s) before the run ended, and no more than a cycle longer.
  EXPECT_GT(v.now_s(), 7.0 + DriveOptions{}.stood_for_good_s);
}

TEST(DriveLoop, AStopThatNeverEndsStandingTimesOut) {
  // Nothing answers on the bus: no wheel speed arrives, so the vehicle never counts as standing.
  DrivenVehicle v({.with_world = false});
  v.run(3.0);
  ASSERT_TRUE(v.loop().running());
  v.loop().request_stop("terminated (SIGTERM)");
  const double requested_s = v.now_s();
  v.run(60.0);
  ASSERT_FALSE(v.loop().running());
  EXPECT_EQ(v.loop().end_reason(), "terminated (SIGTERM); still moving 15 s after the stop request");
  EXPECT_NEAR(v.now_s() - requested_s, DriveOptions{}.stop_timeout_s, 0.1);
}

TEST(DriveLoop, AbortEndsTheRunAtOnce) {
  DrivenVehicle v({.distance_m = 120.0});
  v.run(5.0);
  const auto cycles = v.loop().cycles().size();
  v.loop().abort("interrupted twice: exit without waiting for the stop");
  EXPECT_FALSE(v.loop().step());
  EXPECT_EQ(v.loop().cycles().size(), cycles);
  EXPECT_EQ(v.loop().end_reason(), "interrupted twice: exit without waiting for the stop");
}

TEST(DriveLoop, StatusLineEverySecondSaysWhereTheVehicleIsAndWhy) {
  DrivenVehicle v({.distance_m = 120.0});
  v.run(10.0);
  std::vector<std::string> status;
  for (const auto& m : v.messages())
    if (m.rfind("drive ", 0) == 0) status.push_back(m);
  ASSERT_GE(status.size(), 10u);
  EXPECT_LE(status.size(), 11u);
  const auto& last = status.back();
  EXPECT_NE(last.find("station"), std::string::npos) << last;
  EXPECT_NE(last.find("e-stop RUN"), std::string::npos) << last;
  EXPECT_NE(last.find("| running"), std::string::npos) << last;
  EXPECT_EQ(last.find('\n'), std::string::npos);
}

TEST(FrameMailbox, HandsOverTheNewestFrameAndCountsTheOnesItDropped) {
  FrameMailbox box;
  EXPECT_FALSE(box.take().has_value());
  control::FrameResult a, b;
  a.t_s = 1.0;
  b.t_s = 1.1;
  box.put(a);
  box.put(b);
  const auto got = box.take();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->t_s, 1.1);
  EXPECT_FALSE(box.take().has_value()) << "a frame is taken once";
  box.capture_failed("device:0 frame 3: timeout");
  box.end("device:0: no more frames");
  box.end("a second reason is not kept");
  const auto c = box.counts();
  EXPECT_EQ(c.captured, 2u);
  EXPECT_EQ(c.dropped, 1u);
  EXPECT_EQ(c.errors, 1u);
  EXPECT_EQ(c.last_error, "device:0 frame 3: timeout");
  EXPECT_EQ(c.ended, "device:0: no more frames");
}

TEST(DriveLoop, TakesEachCameraFrameOnceAndSaysOnceWhenTheCameraStops) {
  DrivenVehicle v({.distance_m = 120.0, .with_camera = true});
  int put = 0;
  v.run(3.0, [&](double t) {
    if (std::fmod(t + 1e-9, 0.1) < 0.05) {  // a frame every other cycle (10 Hz)
      control::FrameResult f;
      f.t_s = t - (put % 2 ? 0.04 : 0.02);  // captured 20 or 40 ms before the cycle that takes it
      v.mailbox().put(f);
      ++put;
    }
    if (t >= 2.0) v.mailbox().end("folder:frames: no more frames");
  });
  EXPECT_EQ(v.loop().frames_used(), std::uint64_t(put));
  // How old each frame was when its cycle used it: the mean and the worst.
  EXPECT_NEAR(v.loop().summary()["frame_age_ms_mean"].get<double>(), 30.0, 0.5);
  EXPECT_NEAR(v.loop().summary()["frame_age_ms_max"].get<double>(), 40.0, 1e-6);
  const auto n = std::count(v.messages().begin(), v.messages().end(), "drive: camera stopped: folder:frames: no more frames");
  EXPECT_EQ(n, 1);
  EXPECT_EQ(v.loop().summary()["camera_stopped"], "folder:frames: no more frames");
}

TEST(DriveLoop, ALockStepRecordingReplaysToTheSameCommands) {
  const fs::path dir = fs::temp_directory_path() / ("sleipnir-drive-loop-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto corridor = first_leg(30.0);
  {
    record::LogWriter log(dir,
                          record::LogManifest::for_run("simulation", "control:\n  autopilot:\n    perception: none\n", {}, "pair"),
                          navigation::format_rddf(corridor.route()));
    DrivenVehicle v({.log = &log});
    v.run(60.0);
    ASSERT_TRUE(v.loop().completed());
    log.finish();
  }
  const auto log = record::Log::read(dir);
  ASSERT_GT(log.cycles.size(), 100u);
  auto options = control::AutopilotOptions{};
  options.perception = control::Perception::kNone;
  const navigation::Corridor replayed(navigation::load_rddf((dir / "route.rddf").string()));
  const navigation::SpeedProfile profile(replayed, {});
  const auto r = record::replay_log(log, replayed, profile, options);
  EXPECT_TRUE(r.identical()) << r.command_mismatches << " commands and " << r.sent_mismatches << " frames differ";
  EXPECT_EQ(r.cycles.size(), log.cycles.size());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sleipnir::vehicle
