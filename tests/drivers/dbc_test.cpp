#include "sleipnir/drivers/dbc.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sleipnir/core/error.hpp"
#include "test_data.hpp"

namespace sleipnir::drivers {
namespace {

Dbc atv_dbc() { return Dbc::load((testing::project_root() / "config/atv.dbc").string()); }

TEST(Dbc, ReadsTheAtvDatabase) {
  const Dbc dbc = atv_dbc();
  EXPECT_EQ(dbc.version(), "sleipnir-atv-1.0");
  EXPECT_EQ(dbc.nodes(), (std::vector<std::string>{"COMPUTER", "ECU", "ESTOP"}));
  ASSERT_EQ(dbc.messages().size(), 7u);
  const DbcMessage* steer = dbc.find(0x100, false);
  ASSERT_NE(steer, nullptr);
  EXPECT_EQ(steer->name, "SteeringCommand");
  EXPECT_EQ(steer->length, 4);
  EXPECT_EQ(steer->transmitter, "COMPUTER");
  EXPECT_EQ(steer->cycle_time_ms, 20);
  const DbcSignal* angle = steer->signal("SteeringAngleCmd");
  ASSERT_NE(angle, nullptr);
  EXPECT_TRUE(angle->is_signed);
  EXPECT_DOUBLE_EQ(angle->factor, 0.0001);
  EXPECT_DOUBLE_EQ(angle->min, -0.6);
  EXPECT_EQ(angle->unit, "rad");
  EXPECT_EQ(angle->receivers, std::vector<std::string>{"ECU"});
  EXPECT_EQ(angle->comment, "Commanded front wheel angle, positive left.");
  // The e-stop's 29-bit id: DBC marks it with bit 31.
  const DbcMessage* estop = dbc.find(0x18FF0A50, true);
  ASSERT_NE(estop, nullptr);
  EXPECT_EQ(estop->name, "EstopStatus");
  EXPECT_EQ(dbc.find(0x18FF0A50, false), nullptr);
  EXPECT_EQ(estop->signal("EstopState")->value_names.at(2), "RUN");
  EXPECT_EQ(estop->cycle_time_ms, 100);
  EXPECT_EQ(dbc.find("ActuatorFeedback")->signal("EcuMode")->value_names.at(4), "DISABLED");
}

// Every signal of every message, at its lower limit, its upper limit and one step inside them,
// encodes and decodes back to the same value within half a step.
TEST(Dbc, EverySignalRoundTripsAtItsLimits) {
  const Dbc dbc = atv_dbc();
  int checked = 0;
  for (const auto& m : dbc.messages()) {
    for (std::size_t i = 0; i < m.signals.size(); ++i) {
      const auto& s = m.signals[i];
      ASSERT_TRUE(s.has_range()) << s.name;
      for (double v : {s.min, s.max, s.min + s.factor, s.max - s.factor}) {
        std::vector<double> phys(m.signals.size(), 0.0);
        for (std::size_t k = 0; k < m.signals.size(); ++k) {
          const auto& o = m.signals[k];
          phys[k] = (o.min <= 0.0 && o.max >= 0.0) ? 0.0 : o.min;
        }
        phys[i] = v;
        CanFrame f;
        const DbcStatus st = Dbc::encode(m, phys, f);
        ASSERT_TRUE(st) << m.name << "." << s.name << " = " << v << ": " << st.message_text();
        EXPECT_EQ(f.id, m.id);
        EXPECT_EQ(f.extended, m.extended);
        EXPECT_EQ(f.dlc, m.length);
        std::vector<double> back;
        ASSERT_TRUE(dbc.decode(f, back));
        ASSERT_EQ(back.size(), m.signals.size());
        EXPECT_NEAR(back[i], v, s.factor * 0.5 + 1e-12) << m.name << "." << s.name;
        for (std::size_t k = 0; k < m.signals.size(); ++k) {
          if (k == i) continue;
          EXPECT_NEAR(back[k], phys[k], m.signals[k].factor) << "neighbour " << m.signals[k].name << " disturbed";
        }
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 4 * 33);  // 33 signals in 7 messages
}

TEST(Dbc, RefusesOutOfRangeValuesNamingTheSignal) {
  const Dbc dbc = atv_dbc();
  const DbcMessage& steer = *dbc.find("SteeringCommand");
  CanFrame f;
  const DbcValue too_far[] = {{"SteeringAngleCmd", 0.61}};
  DbcStatus st = Dbc::encode(steer, too_far, f);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.code, DbcCode::kOutOfRange);
  EXPECT_EQ(st.message_text(), "SteeringAngleCmd = 0.61 rad is out of range [-0.6, 0.6]");

  const DbcValue negative_throttle[] = {{"ThrottleCmd", -0.01}};
  st = Dbc::encode(*dbc.find("ThrottleCommand"), negative_throttle, f);
  ASSERT_FALSE(st);
  EXPECT_NE(st.message_text().find("ThrottleCmd = -0.01 is out of range [0, 1]"), std::string::npos) << st.message_text();

  const DbcValue nan[] = {{"BrakeCmd", std::nan("")}};
  st = Dbc::encode(*dbc.find("BrakeCommand"), nan, f);
  EXPECT_EQ(st.code, DbcCode::kNotFinite);
  EXPECT_EQ(st.message_text(), "BrakeCmd is not a finite number");

  const DbcValue unknown[] = {{"SteeringAngle", 0.1}};
  EXPECT_EQ(Dbc::encode(steer, unknown, f).code, DbcCode::kUnknownSignal);
}

TEST(Dbc, RangeWiderThanTheBitsIsRefusedAsNotRepresentable) {
  const Dbc dbc = Dbc::parse(
      "BO_ 16 Narrow: 1 X\n"
      " SG_ Level : 0|4@1+ (1,0) [0|100] \"\" Y\n",
      "narrow.dbc");
  CanFrame f;
  const DbcValue v15[] = {{"Level", 15}};
  EXPECT_TRUE(Dbc::encode(dbc.messages()[0], v15, f));
  const DbcValue v16[] = {{"Level", 16}};
  const DbcStatus st = Dbc::encode(dbc.messages()[0], v16, f);
  EXPECT_EQ(st.code, DbcCode::kNotRepresentable);
  EXPECT_EQ(st.message_text(), "Level = 16 does not fit its 4 bits");
}

// Motorola (big-endian) signals by Vector's convention: the start bit is the MSB.
TEST(Dbc, MotorolaSignalsFollowTheSawtoothNumbering) {
  const Dbc dbc = Dbc::parse(
      "BO_ 1 Moto: 8 X\n"
      " SG_ Word : 7|16@0+ (1,0) [0|0] \"\" Y\n"
      " SG_ Nibble : 19|4@0+ (1,0) [0|0] \"\" Y\n"
      " SG_ Cross : 29|10@0- (1,0) [0|0] \"\" Y\n",
      "moto.dbc");
  const DbcMessage& m = dbc.messages()[0];
  CanFrame f = make_can_frame(1, {0x12, 0x34, 0x0A, 0x3F, 0xC0, 0, 0, 0});
  std::vector<double> v;
  ASSERT_TRUE(dbc.decode(f, v));
  EXPECT_EQ(v[0], 0x1234);  // byte 0 is the high byte
  EXPECT_EQ(v[1], 0xA);     // bits 19..16 of byte 2
  // Cross: MSB at bit 29 (byte 3 bit 5) .. byte 3 bit 0 (6 bits), then byte 4 bits 7..4 (4 bits):
  // 0x3F -> 111111, 0xC0 -> 1100: 1111111100 = -4 as 10-bit two's complement.
  EXPECT_EQ(v[2], -4);
  CanFrame back;
  ASSERT_TRUE(Dbc::encode(m, v, back));
  EXPECT_EQ(back.data, f.data);
}

TEST(Dbc, IntelSignalsCrossingBytes) {
  const Dbc dbc = Dbc::parse("BO_ 2 Intel: 3 X\n SG_ Odd : 3|13@1- (0.5,-1) [0|0] \"m\" Y\n", "intel.dbc");
  CanFrame f = make_can_frame(2, {0, 0, 0});
  const DbcValue val[] = {{"Odd", -100.0}};
  ASSERT_TRUE(Dbc::encode(dbc.messages()[0], val, f));
  // raw = (-100 - -1) / 0.5 = -198 -> 13-bit two's complement 0x1F3A, shifted up 3 bits
  const unsigned raw = (0x1F3Au << 3);
  EXPECT_EQ(f.data[0], raw & 0xFF);
  EXPECT_EQ(f.data[1], (raw >> 8) & 0xFF);
  EXPECT_EQ(f.data[2], 0);
  std::vector<double> v;
  ASSERT_TRUE(dbc.decode(f, v));
  EXPECT_DOUBLE_EQ(v[0], -100.0);
}

TEST(Dbc, MultiplexedSignalsDecodeOnlyWhenSelected) {
  const Dbc dbc = Dbc::parse(
      "BO_ 3 Mux: 2 X\n"
      " SG_ Page M : 0|8@1+ (1,0) [0|0] \"\" Y\n"
      " SG_ A m0 : 8|8@1+ (1,0) [0|0] \"\" Y\n"
      " SG_ B m1 : 8|8@1+ (2,0) [0|0] \"\" Y\n",
      "mux.dbc");
  std::vector<double> v;
  ASSERT_TRUE(dbc.decode(make_can_frame(3, {1, 21}), v));
  EXPECT_EQ(v[0], 1);
  EXPECT_TRUE(std::isnan(v[1]));
  EXPECT_EQ(v[2], 42);
}

TEST(Dbc, DecodeReportsShortFramesAndUnknownIds) {
  const Dbc dbc = atv_dbc();
  std::vector<double> v;
  DbcStatus st = dbc.decode(make_can_frame(0x100, {1, 2}), v);
  EXPECT_EQ(st.code, DbcCode::kWrongLength);
  EXPECT_EQ(st.message_text(), "SteeringCommand needs 4 bytes, the frame has 2");
  EXPECT_EQ(dbc.decode(make_can_frame(0x7AB, {1}), v).code, DbcCode::kUnknownMessage);
}

struct BadDbc {
  const char* name;
  const char* text;
  const char* error;  // the whole "source:line: reason"
};

class DbcErrors : public ::testing::TestWithParam<BadDbc> {};

TEST_P(DbcErrors, NamesTheLineAndWhatIsWrong) {
  try {
    Dbc::parse(GetParam().text, "bad.dbc");
    FAIL() << "accepted";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), GetParam().error);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, DbcErrors,
    ::testing::Values(
        BadDbc{"signal_outside_message", "BO_ 1 M: 2 X\n SG_ S : 12|8@1+ (1,0) [0|0] \"\" Y\n",
               "bad.dbc:2: signal 'S' of 'M' reaches bit 16 but the message has 2 bytes"},
        BadDbc{"overlap", "BO_ 1 M: 2 X\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" Y\n SG_ B : 4|8@1+ (1,0) [0|0] \"\" Y\n",
               "bad.dbc:3: signal 'B' of 'M' overlaps the bits of 'A' (line 2)"},
        BadDbc{"bad_byte_order", "BO_ 1 M: 2 X\n SG_ A : 0|8@2+ (1,0) [0|0] \"\" Y\n",
               "bad.dbc:2: signal 'A': byte order must be 0 (Motorola) or 1 (Intel)"},
        BadDbc{"missing_sign", "BO_ 1 M: 2 X\n SG_ A : 0|8@1 (1,0) [0|0] \"\" Y\n",
               "bad.dbc:2: signal 'A': expected '+' (unsigned) or '-' (signed), found '(1,0)'"},
        BadDbc{"zero_factor", "BO_ 1 M: 2 X\n SG_ A : 0|8@1+ (0,0) [0|0] \"\" Y\n",
               "bad.dbc:2: signal 'A' of 'M': factor must not be 0"},
        BadDbc{"min_above_max", "BO_ 1 M: 2 X\n SG_ A : 0|8@1+ (1,0) [5|1] \"\" Y\n",
               "bad.dbc:2: signal 'A' of 'M': minimum 5 is above maximum 1"},
        BadDbc{"too_long", "BO_ 1 M: 9 X\n", "bad.dbc:1: message 'M' has length 9; classic CAN carries 0..8 bytes"},
        BadDbc{"id_too_big", "BO_ 2048 M: 8 X\n",
               "bad.dbc:1: message 'M' id 2048 does not fit 11 bits (set bit 31 for an extended id)"},
        BadDbc{"duplicate_id", "BO_ 1 M: 8 X\n\nBO_ 1 N: 8 X\n", "bad.dbc:3: message 'N' reuses the id of 'M' (line 1)"},
        BadDbc{"orphan_signal", "VERSION \"\"\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" Y\n",
               "bad.dbc:2: signal 'A' comes before any BO_ message"},
        BadDbc{"unknown_keyword", "BO_ 1 M: 8 X\nFOO_ bar;\n", "bad.dbc:2: unknown keyword 'FOO_'"},
        BadDbc{"value_table_unknown_signal", "BO_ 1 M: 1 X\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" Y\nVAL_ 1 B 0 \"x\" ;\n",
               "bad.dbc:3: value table names signal 'B', which message 'M' does not have"},
        BadDbc{"unterminated_string", "BO_ 1 M: 1 X\nCM_ BO_ 1 \"never closed;\n",
               "bad.dbc:2: comment: string opened here is never closed"},
        BadDbc{"float_signals", "BO_ 1 M: 8 X\nSIG_VALTYPE_ 1 A : 1;\n",
               "bad.dbc:2: SIG_VALTYPE_: IEEE float signals are not supported; use scaled integers"}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(Dbc, MissingFileIsNamed) {
  try {
    Dbc::load("/nonexistent/atv.dbc");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/atv.dbc: no such file");
  }
}

}  // namespace
}  // namespace sleipnir::drivers
