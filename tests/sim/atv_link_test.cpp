// The computer's end of the protocol (drivers/atv_link.hpp) driving the emulated ECU.

#include "sleipnir/drivers/atv_link.hpp"

#include <gtest/gtest.h>

#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/sim/actuator_ecu.hpp"
#include "test_data.hpp"

namespace sleipnir::sim {
namespace {

using namespace sleipnir::drivers;

const AtvProtocol& protocol() {
  static const AtvProtocol p = AtvProtocol::load((testing::project_root() / "config/atv.dbc").string());
  return p;
}

struct LinkRig {
  core::SimClock clock;
  MemoryCanNetwork net{clock};
  std::unique_ptr<MemoryCanNode> ecu_node = net.attach("ecu"), computer = net.attach("computer"),
                                 estop = net.attach("estop");
  ActuatorEcu ecu{protocol(), *ecu_node};
  AtvLink link{protocol(), *computer};
  AtvCommandEncoder estop_enc{protocol()};

  void run(double seconds, double steer_rad, double throttle) {
    for (long ms = 0; ms < std::lround(seconds * 1000); ++ms) {
      const long now = std::lround(clock.now_s() * 1000);
      if (now % 20 == 0) {
        EXPECT_TRUE(link.send_cycle({true, false}, {steer_rad}, {throttle}, {0.0}));
      }
      if (now % 100 == 0) {
        CanFrame f;
        estop_enc.encode(EstopStatus{EstopState::kRun}, f);
        estop->send(f);
      }
      ecu.set_wheel_speeds({1.0, 1.0, 1.0, 1.0});
      ecu.step(clock.now_s());
      link.poll();
      clock.advance(0.001);
    }
  }
};

TEST(AtvLink, DrivesTheEcuAndReadsItsFeedback) {
  LinkRig rig;
  rig.run(1.0, -0.2, 0.4);
  ASSERT_TRUE(rig.link.feedback());
  const auto& fb = rig.link.feedback()->value;
  EXPECT_EQ(fb.mode, EcuMode::kActive);
  EXPECT_NEAR(fb.steering_angle_rad, -0.2, 1e-3);
  EXPECT_NEAR(fb.throttle, 0.4, 2e-3);
  EXPECT_FALSE(fb.faults.any());
  EXPECT_NEAR(rig.link.feedback()->time_s, rig.clock.now_s(), 0.021) << "feedback is at most 20 ms old";
  ASSERT_TRUE(rig.link.wheel_speed());
  EXPECT_DOUBLE_EQ(rig.link.wheel_speed()->value.rear_left_mps, 1.0);
  ASSERT_TRUE(rig.link.estop());
  EXPECT_EQ(rig.link.estop()->value.state, EstopState::kRun);
  EXPECT_EQ(rig.link.counters().bad_checksum + rig.link.counters().bad_counter, 0u);
}

TEST(AtvLink, AnOutOfRangeCommandSendsNothingAndNamesTheSignal) {
  LinkRig rig;
  rig.run(0.5, 0.0, 0.2);
  const auto before = rig.ecu_node->pending();
  const AtvSendStatus st = rig.link.send_cycle({true, false}, {0.9}, {0.2}, {0.0});
  ASSERT_FALSE(st);
  EXPECT_EQ(st.encode.message_text(), "SteeringAngleCmd = 0.9 rad is out of range [-0.6, 0.6]");
  EXPECT_EQ(rig.ecu_node->pending(), before) << "not even the heartbeat went out";
  // The counters did not advance: the next good cycle is accepted without a counter fault.
  rig.run(0.1, 0.0, 0.2);
  EXPECT_FALSE(rig.ecu.faults().counter);
}

TEST(AtvLink, CorruptFeedbackIsCountedNotBelieved) {
  LinkRig rig;
  rig.run(0.2, 0.1, 0.1);
  auto other = rig.net.attach("noise");
  CanFrame f;
  ActuatorFeedback fake;
  fake.mode = EcuMode::kDisabled;
  protocol().encode(fake, 0, f);
  f.data[7] ^= 0x55;
  other->send(f);
  rig.link.poll();
  EXPECT_EQ(rig.link.counters().bad_checksum, 1u);
  EXPECT_EQ(rig.link.feedback()->value.mode, EcuMode::kActive);
}

}  // namespace
}  // namespace sleipnir::sim
