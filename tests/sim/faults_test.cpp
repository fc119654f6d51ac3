#include "sleipnir/sim/faults.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/sim/fault_injection.hpp"
#include "test_data.hpp"

namespace sleipnir::sim {
namespace {

using drivers::EstopState;

// ---- the compact form ----

TEST(FaultSchedule, ParsesEveryTypeWithTimesDurationsAndValues) {
  const auto s = FaultSchedule::parse(
      "gps_dropout@20+5, gps_no_fix@21.5+2,gps_jump@22+2:10,camera_frozen@30+3,camera_black@31+1,camera_dropped@32+0.5,"
      "can_loss@40+2,can_delay@41+1:0.25,ecu_fault@45+1,estop_pause@50,estop_run@55,estop_disable@70");
  const auto& f = s.faults();
  ASSERT_EQ(f.size(), 12u);
  EXPECT_EQ(f[0].type, FaultType::kGpsDropout);
  EXPECT_DOUBLE_EQ(f[0].at_s, 20.0);
  EXPECT_DOUBLE_EQ(f[0].duration_s, 5.0);
  EXPECT_EQ(f[1].type, FaultType::kGpsNoFix);
  EXPECT_DOUBLE_EQ(f[1].at_s, 21.5);
  EXPECT_EQ(f[2].type, FaultType::kGpsJump);
  EXPECT_DOUBLE_EQ(f[2].value, 10.0);
  EXPECT_EQ(f[5].type, FaultType::kCameraDropped);
  EXPECT_DOUBLE_EQ(f[5].duration_s, 0.5);
  EXPECT_EQ(f[7].type, FaultType::kCanDelay);
  EXPECT_DOUBLE_EQ(f[7].value, 0.25);
  EXPECT_EQ(f[8].type, FaultType::kEcuFault);
  EXPECT_EQ(f[9].type, FaultType::kEstopPause);
  EXPECT_EQ(f[9].duration_s, 0.0);
  EXPECT_EQ(f[11].type, FaultType::kEstopDisable);
  // The compact form round-trips.
  EXPECT_EQ(FaultSchedule::parse(s.to_string()).to_string(), s.to_string());
  EXPECT_EQ(f[2].to_string(), "gps_jump@22+2:10");
}

TEST(FaultSchedule, WithoutADurationAFaultLastsToTheEnd) {
  const auto s = FaultSchedule::parse("gps_dropout@5");
  EXPECT_TRUE(std::isinf(s.faults()[0].duration_s));
  EXPECT_TRUE(s.gps_dropped(1.0e6));
  EXPECT_FALSE(s.gps_dropped(4.99));
  EXPECT_TRUE(s.permanent_fault_by(5.0));
  EXPECT_FALSE(s.permanent_fault_by(4.0));
  EXPECT_TRUE(FaultSchedule::parse("").empty());
  EXPECT_TRUE(FaultSchedule::parse("   ").empty());
}

TEST(FaultSchedule, SortsByTime) {
  const auto s = FaultSchedule::parse("estop_run@9,estop_pause@3");
  EXPECT_EQ(s.faults()[0].type, FaultType::kEstopPause);
  EXPECT_EQ(s.faults()[1].type, FaultType::kEstopRun);
}

struct BadSpec {
  const char* spec;
  const char* position;
  const char* reason;  // a part of the message
};

void PrintTo(const BadSpec& c, std::ostream* os) { *os << "'" << c.spec << "'"; }

class BadFaultSpec : public ::testing::TestWithParam<BadSpec> {};

TEST_P(BadFaultSpec, IsRefusedNamingTheCharacter) {
  const auto& c = GetParam();
  try {
    FaultSchedule::parse(c.spec);
    FAIL() << "accepted '" << c.spec << "'";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.source(), "--faults");
    EXPECT_EQ(e.position(), c.position) << e.what();
    EXPECT_NE(e.reason().find(c.reason), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadFaultSpec,
    ::testing::Values(BadSpec{"gps_drop@1", "char 1", "unknown fault type 'gps_drop'; known: gps_dropout, gps_no_fix"},
                      BadSpec{"can_loss@1+2,gps_jmp@3", "char 14", "unknown fault type 'gps_jmp'"},
                      BadSpec{"gps_dropout", "char 12", "expected '@' and a time in seconds after 'gps_dropout'"},
                      BadSpec{"gps_dropout@x", "char 13", "'x' is not a time in seconds"},
                      BadSpec{"gps_dropout@1;can_loss@2", "char 13", "'1;can_loss' is not a time in seconds"},
                      BadSpec{"gps_dropout@1+", "char 15", "'' is not a duration in seconds"},
                      BadSpec{"gps_dropout@1+0", "char 14", "the duration must be a number of seconds > 0"},
                      BadSpec{"gps_jump@1+2", "char 1", "gps_jump needs a value, ':METRES' (metres)"},
                      BadSpec{"can_delay@1+2", "char 1", "can_delay needs a value, ':SECONDS' (seconds)"},
                      BadSpec{"can_delay@1+2:-1", "char 14", "the value must be a number of seconds > 0"},
                      BadSpec{"can_loss@1+2:3", "char 13", "can_loss takes no value"},
                      BadSpec{"estop_pause@5+1", "char 14", "estop_pause is an instant and takes no duration"},
                      BadSpec{"gps_dropout@1,,can_loss@2", "char 15", "expected a fault type"},
                      BadSpec{"gps_dropout@1 can_loss@2", "char 15", "expected ',' before the next fault"}),
    [](const auto& p) { return "case" + std::to_string(p.index); });

// ---- YAML ----

TEST(FaultSchedule, ReadsAYamlListOfMapsAndCompactStrings) {
  const auto node = YAML::Load(
      "faults:\n"
      "  - {type: gps_dropout, at_s: 20, duration_s: 5}\n"
      "  - {type: gps_jump, at_s: 30, duration_s: 2, value: 10}\n"
      "  - \"estop_pause@50\"\n"
      "  - estop_run@55\n");
  const auto s = FaultSchedule::from_yaml(node["faults"], "scenario.yaml");
  EXPECT_EQ(s.to_string(), "gps_dropout@20+5,gps_jump@30+2:10,estop_pause@50,estop_run@55");
  EXPECT_TRUE(FaultSchedule::from_yaml(YAML::Node(), "x").empty());
  EXPECT_TRUE(FaultSchedule::from_yaml(YAML::Load("[]"), "x").empty());
}

TEST(FaultSchedule, YamlErrorsNameTheFileAndLine) {
  auto message = [](const std::string& text) {
    try {
      FaultSchedule::from_yaml(YAML::Load(text)["faults"], "scenario.yaml");
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("faults:\n  - {type: gps_dropout, at_s: 1}\n  - {type: gps_drop, at_s: 2}\n"),
            "scenario.yaml:3: unknown fault type 'gps_drop'; known: gps_dropout, gps_no_fix, gps_jump, camera_frozen, "
            "camera_black, camera_dropped, can_loss, can_delay, ecu_fault, estop_pause, estop_run, estop_disable");
  EXPECT_EQ(message("faults:\n  - {type: can_loss, at: 2}\n"),
            "scenario.yaml:2: unknown fault key 'at'; known: type, at_s, duration_s, value");
  EXPECT_EQ(message("faults:\n  - {type: can_loss}\n"), "scenario.yaml:2: a fault needs 'type' and 'at_s'");
  EXPECT_EQ(message("faults:\n  - {type: can_loss, at_s: soon}\n"), "scenario.yaml:2: 'at_s' must be a number");
  EXPECT_EQ(message("faults:\n  - {type: gps_jump, at_s: 1}\n"), "scenario.yaml:2: gps_jump needs a value, ':METRES' (metres)");
  EXPECT_EQ(message("faults:\n\n  - \"can_loss@x\"\n"), "scenario.yaml:3:char 10: 'x' is not a time in seconds");
  EXPECT_EQ(message("faults: {type: can_loss}\n"), "scenario.yaml:1: 'faults' must be a list of faults");
  // Found by fuzz/config_fuzz.cpp: a complex key ("{a} : b") used to escape as a yaml-cpp exception.
  EXPECT_EQ(message("faults:\n  - {type: can_loss, at_s: 2, {x: 1} : 3}\n"), "scenario.yaml:2: a fault's key must be a plain name");
}

// ---- what is in force when ----

TEST(FaultSchedule, EstopStateOverTime) {
  const auto s = FaultSchedule::parse("estop_pause@10,estop_run@15,estop_pause@20,estop_run@22,estop_disable@30,estop_run@35");
  EXPECT_EQ(s.estop_at(0.0), EstopState::kRun);
  EXPECT_EQ(s.estop_at(10.0), EstopState::kPause);
  EXPECT_EQ(s.estop_at(14.9), EstopState::kPause);
  EXPECT_EQ(s.estop_at(15.0), EstopState::kRun);
  EXPECT_EQ(s.estop_at(21.0), EstopState::kPause);
  EXPECT_EQ(s.estop_at(25.0), EstopState::kRun);
  EXPECT_EQ(s.estop_at(30.0), EstopState::kDisable);
  EXPECT_EQ(s.estop_at(40.0), EstopState::kDisable);  // RUN after DISABLE changes nothing
  EXPECT_DOUBLE_EQ(s.input_returns_s(0), 15.0);      // the pause ends with the next RUN
  EXPECT_DOUBLE_EQ(s.input_returns_s(2), 22.0);
  EXPECT_TRUE(std::isinf(s.input_returns_s(4)));     // DISABLE never ends
  EXPECT_FALSE(s.permanent_fault_by(29.0));
  EXPECT_TRUE(s.permanent_fault_by(30.0));
  EXPECT_TRUE(FaultSchedule::parse("estop_pause@3").permanent_fault_by(3.0));  // PAUSE without RUN
  // In force: from a PAUSE to its RUN, and from the DISABLE on; not between, not at a RUN.
  EXPECT_FALSE(s.fault_in_force(9.9));
  EXPECT_TRUE(s.fault_in_force(10.0));
  EXPECT_TRUE(s.fault_in_force(14.9));
  EXPECT_FALSE(s.fault_in_force(15.0));
  EXPECT_FALSE(s.fault_in_force(25.0));
  EXPECT_TRUE(s.fault_in_force(30.0));
  EXPECT_TRUE(s.fault_in_force(1.0e6));
}

TEST(FaultSchedule, AFaultIsInForceFromItsStartToItsEnd) {
  const auto s = FaultSchedule::parse("camera_frozen@5+4,gps_dropout@7+4");
  EXPECT_FALSE(s.fault_in_force(4.9));
  EXPECT_TRUE(s.fault_in_force(5.0));
  EXPECT_TRUE(s.fault_in_force(10.9));  // the dropout still, after the frozen camera came back at 9
  EXPECT_FALSE(s.fault_in_force(11.0));
  EXPECT_FALSE(FaultSchedule{}.fault_in_force(0.0));
  EXPECT_TRUE(FaultSchedule::parse("can_loss@2").fault_in_force(100.0));  // no duration: to the end
}

TEST(FaultSchedule, WhatEachInputSuffersAndWhen) {
  const auto s = FaultSchedule::parse(
      "gps_jump@1+2:10,gps_jump@2+2:-4,camera_frozen@5+4,camera_black@6+1,camera_dropped@7+1,can_loss@10+1,"
      "can_delay@10.5+2:0.3,ecu_fault@20+1");
  EXPECT_DOUBLE_EQ(s.gps_offset_north_m(0.5), 0.0);
  EXPECT_DOUBLE_EQ(s.gps_offset_north_m(1.5), 10.0);
  EXPECT_DOUBLE_EQ(s.gps_offset_north_m(2.5), 6.0);  // two jumps add
  EXPECT_DOUBLE_EQ(s.gps_offset_north_m(3.0), -4.0); // the first has ended (end exclusive)
  EXPECT_EQ(s.camera_at(4.9), CameraFault::kNone);
  EXPECT_EQ(s.camera_at(5.5), CameraFault::kFrozen);
  EXPECT_EQ(s.camera_at(6.5), CameraFault::kBlack);    // the worst wins
  EXPECT_EQ(s.camera_at(7.5), CameraFault::kDropped);
  EXPECT_EQ(s.camera_at(8.5), CameraFault::kFrozen);
  EXPECT_EQ(s.can_at(9.0), drivers::CanImpairment{});
  EXPECT_TRUE(s.can_at(10.7).drop);
  EXPECT_DOUBLE_EQ(s.can_at(10.7).delay_s, 0.3);
  EXPECT_FALSE(s.can_at(11.5).drop);
  EXPECT_DOUBLE_EQ(s.can_at(11.5).delay_s, 0.3);
  EXPECT_FALSE(s.ecu_fault_at(19.99));
  EXPECT_TRUE(s.ecu_fault_at(20.5));
  EXPECT_FALSE(s.ecu_fault_at(21.0));
  EXPECT_FALSE(s.gps_dropped(1.5));
}

// ---- the hooks in the simulator's parts ----

TEST(FaultHooks, CanLossDropsAndDelayHoldsFramesInOrder) {
  core::SimClock clock;
  drivers::MemoryCanNetwork net(clock);
  auto a = net.attach("a"), b = net.attach("b");
  auto frame = [](std::uint8_t k) {
    drivers::CanFrame f;
    f.id = 0x100;
    f.dlc = 1;
    f.data[0] = k;
    return f;
  };
  drivers::CanFrame got;
  net.impair({true, 0.0});
  EXPECT_EQ(a->send(frame(1)), drivers::CanStatus::kOk);  // the sender cannot tell
  EXPECT_EQ(b->receive(got, 0.0), drivers::CanStatus::kTimeout);
  EXPECT_EQ(net.impaired_drops(), 1u);

  net.impair({false, 0.5});
  a->send(frame(2));
  clock.advance(0.2);
  a->send(frame(3));
  EXPECT_EQ(b->receive(got, 0.0), drivers::CanStatus::kTimeout);  // not yet
  net.impair({});                                                  // the bus is well again
  a->send(frame(4));  // must not overtake 2 and 3
  clock.advance(0.31);
  ASSERT_EQ(b->receive(got, 0.0), drivers::CanStatus::kOk);
  EXPECT_EQ(got.data[0], 2);
  EXPECT_NEAR(got.timestamp_s, 0.51, 1e-9);  // stamped when it arrived
  EXPECT_EQ(b->receive(got, 0.0), drivers::CanStatus::kTimeout);
  clock.advance(0.2);
  ASSERT_EQ(b->receive(got, 0.0), drivers::CanStatus::kOk);
  EXPECT_EQ(got.data[0], 3);
  ASSERT_EQ(b->receive(got, 0.0), drivers::CanStatus::kOk);
  EXPECT_EQ(got.data[0], 4);
  a->send(frame(5));  // nothing in flight: straight through
  ASSERT_EQ(b->receive(got, 0.0), drivers::CanStatus::kOk);
  EXPECT_EQ(got.data[0], 5);
}

TEST(FaultHooks, CameraFaultsChangeTheDeliveredFrame) {
  StereoFrame held, f1, f2;
  f1.left = cv::Mat(8, 8, CV_8UC1, cv::Scalar(100));
  f1.right = f1.left.clone();
  f2.left = cv::Mat(8, 8, CV_8UC1, cv::Scalar(120));
  f2.right = f2.left.clone();
  EXPECT_TRUE(apply_camera_fault(CameraFault::kNone, f1, held));
  EXPECT_TRUE(apply_camera_fault(CameraFault::kFrozen, f2, held));
  EXPECT_EQ(cv::norm(f2.left, f1.left, cv::NORM_INF), 0.0);  // the same pixels again
  StereoFrame f3;
  f3.left = cv::Mat(8, 8, CV_8UC1, cv::Scalar(90));
  f3.right = f3.left.clone();
  EXPECT_TRUE(apply_camera_fault(CameraFault::kBlack, f3, held));
  EXPECT_EQ(cv::countNonZero(f3.left) + cv::countNonZero(f3.right), 0);
  EXPECT_FALSE(apply_camera_fault(CameraFault::kDropped, f3, held));
}

}  // namespace
}  // namespace sleipnir::sim
