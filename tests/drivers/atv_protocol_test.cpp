#include "sleipnir/drivers/atv_protocol.hpp"

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "test_data.hpp"

namespace sleipnir::drivers {
namespace {

const AtvProtocol& protocol() {
  static const AtvProtocol p = AtvProtocol::load((testing::project_root() / "config/atv.dbc").string());
  return p;
}

TEST(AtvChecksum, IsTheComplementOfTheByteSum) {
  // id 0x100: 0x00 + 0x01; payload 0x10 0x27 0x03 (checksum byte 3 excluded) -> sum 0x3B -> 0xC4
  const std::uint8_t payload[] = {0x10, 0x27, 0x03, 0x99};
  EXPECT_EQ(atv_checksum(0x100, false, payload, 3), 0xFF - ((0x01 + 0x10 + 0x27 + 0x03) & 0xFF));
  // Extended ids add all four id bytes.
  const std::uint8_t estop[] = {0x02, 0x05, 0x00};
  EXPECT_EQ(atv_checksum(0x18FF0A50, true, estop, 2), 0xFF - ((0x18 + 0xFF + 0x0A + 0x50 + 0x02 + 0x05) & 0xFF));
}

TEST(AtvProtocol, EveryMessageRoundTripsThroughTheDbc) {
  ActuatorFeedback fb;
  fb.steering_angle_rad = -0.3125;
  fb.throttle = 0.25;
  fb.brake = 0.75;
  fb.faults.heartbeat_timeout = true;
  fb.faults.command_range = true;
  fb.driver_override = true;
  fb.mode = EcuMode::kFault;
  const AtvMessage messages[] = {SteeringCommand{0.1234}, ThrottleCommand{0.5},   BrakeCommand{1.0},
                                 Heartbeat{true, false},  fb,                      WheelSpeed{1.5, -1.5, 29.999, -30.0},
                                 EstopStatus{EstopState::kRun}};
  for (const auto& msg : messages) {
    CanFrame f;
    ASSERT_TRUE(protocol().encode(msg, 7, f)) << msg.index();
    EXPECT_EQ(f.id, protocol().message_of(msg).id);
    const AtvDecoded d = protocol().decode(f);
    ASSERT_EQ(d.status, AtvStatus::kOk) << msg.index();
    ASSERT_EQ(d.message.index(), msg.index());
    if (msg.index() != 5) {
      EXPECT_EQ(d.counter, 7) << msg.index();
    } else {
      EXPECT_FALSE(d.counter) << "WheelSpeed carries no counter";
    }
  }
  CanFrame f;
  protocol().encode(fb, 0, f);
  const auto back = std::get<ActuatorFeedback>(protocol().decode(f).message);
  EXPECT_NEAR(back.steering_angle_rad, -0.3125, 0.00005);
  EXPECT_NEAR(back.throttle, 0.25, 0.0005);
  EXPECT_NEAR(back.brake, 0.75, 0.0005);
  EXPECT_EQ(back.faults, fb.faults);
  EXPECT_TRUE(back.driver_override);
  EXPECT_EQ(back.mode, EcuMode::kFault);
  protocol().encode(WheelSpeed{1.5, -1.5, 29.999, -30.0}, 0, f);
  const auto w = std::get<WheelSpeed>(protocol().decode(f).message);
  EXPECT_DOUBLE_EQ(w.front_right_mps, -1.5);
  EXPECT_NEAR(w.rear_left_mps, 29.999, 1e-9);
  protocol().encode(EstopStatus{EstopState::kPause}, 3, f);
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x18FF0A50u);
  EXPECT_EQ(std::get<EstopStatus>(protocol().decode(f).message).state, EstopState::kPause);
}

TEST(AtvProtocol, EncodingRefusesOutOfRangeCommandsNamingTheSignal) {
  CanFrame f;
  DbcStatus st = protocol().encode(SteeringCommand{0.7}, 0, f);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.message_text(), "SteeringAngleCmd = 0.7 rad is out of range [-0.6, 0.6]");
  st = protocol().encode(ThrottleCommand{1.2}, 0, f);
  EXPECT_EQ(st.message_text(), "ThrottleCmd = 1.2 is out of range [0, 1]");
  EXPECT_FALSE(protocol().encode(BrakeCommand{-0.5}, 0, f));
}

TEST(AtvProtocol, AnyCorruptedByteIsCaughtByTheChecksum) {
  CanFrame good;
  ASSERT_TRUE(protocol().encode(SteeringCommand{-0.2}, 5, good));
  for (int byte = 0; byte < good.dlc; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      CanFrame bad = good;
      bad.data[std::size_t(byte)] ^= std::uint8_t(1u << bit);
      EXPECT_EQ(protocol().decode(bad).status, AtvStatus::kBadChecksum) << "byte " << byte << " bit " << bit;
    }
  }
  // A frame moved to another id (a throttle frame carrying steering bytes) fails too.
  CanFrame moved = good;
  moved.id = 0x101;
  EXPECT_EQ(protocol().decode(moved).status, AtvStatus::kBadChecksum);
}

TEST(AtvProtocol, DecodeFlagsOutOfRangeShortAndForeignFrames) {
  CanFrame f;
  ASSERT_TRUE(protocol().encode(SteeringCommand{0.0}, 0, f));
  f.data[0] = 0xFF;  // raw 0x7FFF: +3.28 rad, outside [-0.6, 0.6]
  f.data[1] = 0x7F;
  f.data[3] = atv_checksum(f.id, false, std::span(f.data.data(), 4), 3);
  EXPECT_EQ(protocol().decode(f).status, AtvStatus::kOutOfRange);
  EXPECT_EQ(protocol().decode(make_can_frame(0x100, {0, 0})).status, AtvStatus::kWrongLength);
  EXPECT_EQ(protocol().decode(make_can_frame(0x555, {0, 0})).status, AtvStatus::kUnknownMessage);
}

TEST(RollingCounter, AcceptsEachNextValueAndWraps) {
  RollingCounterCheck c;
  EXPECT_TRUE(c.accept(14));  // the first one is taken as it comes
  EXPECT_TRUE(c.accept(15));
  EXPECT_TRUE(c.accept(0));
  EXPECT_FALSE(c.accept(0)) << "a repeated counter is a frozen sender";
  EXPECT_TRUE(c.accept(1));
  EXPECT_FALSE(c.accept(3)) << "a skipped counter is a lost frame";
  EXPECT_TRUE(c.accept(4));
  c.reset();
  EXPECT_TRUE(c.accept(9));
}

TEST(AtvCommandEncoder, CountsPerMessageAndOnlyOnSuccess) {
  AtvCommandEncoder enc(protocol());
  CanFrame f;
  for (int i = 0; i < 17; ++i) {
    ASSERT_TRUE(enc.encode(SteeringCommand{0.0}, f));
    EXPECT_EQ(protocol().decode(f).counter, i % 16);
  }
  ASSERT_TRUE(enc.encode(ThrottleCommand{0.1}, f));
  EXPECT_EQ(protocol().decode(f).counter, 0) << "each message has its own counter";
  EXPECT_FALSE(enc.encode(SteeringCommand{1.0}, f));
  ASSERT_TRUE(enc.encode(SteeringCommand{0.0}, f));
  EXPECT_EQ(protocol().decode(f).counter, 1) << "a refused command does not use up a counter value";
}

TEST(AtvProtocol, ADbcWithoutTheAtvMessagesIsRefusedAtStartUp) {
  try {
    AtvProtocol p(Dbc::parse("BO_ 256 SteeringCommand: 4 COMPUTER\n SG_ SteeringAngleCmd : 0|16@1- (0.0001,0) [-0.6|0.6] \"rad\" ECU\n",
                             "partial.dbc"));
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "partial.dbc: message 'SteeringCommand' needs signal 'SteeringCounter'");
  }
}

}  // namespace
}  // namespace sleipnir::drivers
