// The bench (sim/bench.hpp) on a simulated clock, driven through the stack's real drivers on its
// two pseudo-terminals: drivers::GpsReceiver on a SerialPortStream (libserial) for the receiver,
// drivers::SlcanBus + drivers::AtvLink for the adapter, ECU and e-stop receiver.

#include "sleipnir/sim/bench.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <future>
#include <thread>

#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/atv_link.hpp"
#include "sleipnir/drivers/can_bus.hpp"
#include "sleipnir/drivers/gps_receiver.hpp"
#include "sleipnir/drivers/serial_port.hpp"
#include "sleipnir/drivers/slcan.hpp"
#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/navigation/route_section.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "test_data.hpp"

namespace sleipnir::sim {
namespace {

using namespace sleipnir::drivers;

const navigation::Corridor& course() {
  static const navigation::Corridor c(navigation::load_rddf((testing::project_root() / "routes/site_visit.rddf").string()));
  return c;
}

/// The host's side of the bench, as `sleipnir drive` opens it.
struct Host {
  explicit Host(Bench& bench, const core::Clock& clock) : gps_port(gps_options(bench)), gps(gps_port, clock) {
    // SlcanBus waits for the adapter's answers while it opens, so the bench steps meanwhile.
    const auto spec = bench.can_spec();
    SlcanOptions o;
    o.device = spec.substr(6, spec.find('@') - 6);
    auto opening = std::async(std::launch::async, [&] { return std::make_unique<SlcanBus>(o, clock); });
    while (opening.wait_for(std::chrono::milliseconds(1)) != std::future_status::ready) bench.step();
    can = opening.get();
    link = std::make_unique<AtvLink>(protocol, *can);
  }
  static SerialPortOptions gps_options(const Bench& bench) {
    SerialPortOptions o;
    o.device = bench.gps_device();
    o.baud = 115200;
    return o;
  }
  AtvProtocol protocol = AtvProtocol::load((testing::project_root() / "config/atv.dbc").string());
  SerialPortStream gps_port;
  GpsReceiver gps;
  std::unique_ptr<SlcanBus> can;
  std::unique_ptr<AtvLink> link;
  std::vector<ReceivedFix> fixes;
};

/// Runs bench and host in 10 ms steps of simulated time for `seconds`; the host sends a control
/// cycle every 20 ms. `each` sees every fix decoded, with the truth at that moment.
template <class Each>
void run(core::SimClock& clock, Bench& bench, Host& host, double seconds, double steer_rad, double throttle, Each each) {
  const int steps = int(std::lround(seconds / 0.01));
  for (int k = 0; k < steps; ++k) {
    if (k % 2 == 0) host.link->send_cycle({true, false}, {steer_rad}, {throttle}, {0.0});
    std::this_thread::sleep_for(std::chrono::microseconds(700));  // the pty carries the bytes
    clock.advance(0.01);
    bench.step();
    std::this_thread::sleep_for(std::chrono::microseconds(700));
    host.link->poll();
    host.fixes.clear();
    host.gps.poll(0.0, host.fixes);
    for (const auto& f : host.fixes) each(f, bench.state());
  }
}

TEST(Bench, StartsOnTheFirstWaypointAndNamesItsDevices) {
  core::SimClock clock(100.0);
  Bench bench(course(), clock);
  EXPECT_TRUE(std::filesystem::exists(bench.gps_device())) << bench.gps_device();
  EXPECT_EQ(bench.can_spec().rfind("slcan:/dev/", 0), 0u) << bench.can_spec();
  EXPECT_NE(bench.can_spec().find("@500000"), std::string::npos);
  EXPECT_NEAR(bench.state().east_m, course().waypoint_enu(0).x(), 1e-9);
  EXPECT_NEAR(bench.state().yaw_rad, course().heading_at_station_rad(0.0), 1e-9);
  EXPECT_DOUBLE_EQ(bench.time_s(), 0.0) << "the bench's time starts at the clock's now";

  const auto cfg = core::ConfigFile::parse(bench.drive_config_yaml(), "drive.yaml");
  EXPECT_EQ(cfg.section<SerialPortOptions>("gps.serial").device, bench.gps_device());
  EXPECT_EQ(cfg.section<SerialPortOptions>("gps.serial").baud, 115200);
  EXPECT_EQ(cfg.root()["can"]["bus"].as<std::string>(), bench.can_spec());
  EXPECT_EQ(cfg.root()["camera"]["source"].as<std::string>(), "none");
  EXPECT_EQ(cfg.root()["control"]["autopilot"]["perception"].as<std::string>(), "none");
}

TEST(Bench, TheStacksDriversReadTheReceiverAndDriveTheEcuThroughThePtys) {
  core::SimClock clock;
  Bench bench(course(), clock);
  Host host(bench, clock);

  // Standing (throttle 0): every fix is the start point, the e-stop says RUN, the ECU answers.
  int fixes = 0;
  double worst_m = 0.0;
  run(clock, bench, host, 1.0, 0.0, 0.0, [&](const ReceivedFix& f, const VehicleState& x) {
    ASSERT_TRUE(f.fix.latitude_deg && f.fix.longitude_deg);
    const auto p = course().to_enu(*f.fix.latitude_deg, *f.fix.longitude_deg);
    worst_m = std::max(worst_m, std::hypot(p.x() - x.east_m, p.y() - x.north_m));
    ++fixes;
  });
  EXPECT_GE(fixes, 7) << "10 Hz for 1 s";
  EXPECT_LT(worst_m, 0.05) << "a noiseless receiver at rest reports where the vehicle is";
  ASSERT_TRUE(host.link->estop());
  EXPECT_EQ(host.link->estop()->value.state, EstopState::kRun);
  ASSERT_TRUE(host.link->feedback());
  EXPECT_EQ(host.link->feedback()->value.mode, EcuMode::kActive);
  EXPECT_EQ(bench.ecu_mode(), EcuMode::kActive);
  EXPECT_LT(bench.distance_m(), 0.01);

  // Steer left and open the throttle: the ECU's steering follows and the vehicle drives off.
  const double yaw0 = bench.state().yaw_rad;
  double worst_moving_m = 0.0;
  run(clock, bench, host, 3.0, 0.2, 0.4, [&](const ReceivedFix& f, const VehicleState& x) {
    const auto p = course().to_enu(*f.fix.latitude_deg, *f.fix.longitude_deg);
    // a fix is at most one epoch plus a step old
    worst_moving_m = std::max(worst_moving_m, std::hypot(p.x() - x.east_m, p.y() - x.north_m) - 0.12 * x.speed_mps);
  });
  EXPECT_NEAR(bench.ecu().measured().steering_angle_rad, 0.2, 0.01);
  EXPECT_NEAR(host.link->feedback()->value.steering_angle_rad, 0.2, 0.01) << "the feedback crossed the pty";
  EXPECT_GT(bench.state().speed_mps, 0.5);
  EXPECT_GT(bench.distance_m(), 1.0);
  EXPECT_GT(bench.state().yaw_rad - yaw0, 0.05) << "positive steering turns left (CCW)";
  EXPECT_LT(worst_moving_m, 0.3);
  EXPECT_FALSE(bench.ecu().faults().any());

  const auto s = bench.summary();
  EXPECT_NEAR(s["time_s"].get<double>(), 4.0, 1e-6);
  EXPECT_DOUBLE_EQ(s["distance_m"].get<double>(), bench.distance_m());
  EXPECT_EQ(s["ecu"]["mode"], "ACTIVE");
  EXPECT_FALSE(s["reached_end"].get<bool>());
  EXPECT_GE(s["can"]["frames_to_bus"].get<int>(), 4 * 200 - 8) << "4 frames a cycle at 50 Hz for 4 s";
  EXPECT_GE(s["can"]["frames_to_host"].get<int>(), 4 * 100) << "feedback, wheel speed at 50 Hz; e-stop at 10 Hz";
  EXPECT_EQ(s["can"]["refused"].get<int>(), 1) << "the driver's opening C only";
  EXPECT_GE(s["gps"]["epochs_sent"].get<int>(), 39);
  EXPECT_GE(s["gps"]["host_commands_acknowledged"].get<int>(), 1) << "the driver's NCT data request";
  EXPECT_EQ(s["gps"]["bytes_unread"].get<int>(), 0);
}

TEST(Bench, AnEstopPauseDrillReachesTheHostAndStopsTheVehicle) {
  core::SimClock clock;
  BenchOptions o;
  o.faults = FaultSchedule::parse("estop_pause@2");
  Bench bench(course(), clock, o);
  Host host(bench, clock);
  run(clock, bench, host, 2.0, 0.0, 0.5, [](const ReceivedFix&, const VehicleState&) {});
  const double moving_mps = bench.state().speed_mps;
  EXPECT_GT(moving_mps, 0.5);
  run(clock, bench, host, 3.0, 0.0, 0.5, [](const ReceivedFix&, const VehicleState&) {});
  ASSERT_TRUE(host.link->estop());
  EXPECT_EQ(host.link->estop()->value.state, EstopState::kPause);
  EXPECT_EQ(bench.ecu_mode(), EcuMode::kPaused);
  EXPECT_LT(bench.state().speed_mps, 0.05) << "PAUSE brakes to a stop";
  const auto summary = bench.summary();
  EXPECT_EQ(summary["faults_injected"].get<int>(), 1);
  // The soak's stop deadline reads the speed at the onset, not a bound on it.
  ASSERT_EQ(summary["fault_onsets"].size(), 1u);
  EXPECT_EQ(summary["fault_onsets"][0]["fault"], "estop_pause@2");
  EXPECT_NEAR(summary["fault_onsets"][0]["speed_mps"].get<double>(), moving_mps, 0.05);
  EXPECT_NEAR(summary["max_step_gap_s"].get<double>(), 0.01, 1e-9) << "run() steps the bench every 10 ms";
}

// The stack's Autopilot (perception none, as drive runs on the bench) on the bench's two devices,
// both on one simulated clock: it drives the first 25 m of the shipped course to the end.
TEST(Bench, TheAutopilotCompletesAShortCourseThroughThePtys) {
  const navigation::Corridor corridor(navigation::route_section(course(), 0.0, 25.0));
  core::SimClock clock;
  Bench bench(corridor, clock);
  SerialPortStream gps(Host::gps_options(bench));
  const auto spec = bench.can_spec();
  SlcanOptions o;
  o.device = spec.substr(6, spec.find('@') - 6);
  auto opening = std::async(std::launch::async, [&] { return std::make_unique<SlcanBus>(o, clock); });
  while (opening.wait_for(std::chrono::milliseconds(1)) != std::future_status::ready) bench.step();
  const auto can = opening.get();
  const auto protocol = AtvProtocol::load((testing::project_root() / "config/atv.dbc").string());
  const navigation::SpeedProfile profile(corridor, navigation::SpeedProfileOptions{});
  control::AutopilotOptions ao;
  ao.perception = control::Perception::kNone;
  control::Autopilot autopilot(corridor, profile, protocol, *can, gps, clock, control::CameraRig{}, ao);

  const double limit_s = 3.0 * profile.time_s() + 20.0;
  for (int k = 0; bench.standing_at_end_s() < 1.0 && bench.time_s() < limit_s; ++k) {
    clock.advance(0.01);
    bench.step();
    std::this_thread::sleep_for(std::chrono::microseconds(400));  // the pty carries the bytes
    if (k % 5 == 0) autopilot.step();                            // 20 Hz control
    std::this_thread::sleep_for(std::chrono::microseconds(400));
  }
  const auto s = bench.summary();
  RecordProperty("time_s", std::to_string(s["time_s"].get<double>()));
  RecordProperty("distance_m", std::to_string(s["distance_m"].get<double>()));
  RecordProperty("max_abs_lateral_offset_m", std::to_string(s["max_abs_lateral_offset_m"].get<double>()));
  EXPECT_TRUE(s["reached_end"].get<bool>()) << s.dump(2);
  EXPECT_EQ(s["corridor_exits"].get<int>(), 0);
  EXPECT_LT(s["max_abs_lateral_offset_m"].get<double>(), 1.0);
  EXPECT_GT(s["distance_m"].get<double>(), 20.0);
  EXPECT_NEAR(s["station_m"].get<double>(), corridor.length_m(), 3.0);
  EXPECT_FALSE(bench.ecu().faults().any()) << s["ecu"].dump();
  EXPECT_TRUE(autopilot.status().follower.finished);
}

// The same in real time, as `sleipnir sim bench` and `sleipnir drive` run: the bench on its own
// thread stepping every millisecond, the Autopilot at 20 Hz, both on the steady clock; 8 m of course.
TEST(Bench, InRealTimeTheAutopilotCompletesAFewMetres) {
  const navigation::Corridor corridor(navigation::route_section(course(), 0.0, 8.0));
  core::SteadyClock clock;
  Bench bench(corridor, clock);
  std::atomic<bool> stop{false}, world_done{false};
  std::thread world([&] {  // until it has stood 0.5 s at the end
    while (!stop && bench.standing_at_end_s() < 0.5) {
      bench.step();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    world_done = true;
  });
  struct JoinOnExit {
    std::atomic<bool>& stop;
    std::thread& thread;
    ~JoinOnExit() {
      stop = true;
      if (thread.joinable()) thread.join();
    }
  } join_world{stop, world};
  {
    SerialPortStream gps(Host::gps_options(bench));
    const auto spec = bench.can_spec();
    auto can = open_can_bus(spec, clock);
    const auto protocol = AtvProtocol::load((testing::project_root() / "config/atv.dbc").string());
    const navigation::SpeedProfile profile(corridor, navigation::SpeedProfileOptions{});
    control::AutopilotOptions ao;
    ao.perception = control::Perception::kNone;
    control::Autopilot autopilot(corridor, profile, protocol, *can, gps, clock, control::CameraRig{}, ao);
    // Six seconds on a quiet machine. On a busy one a stalled cycle lets the ECU's 200 ms command
    // timeout brake and latch, and the stack resets it and drives on: slower, still done. The
    // limit is only there to end a run that never finishes.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    auto next = std::chrono::steady_clock::now();
    while (!autopilot.status().follower.finished && std::chrono::steady_clock::now() < deadline) {
      autopilot.step();
      next += std::chrono::milliseconds(50);
      std::this_thread::sleep_until(next);
    }
    EXPECT_TRUE(autopilot.status().follower.finished) << control::to_json(autopilot.supervisor().log()).dump();
    while (!world_done && std::chrono::steady_clock::now() < deadline) {  // the stack holds the vehicle at the end
      autopilot.step();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    stop = true;
    world.join();
  }
  const auto s = bench.summary();
  RecordProperty("time_s", std::to_string(s["time_s"].get<double>()));
  EXPECT_TRUE(s["reached_end"].get<bool>()) << s.dump(2);
  EXPECT_EQ(s["corridor_exits"].get<int>(), 0);
  EXPECT_GT(s["distance_m"].get<double>(), 5.0);
  EXPECT_FALSE(bench.ecu().faults().any()) << s["ecu"].dump();
  // Stalls of the bench's own thread longer than max_lag_s are skipped, not run as seconds of
  // physics at once; how many there were says how busy the machine was, not whether the code works.
  RecordProperty("lag_skips", std::to_string(s["lag_skips"].get<int>()));
}

TEST(Bench, AReceiverNobodyReadsDropsItsBytesInsteadOfStalling) {
  core::SimClock clock;
  Bench bench(course(), clock);
  // 120 s of epochs into a pty no one reads: a write that waited for a reader would wait for
  // ever, and ctest's timeout would fail the test (no wall-clock bound that a busy machine breaks).
  for (int k = 0; k < 1200; ++k) {
    clock.advance(0.1);
    bench.step();
  }
  EXPECT_GT(bench.counters().gps_bytes_unread, 0u);
  EXPECT_GT(bench.counters().gps_bytes_sent, 0u);
}

}  // namespace
}  // namespace sleipnir::sim
