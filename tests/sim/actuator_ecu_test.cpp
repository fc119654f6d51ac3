#include "sleipnir/sim/actuator_ecu.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>

#include "sleipnir/core/error.hpp"
#include "sleipnir/drivers/can_options.hpp"
#include "sleipnir/drivers/memory_can_bus.hpp"
#include "test_data.hpp"

namespace sleipnir::sim {
namespace {

using namespace sleipnir::drivers;

const AtvProtocol& protocol() {
  static const AtvProtocol p = AtvProtocol::load((testing::project_root() / "config/atv.dbc").string());
  return p;
}

/// The ECU on an in-memory bus with a computer (commands + heartbeat every 20 ms) and an e-stop
/// receiver (every 100 ms), stepped at 1 kHz on a simulated clock.
struct Rig {
  core::SimClock clock;
  MemoryCanNetwork net{clock};
  std::unique_ptr<MemoryCanNode> ecu_node = net.attach("ecu");
  std::unique_ptr<MemoryCanNode> computer = net.attach("computer");
  std::unique_ptr<MemoryCanNode> estop_node = net.attach("estop");
  ActuatorEcu ecu{protocol(), *ecu_node};

  Rig() = default;
  explicit Rig(const ActuatorEcuOptions& o) : ecu{protocol(), *ecu_node, o} {}
  AtvCommandEncoder computer_enc{protocol()};
  AtvCommandEncoder estop_enc{protocol()};

  bool send_steering = true, send_throttle = true, send_brake = true, send_heartbeat = true, send_estop = true;
  SteeringCommand steering{0.0};
  ThrottleCommand throttle{0.0};
  BrakeCommand brake{0.0};
  Heartbeat heartbeat{true, false};
  EstopState estop = EstopState::kRun;
  long tick_ms = 0;
  std::vector<ActuatorFeedback> feedback;
  std::vector<WheelSpeed> wheels;
  std::vector<double> feedback_times_s;
  std::vector<double> last_steering_sent_s, last_heartbeat_sent_s, last_throttle_sent_s, last_estop_sent_s;

  double now() const { return double(tick_ms) * 1e-3; }

  void send(const AtvMessage& m, AtvCommandEncoder& enc, MemoryCanNode& node) {
    CanFrame f;
    ASSERT_TRUE(enc.encode(m, f));
    node.send(f);
  }

  void tick() {
    clock.set(now());
    if (tick_ms % 20 == 0) {
      if (send_heartbeat) {
        send(heartbeat, computer_enc, *computer);
        last_heartbeat_sent_s.push_back(now());
      }
      if (send_steering) {
        send(steering, computer_enc, *computer);
        last_steering_sent_s.push_back(now());
      }
      if (send_throttle) {
        send(throttle, computer_enc, *computer);
        last_throttle_sent_s.push_back(now());
      }
      if (send_brake) send(brake, computer_enc, *computer);
    }
    if (tick_ms % 100 == 0 && send_estop) {
      send(EstopStatus{estop}, estop_enc, *estop_node);
      last_estop_sent_s.push_back(now());
    }
    ecu.step(now());
    CanFrame f;
    while (computer->receive(f, 0.0) == CanStatus::kOk) {
      const auto d = protocol().decode(f);
      if (d.status == AtvStatus::kOk && std::holds_alternative<ActuatorFeedback>(d.message)) {
        feedback.push_back(std::get<ActuatorFeedback>(d.message));
        feedback_times_s.push_back(f.timestamp_s);
      }
      if (d.status == AtvStatus::kOk && std::holds_alternative<WheelSpeed>(d.message)) wheels.push_back(std::get<WheelSpeed>(d.message));
    }
    ++tick_ms;
  }
  void run_for(double s) {
    const long end = tick_ms + std::lround(s * 1000.0);
    while (tick_ms < end) tick();
  }
  /// Runs until `done` holds (checked after each step); returns the step's time or NaN.
  double run_until(const std::function<bool()>& done, double max_s) {
    const long end = tick_ms + std::lround(max_s * 1000.0);
    while (tick_ms < end) {
      const double t = now();
      tick();
      if (done()) return t;
    }
    return std::nan("");
  }
  /// Drives: autonomy on, RUN, 0.4 m/s-ish throttle, for a second.
  void drive() {
    throttle.throttle = 0.3;
    steering.angle_rad = 0.2;
    run_for(1.0);
    ASSERT_EQ(ecu.mode(), EcuMode::kActive);
    ASSERT_NEAR(ecu.measured().throttle, 0.3, 1e-3);
  }
  /// The brake at `fraction` or more and the throttle back to idle (within 2 % of travel).
  bool braking(double fraction) const { return ecu.measured().brake >= fraction && ecu.measured().throttle <= 0.02; }
};

TEST(ActuatorEcu, FollowsCommandsThroughItsDynamicsAndReportsAt50Hz) {
  Rig rig;
  rig.steering.angle_rad = 0.3;
  rig.throttle.throttle = 0.5;
  rig.run_for(0.1);  // standby -> active on the first heartbeat with the e-stop at RUN
  EXPECT_EQ(rig.ecu.mode(), EcuMode::kActive);
  rig.run_for(0.9);
  EXPECT_NEAR(rig.ecu.measured().steering_angle_rad, 0.3, 1e-3);
  EXPECT_NEAR(rig.ecu.measured().throttle, 0.5, 1e-3);
  EXPECT_NEAR(rig.ecu.measured().brake, 0.0, 1e-3);
  // The steering motor is rate limited: 0.3 rad at 1.2 rad/s takes at least 0.25 s.
  Rig slow;
  slow.steering.angle_rad = 0.3;
  const double t = slow.run_until([&] { return slow.ecu.measured().steering_angle_rad >= 0.15; }, 1.0);
  EXPECT_GE(t, 0.125);
  EXPECT_LT(t, 0.25);
  // 50 Hz feedback: 50 frames a second, 20 ms apart on the simulated clock.
  ASSERT_GE(rig.feedback.size(), 49u);
  EXPECT_LE(rig.feedback.size(), 51u);
  for (std::size_t i = 1; i < rig.feedback_times_s.size(); ++i) {
    EXPECT_NEAR(rig.feedback_times_s[i] - rig.feedback_times_s[i - 1], 0.020, 1e-9);
  }
  EXPECT_NEAR(rig.feedback.back().steering_angle_rad, 0.3, 1e-3);
  EXPECT_EQ(rig.feedback.back().mode, EcuMode::kActive);
}

TEST(ActuatorEcu, StaysInStandbyHoldingTheBrakeUntilAsked) {
  Rig rig;
  rig.heartbeat.autonomy_request = false;
  rig.throttle.throttle = 0.8;
  rig.run_for(0.5);
  EXPECT_EQ(rig.ecu.mode(), EcuMode::kStandby);
  EXPECT_NEAR(rig.ecu.measured().throttle, 0.0, 1e-9);
  EXPECT_NEAR(rig.ecu.measured().brake, rig.ecu.options().hold_brake, 1e-6);
  EXPECT_FALSE(rig.ecu.faults().any()) << "commands are not required while not driving";
}

// The fail-safe cases: each starts from driving, injects one fault, and measures on the
// simulated clock the time from the fault (the moment the rule is broken) to the ECU noticing
// and to 90 % of the fault brake with the throttle closed.
struct FailSafeCase {
  const char* name;
  std::function<void(Rig&)> inject;
  std::function<bool(const EcuFaults&)> reported;
  // The moment the rule is broken: a deadline passing (last good message + timeout), or the
  // bad frame's arrival (the injection) when empty.
  std::function<double(const Rig&)> fault_time_s;
};

class ActuatorEcuFailSafe : public ::testing::TestWithParam<FailSafeCase> {};

TEST_P(ActuatorEcuFailSafe, CutsThrottleBrakesAndReports) {
  const auto& c = GetParam();
  Rig rig;
  rig.drive();
  const double inject_s = rig.now();
  c.inject(rig);
  const double detect_s = rig.run_until([&] { return c.reported(rig.ecu.faults()); }, 2.0);
  ASSERT_FALSE(std::isnan(detect_s)) << "fault never reported";
  const double fault_s = c.fault_time_s ? c.fault_time_s(rig) : inject_s;
  // Detected on the first 1 ms step after the rule is broken.
  EXPECT_GE(detect_s - fault_s, 0.0);
  EXPECT_LE(detect_s - fault_s, 0.001 + 1e-9);
  EXPECT_EQ(rig.ecu.mode(), EcuMode::kFault);
  const double fault_brake = rig.ecu.options().fault_brake;
  const double brake_s = rig.run_until([&] { return rig.braking(0.9 * fault_brake); }, 2.0);
  ASSERT_FALSE(std::isnan(brake_s)) << "never braked";
  // Brake from 0 to 90 % with the throttle closed: the brake's rate limit (6/s) makes it at
  // least 0.15 s; the throttle's time constant (50 ms) from 0.3 to 0.02 makes it about 0.2 s.
  EXPECT_GE(brake_s - detect_s, 0.14);
  EXPECT_LE(brake_s - detect_s, 0.25);
  rig.run_for(0.1);
  ASSERT_FALSE(rig.feedback.empty());
  EXPECT_TRUE(c.reported(rig.feedback.back().faults)) << "the fault is in the feedback frame";
  EXPECT_EQ(rig.feedback.back().mode, EcuMode::kFault);
  RecordProperty("fault_to_detect_ms", std::to_string(std::lround((detect_s - fault_s) * 1000)));
  RecordProperty("fault_to_brake90_ms", std::to_string(std::lround((brake_s - fault_s) * 1000)));
  std::printf("  %-18s fault -> detected %5.1f ms, -> 90%% brake %5.1f ms (simulated clock)\n", c.name,
              (detect_s - fault_s) * 1000, (brake_s - fault_s) * 1000);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ActuatorEcuFailSafe,
    ::testing::Values(
        FailSafeCase{"stale_steering", [](Rig& r) { r.send_steering = false; },
                     [](const EcuFaults& f) { return f.command_timeout; },
                     [](const Rig& r) { return r.last_steering_sent_s.back() + 0.2; }},
        FailSafeCase{"stale_throttle", [](Rig& r) { r.send_throttle = false; },
                     [](const EcuFaults& f) { return f.command_timeout; },
                     [](const Rig& r) { return r.last_throttle_sent_s.back() + 0.2; }},
        FailSafeCase{"missing_heartbeat", [](Rig& r) { r.send_heartbeat = false; },
                     [](const EcuFaults& f) { return f.heartbeat_timeout; },
                     [](const Rig& r) { return r.last_heartbeat_sent_s.back() + 0.2; }},
        FailSafeCase{"skipped_counter",
                     [](Rig& r) {
                       CanFrame f;
                       // This one never reaches the bus: the next, sent in this very step, skips a value.
                       r.computer_enc.encode(SteeringCommand{0.2}, f);
                     },
                     [](const EcuFaults& f) { return f.counter; }, nullptr},
        FailSafeCase{"bad_checksum",
                     [](Rig& r) {
                       CanFrame f;
                       r.computer_enc.encode(ThrottleCommand{0.3}, f);
                       f.data[3] ^= 0x01;
                       r.computer->send(f);
                     },
                     [](const EcuFaults& f) { return f.checksum; }, nullptr},
        FailSafeCase{"command_out_of_range",
                     [](Rig& r) {
                       CanFrame f;
                       r.computer_enc.encode(SteeringCommand{0.0}, f);
                       f.data[0] = 0xFF;
                       f.data[1] = 0x7F;  // +3.3 rad, past the DBC's 0.6
                       f.data[3] = atv_checksum(f.id, false, std::span(f.data.data(), 4), 3);
                       r.computer->send(f);
                     },
                     [](const EcuFaults& f) { return f.command_range; }, nullptr},
        FailSafeCase{"estop_silent", [](Rig& r) { r.send_estop = false; },
                     [](const EcuFaults& f) { return f.estop_timeout; },
                     [](const Rig& r) { return r.last_estop_sent_s.back() + 0.5; }}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(ActuatorEcu, StaleCommandIsDetectedExactlyAtItsDeadline) {
  Rig rig;
  rig.drive();
  rig.send_steering = false;
  const double detect_s = rig.run_until([&] { return rig.ecu.faults().command_timeout; }, 1.0);
  const double last_s = rig.last_steering_sent_s.back();
  // Steps are 1 ms apart: the first step where the command is older than 200 ms.
  EXPECT_NEAR(detect_s - last_s, 0.201, 1e-9);
  EXPECT_TRUE(rig.ecu.stop_since_s());
  EXPECT_NEAR(*rig.ecu.stop_since_s(), detect_s, 1e-9);
}

TEST(ActuatorEcu, PauseBrakesToAStopAndRunResumes) {
  Rig rig;
  rig.drive();
  rig.estop = EstopState::kPause;
  const double pause_s = rig.now();
  const double stopped_s = rig.run_until([&] { return rig.ecu.mode() == EcuMode::kPaused; }, 0.2);
  EXPECT_LE(stopped_s - pause_s, 0.1 + 1e-9) << "e-stop reports come every 100 ms";
  rig.run_for(0.5);
  EXPECT_NEAR(rig.ecu.measured().throttle, 0.0, 1e-3);
  EXPECT_NEAR(rig.ecu.measured().brake, rig.ecu.options().hold_brake, 1e-3);
  EXPECT_FALSE(rig.ecu.faults().any()) << "PAUSE is not a fault";
  rig.estop = EstopState::kRun;
  rig.run_for(0.6);
  EXPECT_EQ(rig.ecu.mode(), EcuMode::kActive);
  EXPECT_NEAR(rig.ecu.measured().throttle, 0.3, 1e-3);
  EXPECT_NEAR(rig.ecu.measured().brake, 0.0, 1e-3);
}

TEST(ActuatorEcu, DisableStopsAndStaysDisabled) {
  Rig rig;
  rig.drive();
  rig.estop = EstopState::kDisable;
  rig.run_for(0.5);
  EXPECT_EQ(rig.ecu.mode(), EcuMode::kDisabled);
  EXPECT_NEAR(rig.ecu.measured().brake, rig.ecu.options().fault_brake, 1e-3);
  rig.estop = EstopState::kRun;
  rig.heartbeat.fault_reset = true;
  rig.run_for(1.0);
  EXPECT_EQ(rig.ecu.mode(), EcuMode::kDisabled) << "DISABLE is final until the ECU is power-cycled";
  EXPECT_NEAR(rig.ecu.measured().throttle, 0.0, 1e-9);
}

TEST(ActuatorEcu, LatchedFaultClearsOnlyOnResetWithFreshInputs) {
  Rig rig;
  rig.drive();
  rig.send_heartbeat = false;
  rig.run_for(0.5);
  ASSERT_EQ(rig.ecu.mode(), EcuMode::kFault);
  rig.send_heartbeat = true;
  rig.run_for(0.5);
  EXPECT_EQ(rig.ecu.mode(), EcuMode::kFault) << "the heartbeat returning does not clear the fault by itself";
  rig.heartbeat.fault_reset = true;
  rig.run_for(0.1);
  rig.heartbeat.fault_reset = false;
  rig.run_for(0.5);
  EXPECT_EQ(rig.ecu.mode(), EcuMode::kActive);
  EXPECT_FALSE(rig.ecu.faults().any());
  EXPECT_NEAR(rig.ecu.measured().throttle, 0.3, 1e-3);
}

TEST(ActuatorEcu, InjectedInternalFaultBrakesAndLatchesUntilResetAfterItClears) {
  Rig rig;
  rig.drive();
  rig.ecu.set_internal_fault(true);
  const double braked = rig.run_until([&] { return rig.braking(0.9); }, 1.0);
  ASSERT_FALSE(std::isnan(braked));
  EXPECT_LT(braked - 1.0, 0.3);
  EXPECT_EQ(rig.ecu.mode(), EcuMode::kFault);
  ASSERT_FALSE(rig.feedback.empty());
  EXPECT_EQ(rig.feedback.back().mode, EcuMode::kFault);  // reported on CAN
  rig.heartbeat.fault_reset = true;                    // no reset while the fault is there
  rig.run_for(0.2);
  EXPECT_EQ(rig.ecu.mode(), EcuMode::kFault);
  rig.heartbeat.fault_reset = false;
  rig.ecu.set_internal_fault(false);
  rig.run_for(0.3);
  EXPECT_EQ(rig.ecu.mode(), EcuMode::kFault) << "cleared, but latched until a reset";
  rig.heartbeat.fault_reset = true;
  rig.run_for(0.1);
  rig.heartbeat.fault_reset = false;
  rig.run_for(0.3);
  EXPECT_EQ(rig.ecu.mode(), EcuMode::kActive);
  EXPECT_NEAR(rig.ecu.measured().throttle, 0.3, 1e-3);
}

TEST(ActuatorEcu, DriverOverrideIgnoresCommandsAndIsReported) {
  Rig rig;
  rig.drive();
  rig.ecu.set_driver_override(true);
  rig.run_for(0.3);
  EXPECT_NEAR(rig.ecu.measured().throttle, 0.0, 1e-3);
  EXPECT_TRUE(rig.feedback.back().driver_override);
  rig.ecu.set_driver_override(false);
  rig.run_for(0.3);
  EXPECT_FALSE(rig.feedback.back().driver_override);
  EXPECT_NEAR(rig.ecu.measured().throttle, 0.3, 1e-3);
}

TEST(ActuatorEcu, WheelSpeedsGoOutAt50Hz) {
  Rig rig;
  auto logger = rig.net.attach("logger");
  rig.ecu.set_wheel_speeds({2.0, 2.1, 1.9, 2.05});
  rig.run_for(1.0);
  int n = 0;
  CanFrame f;
  WheelSpeed last;
  while (logger->receive(f, 0.0) == CanStatus::kOk) {
    const auto d = protocol().decode(f);
    if (d.status == AtvStatus::kOk && std::holds_alternative<WheelSpeed>(d.message)) {
      ++n;
      last = std::get<WheelSpeed>(d.message);
    }
  }
  EXPECT_EQ(n, 50);
  EXPECT_DOUBLE_EQ(last.front_right_mps, 2.1);
  EXPECT_DOUBLE_EQ(last.rear_right_mps, 2.05);
}

TEST(FirstOrderRateLimited, ApproachesTheTargetWithinItsRateLimit) {
  double x = 0.0;
  for (int i = 0; i < 1000; ++i) x = first_order_rate_limited(x, 1.0, 0.001, 0.05, 6.0);
  EXPECT_NEAR(x, 1.0, 1e-6);
  EXPECT_DOUBLE_EQ(first_order_rate_limited(0.0, 1.0, 0.01, 0.05, 6.0), 0.06) << "rate limited";
  EXPECT_NEAR(first_order_rate_limited(0.0, 0.01, 0.05, 0.05, 6.0), 0.01 * (1 - std::exp(-1.0)), 1e-12) << "first order";
  EXPECT_DOUBLE_EQ(first_order_rate_limited(0.4, 1.0, 0.0, 0.05, 6.0), 0.4);
}

}  // namespace
}  // namespace sleipnir::sim

namespace sleipnir::sim {
namespace {

TEST(ActuatorEcuOptions, TheShippedConfigurationLoadsAndMatchesTheDefaults) {
  const auto cfg = core::ConfigFile::load((testing::project_root() / "config/sleipnir.yaml").string());
  auto o = cfg.section<ActuatorEcuOptions>("sim.actuator_ecu");
  // Trials run the linkage and the wheel sensors as they are (eval::trial_ecu()); the emulator's
  // own defaults are ideal. Everything else is the code's default.
  EXPECT_GT(o.steering_delay_s, 0.0);
  EXPECT_GT(o.steering_backlash_rad, 0.0);
  EXPECT_GT(o.wheel_speed_noise_mps, 0.0);
  EXPECT_GT(o.wheel_speed_resolution_mps, 0.0);
  EXPECT_GT(o.wheel_slip_at_full_throttle, 0.0);
  EXPECT_GT(o.wheel_slip_at_full_brake, 0.0);
  const ActuatorEcuOptions ideal;
  o.steering_delay_s = ideal.steering_delay_s;
  o.steering_backlash_rad = ideal.steering_backlash_rad;
  o.wheel_speed_noise_mps = ideal.wheel_speed_noise_mps;
  o.wheel_speed_resolution_mps = ideal.wheel_speed_resolution_mps;
  o.wheel_slip_at_full_throttle = ideal.wheel_slip_at_full_throttle;
  o.wheel_slip_at_full_brake = ideal.wheel_slip_at_full_brake;
  EXPECT_EQ(ActuatorEcuOptions::params().to_json(o), ActuatorEcuOptions::params().to_json(ideal));
  EXPECT_EQ(cfg.section<drivers::CanOptions>("can").bus, "slcan:/dev/ttyACM0@500000");
}

// ---- the steering linkage and the wheel sensors as they are ----

TEST(ActuatorEcu, SteeringAnswersAfterItsDeadTime) {
  ActuatorEcuOptions o;
  o.steering_delay_s = 0.06;
  Rig rig(o);
  rig.run_for(0.2);  // active, steering at 0
  ASSERT_EQ(rig.ecu.mode(), EcuMode::kActive);
  rig.steering.angle_rad = 0.3;
  const double sent = rig.now();  // the next tick (a multiple of 20 ms) sends it
  const double moved = rig.run_until([&] { return rig.ecu.measured().steering_actuator_rad > 1e-4; }, 1.0);
  ASSERT_FALSE(std::isnan(moved));
  EXPECT_NEAR(moved - sent, 0.06, 1.5e-3);  // not before the dead time, within a step after it
  rig.run_for(1.0);
  EXPECT_NEAR(rig.ecu.measured().steering_angle_rad, 0.3, 1e-3);
}

TEST(ActuatorEcu, BacklashLagsTheWheelsBehindTheActuatorOnAReversal) {
  ActuatorEcuOptions o;
  o.steering_backlash_rad = 0.02;
  Rig rig(o);
  rig.steering.angle_rad = 0.2;
  rig.run_for(1.5);
  const auto& m = rig.ecu.measured();
  // Turning left, the wheels trail the actuator by half the play; the feedback is the actuator's.
  EXPECT_NEAR(m.steering_actuator_rad, 0.2, 1e-3);
  EXPECT_NEAR(m.steering_angle_rad, 0.2 - 0.01, 1e-3);
  EXPECT_NEAR(rig.feedback.back().steering_angle_rad, 0.2, 2e-3);
  // A small reversal inside the play moves the actuator, not the wheels.
  rig.steering.angle_rad = 0.19;
  rig.run_for(1.0);
  EXPECT_NEAR(m.steering_actuator_rad, 0.19, 1e-3);
  EXPECT_NEAR(m.steering_angle_rad, 0.19, 1e-3);  // still where it was: 0.19 = 0.2 - half the play
  rig.steering.angle_rad = 0.0;
  rig.run_for(1.5);
  EXPECT_NEAR(m.steering_angle_rad, 0.01, 1e-3);  // turning right, it trails on the other side
}

// The wheel-speed reports of a driving rig whose wheels turn at `speed_mps` (after the throttle settles).
std::vector<WheelSpeed> wheel_reports(const ActuatorEcuOptions& o, double speed_mps, double throttle, double seconds) {
  Rig rig(o);
  rig.throttle.throttle = throttle;
  rig.ecu.set_wheel_speeds({speed_mps, speed_mps, speed_mps, speed_mps});
  rig.run_for(0.5);
  rig.wheels.clear();
  rig.run_for(seconds);
  return rig.wheels;
}

TEST(ActuatorEcu, WheelSpeedsCarryNoiseResolutionAndSlipSeeded) {
  ActuatorEcuOptions o;
  o.wheel_speed_noise_mps = 0.05;
  o.wheel_speed_resolution_mps = 0.02;
  o.wheel_slip_at_full_throttle = 0.1;
  o.seed = 7;
  // Throttle 0.5: the wheels turn 5 % faster than the ground's 4 m/s.
  const auto a = wheel_reports(o, 4.0, 0.5, 4.0);
  ASSERT_GE(a.size(), 150u);  // 50 Hz
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (const auto& w : a) {
    for (double v : {w.front_left_mps, w.front_right_mps, w.rear_left_mps, w.rear_right_mps}) {
      // Whole multiples of the resolution (the DBC's own scale is finer).
      EXPECT_NEAR(v / 0.02, std::round(v / 0.02), 1e-6) << v;
      sum += v;
      sum2 += v * v;
      ++n;
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 4.0 * 1.05, 0.01);
  EXPECT_NEAR(sd, 0.05, 0.012);  // the noise, with the rounding's 0.006 beside it
  // The same seed gives the same reports; another seed others.
  const auto b = wheel_reports(o, 4.0, 0.5, 4.0);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.front().rear_left_mps, b.front().rear_left_mps);
  EXPECT_EQ(a.back().front_right_mps, b.back().front_right_mps);
  o.seed = 8;
  const auto c = wheel_reports(o, 4.0, 0.5, 4.0);
  int differ = 0;
  for (std::size_t i = 0; i < std::min(a.size(), c.size()); ++i) differ += a[i].rear_left_mps != c[i].rear_left_mps;
  EXPECT_GT(differ, int(a.size()) / 2);
  // A standing wheel reports zero: no noise without pulses.
  for (const auto& w : wheel_reports(o, 0.0, 0.0, 1.0)) EXPECT_EQ(w.rear_left_mps, 0.0);
}

TEST(ActuatorEcuOptions, RefusesAnOutOfRangeTimeoutWithFileAndLine) {
  try {
    core::ConfigFile::parse("sim:\n  actuator_ecu:\n    command_timeout_s: 0\n", "atv.yaml").section<ActuatorEcuOptions>("sim.actuator_ecu");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "atv.yaml:3: 'sim.actuator_ecu.command_timeout_s' = 0.0 s is out of range [0.01, 5.0]");
  }
}

}  // namespace
}  // namespace sleipnir::sim
