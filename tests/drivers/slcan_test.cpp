#include "sleipnir/drivers/slcan.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <future>

#include "can_test_util.hpp"
#include "pty_link.hpp"
#include "test_data.hpp"

namespace sleipnir::drivers {
namespace {

TEST(SlcanCodec, EncodesStandardExtendedAndRemoteFrames) {
  EXPECT_EQ(encode_slcan_frame(make_can_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF})), "t1234DEADBEEF\r");
  EXPECT_EQ(encode_slcan_frame(make_can_frame(0x18FF0A50, {0x02}, true)), "T18FF0A50102\r");
  EXPECT_EQ(encode_slcan_frame(make_can_frame(0x7FF, {})), "t7FF0\r");
  CanFrame r = make_can_frame(0x100, {});
  r.remote = true;
  r.dlc = 4;
  EXPECT_EQ(encode_slcan_frame(r), "r1004\r");
  r.extended = true;
  EXPECT_EQ(encode_slcan_frame(r), "R000001004\r");
}

TEST(SlcanCodec, ParsesFramesAnswersAndStatus) {
  SlcanLine l;
  std::string err;
  ASSERT_TRUE(parse_slcan_line("t1234DEADBEEF", l, err)) << err;
  EXPECT_EQ(l.kind, SlcanLine::Kind::kFrame);
  EXPECT_EQ(l.frame, make_can_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}));
  ASSERT_TRUE(parse_slcan_line("t1234DEADBEEF1A2B", l, err)) << "with the adapter's timestamp: " << err;
  EXPECT_EQ(l.frame.dlc, 4);
  ASSERT_TRUE(parse_slcan_line("T18FF0A50102", l, err)) << err;
  EXPECT_TRUE(l.frame.extended);
  EXPECT_EQ(l.frame.id, 0x18FF0A50u);
  ASSERT_TRUE(parse_slcan_line("r1008", l, err)) << err;
  EXPECT_TRUE(l.frame.remote);
  EXPECT_EQ(l.frame.dlc, 8);
  ASSERT_TRUE(parse_slcan_line("", l, err));
  EXPECT_EQ(l.kind, SlcanLine::Kind::kAck);
  ASSERT_TRUE(parse_slcan_line("\a", l, err));
  EXPECT_EQ(l.kind, SlcanLine::Kind::kNack);
  ASSERT_TRUE(parse_slcan_line("z", l, err));
  EXPECT_EQ(l.kind, SlcanLine::Kind::kTxAck);
  ASSERT_TRUE(parse_slcan_line("F88", l, err));
  EXPECT_EQ(l.kind, SlcanLine::Kind::kStatus);
  EXPECT_EQ(l.status_flags, slcan_status::kBusError | slcan_status::kDataOverrun);
  ASSERT_TRUE(parse_slcan_line("S6", l, err));
  EXPECT_EQ(l.kind, SlcanLine::Kind::kCommand);
}

TEST(SlcanCodec, RefusesMalformedFramesSayingWhere) {
  const std::pair<const char*, const char*> cases[] = {
      {"t12", "line ends at character 4, expected 3 hex digits"},
      {"t12G4", "character 4 'G' is not a hex digit"},
      {"t1239", "character 5: expected a data length 0..8"},
      {"t1232AB", "line ends at character 8, expected 2 hex digits"},
      {"t1231ABC", "expected 7 characters for dlc 1, got 8"},
      {"T2000000000", "identifier 20000000 does not fit 29 bits"},
      {"t8000", "identifier 800 does not fit 11 bits"},
  };
  for (const auto& [line, error] : cases) {
    SlcanLine l;
    std::string err;
    EXPECT_FALSE(parse_slcan_line(line, l, err)) << line;
    EXPECT_EQ(err, error) << line;
  }
}

TEST(SlcanLineSplitter, SplitsOnCrAndBelAndDropsOverlongLines) {
  SlcanLineSplitter s;
  std::vector<std::string> lines;
  s.feed("t1230\rt12", lines);
  s.feed("31AA\r\a\r\n", lines);
  s.feed(std::string(100, 'x') + "\rz\r", lines);
  EXPECT_EQ(lines, (std::vector<std::string>{"t1230", "t1231AA", "\a", "", "z"}));
  EXPECT_EQ(s.overlong(), 1u);
}

TEST(SlcanLineSplitter, AFrameWhoseCarriageReturnWasLostDoesNotTakeTheNextFrameWithIt) {
  SlcanLineSplitter splitter;
  std::vector<std::string> lines;
  // A cut frame, garbage, and a frame overlong by its lost CR, each glued to a good frame.
  splitter.feed("t12t1232AABB\rxyzT123456781CC\rt12345678DEADBEEF0000111122223333t1230\rV1013\r", lines);
  const std::vector<std::string> expected = {"t12", "t1232AABB", "xyz", "T123456781CC", "t1230", "V1013"};
  EXPECT_EQ(lines, expected);
  EXPECT_EQ(splitter.overlong(), 1u);
}

TEST(SlcanBitrates, FollowLawicelsTable) {
  EXPECT_EQ(slcan_bitrate_command(10000), "S0");
  EXPECT_EQ(slcan_bitrate_command(500000), "S6");
  EXPECT_EQ(slcan_bitrate_command(1000000), "S8");
  EXPECT_FALSE(slcan_bitrate_command(300000));
}

/// A scripted slcan adapter on the master end of a pty: answers each command from `answers`
/// (by command text; CR when not listed) and records what it was sent.
struct FakeAdapter {
  testing::PtyPort pty;
  std::vector<std::string> received;

  void answer_commands(int n, const std::map<std::string, std::string>& answers = {}) {
    for (int i = 0; i < n; ++i) {
      const std::string line = pty.read_line(2000);
      received.push_back(line);
      const auto it = answers.find(line);
      pty.write(it == answers.end() ? "\r" : it->second);
    }
  }
};

SlcanOptions options_for(const std::string& device, int bitrate = 500000) {
  SlcanOptions o;
  o.device = device;
  o.bitrate_bps = bitrate;
  o.ack_timeout_s = 0.3;
  return o;
}

TEST(SlcanBus, OpensWithBitrateAndChannelCommandsAndExchangesFrames) {
  FakeAdapter adapter;
  core::SimClock clock(42.0);
  auto opener = std::async(std::launch::async, [&] { return std::make_unique<SlcanBus>(options_for(adapter.pty.device(), 250000), clock); });
  adapter.answer_commands(3);
  auto bus = opener.get();
  EXPECT_EQ(adapter.received, (std::vector<std::string>{"C", "S5", "O"}));
  EXPECT_EQ(bus->name(), "slcan:" + adapter.pty.device() + "@250000");

  ASSERT_EQ(bus->send(make_can_frame(0x100, {0x01, 0x02})), CanStatus::kOk);
  ASSERT_EQ(bus->send(make_can_frame(0x18FF0A50, {0x02, 0x00, 0x99}, true)), CanStatus::kOk);
  EXPECT_EQ(adapter.pty.read_line(1000), "t1002" "0102");
  EXPECT_EQ(adapter.pty.read_line(1000), "T18FF0A503020099");
  EXPECT_EQ(bus->send(make_can_frame(0x800, {})), CanStatus::kInvalid);

  // The adapter acknowledges the transmits, reports a frame, a bad line, its error flags, and
  // refuses something: only the frame and the error frame come out of receive().
  adapter.pty.write("z\rz\rt2008" "0102030405060708\rtXYZ\rF88\r\a");
  CanFrame f;
  ASSERT_EQ(bus->receive(f, 1.0), CanStatus::kOk);
  EXPECT_EQ(f, make_can_frame(0x200, {1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_DOUBLE_EQ(f.timestamp_s, 42.0) << "stamped on the bus's clock";
  ASSERT_EQ(bus->receive(f, 1.0), CanStatus::kOk);
  EXPECT_TRUE(f.error);
  EXPECT_EQ(f.id, can_error::kController | can_error::kBusError);
  EXPECT_EQ(bus->receive(f, 0.05), CanStatus::kTimeout);
  const CanBusHealth h = bus->health();
  EXPECT_EQ(h.rx_frames, 1u);
  EXPECT_EQ(h.error_frames, 1u);
  EXPECT_EQ(h.rx_dropped, 1u) << "the malformed line";
  EXPECT_EQ(h.tx_frames, 2u);
  EXPECT_EQ(bus->refused(), 1u);

  bus->set_filters({{0x300, 0x7FF, false}});
  adapter.pty.write("t2000\rt3001FF\r");
  ASSERT_EQ(bus->receive(f, 1.0), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x300u);
  bus.reset();
  EXPECT_EQ(adapter.pty.read_line(1000), "C") << "closing the bus closes the channel";
}

TEST(SlcanBus, ListenOnlyOpensWithL) {
  FakeAdapter adapter;
  core::SimClock clock;
  SlcanOptions o = options_for(adapter.pty.device());
  o.listen_only = true;
  auto opener = std::async(std::launch::async, [&] { return std::make_unique<SlcanBus>(o, clock); });
  adapter.answer_commands(3);
  opener.get();
  EXPECT_EQ(adapter.received.back(), "L");
}

TEST(SlcanBus, AnAdapterThatRefusesTheBitrateIsNamed) {
  FakeAdapter adapter;
  core::SimClock clock;
  auto opener = std::async(std::launch::async, [&] { return std::make_unique<SlcanBus>(options_for(adapter.pty.device()), clock); });
  adapter.answer_commands(2, {{"S6", "\a"}});
  try {
    opener.get();
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "slcan:" + adapter.pty.device() + "@500000: adapter refused 'S6' (answered BEL)");
  }
}

TEST(SlcanBus, ASilentDeviceIsNamed) {
  testing::PtyPort silent;
  core::SimClock clock;
  try {
    SlcanBus bus(options_for(silent.device()), clock);
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(": no answer to 'S6' within 0.3"), std::string::npos) << e.what();
  }
}

TEST(SlcanBus, AnUnsupportedSerialBaudIsRefusedWithItsRateNotRoundedUp) {
  FakeAdapter adapter;
  core::SimClock clock;
  SlcanOptions o = options_for(adapter.pty.device());
  o.serial_baud = 100000;  // between 57600 and 115200: once silently run at 115200
  try {
    SlcanBus bus(o, clock);
    FAIL() << "opened at 100000 baud";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "slcan:" + adapter.pty.device() +
                                         "@500000: serial baud 100000 is not supported; use one of 9600, 19200, "
                                         "38400, 57600, 115200, 230400, 460800, 921600");
  }
}

TEST(SlcanBus, PollsTheAdaptersStatusAtItsPeriodAndItsBusErrorsComeOutAsErrorFrames) {
  FakeAdapter adapter;
  core::SimClock clock(10.0);
  SlcanOptions o = options_for(adapter.pty.device());
  o.status_period_s = 0.5;
  auto opener = std::async(std::launch::async, [&] { return std::make_unique<SlcanBus>(o, clock); });
  adapter.answer_commands(3);
  auto bus = opener.get();
  CanFrame f;
  // The first receive asks at once; the adapter reports a bus error and error passive.
  EXPECT_EQ(bus->receive(f, 0.0), CanStatus::kTimeout);
  EXPECT_EQ(adapter.pty.read_line(1000), "F");
  adapter.pty.write("FA0\r");
  ASSERT_EQ(bus->receive(f, 1.0), CanStatus::kOk);
  EXPECT_TRUE(f.error);
  EXPECT_EQ(f.id, can_error::kController | can_error::kBusError);
  EXPECT_EQ(f.data[1], slcan_status::kBusError | slcan_status::kErrorPassive);
  EXPECT_EQ(bus->status_requests(), 1u);
  // Within the period: no second request.
  clock.set(10.4);
  EXPECT_EQ(bus->receive(f, 0.05), CanStatus::kTimeout);
  EXPECT_EQ(bus->status_requests(), 1u);
  // At the period: asked again; all clear (F00) is no error frame.
  clock.set(10.5);
  EXPECT_EQ(bus->receive(f, 0.0), CanStatus::kTimeout);
  EXPECT_EQ(adapter.pty.read_line(1000), "F");
  adapter.pty.write("F00\r");
  EXPECT_EQ(bus->receive(f, 0.2), CanStatus::kTimeout);
  EXPECT_EQ(bus->status_requests(), 2u);
  EXPECT_EQ(bus->health().error_frames, 1u);
}

// The real peer: python-can's slcan interface on the other end of a null-modem pty pair.
TEST(SlcanBus, ExchangesFramesBothWaysWithPythonCan) {
  if (!testing::executable("/usr/bin/python3")) GTEST_SKIP() << "/usr/bin/python3 not installed";
  if (testing::run_process("/usr/bin/python3 -c 'import can.interfaces.slcan, serial' 2>&1").exit_code != 0) {
    GTEST_SKIP() << "python-can or pyserial missing for /usr/bin/python3 (Debian python3-can, python3-serial)";
  }
  testing::PtyLink link;
  const std::string script = (testing::project_root() / "tests/drivers/slcan_peer.py").string();
  // python-can sends these; we must receive them as sent.
  const std::vector<std::string> from_python = {"123#DEADBEEF", "18FF0A50#020599", "7FF#", "100#R4", "000#0001020304050607"};
  // we send these; python-can must receive them as sent.
  const std::vector<CanFrame> from_us = {make_can_frame(0x201, {0x10, 0x20, 0x30}), make_can_frame(0x1ABCDEF0, {0xFF}, true),
                                         make_can_frame(0x000, {})};
  std::string cmd = "/usr/bin/python3 " + script + " " + link.end_b() + " " + std::to_string(from_us.size());
  for (const auto& s : from_python) cmd += " '" + s + "'";
  FILE* peer = ::popen((cmd + " 2>&1").c_str(), "r");
  ASSERT_NE(peer, nullptr);
  auto next_json = [&] {
    char line[1024];
    if (!std::fgets(line, sizeof line, peer)) return nlohmann::json{{"error", "peer closed"}};
    try {
      return nlohmann::json::parse(line);
    } catch (const std::exception&) {
      return nlohmann::json{{"error", std::string("not JSON: ") + line}};
    }
  };
  auto finish = [&] { return ::pclose(peer); };
  nlohmann::json j = next_json();
  if (!j.contains("listening")) {
    finish();
    FAIL() << j.dump();
  }

  core::SteadyClock clock;
  SlcanOptions o;
  o.device = link.end_a();
  o.bitrate_bps = 500000;
  o.ack_timeout_s = 5.0;
  SlcanBus bus(o, clock);
  j = next_json();
  EXPECT_EQ(j.value("commands", nlohmann::json()), (nlohmann::json{"C", "S6", "O"})) << j.dump();
  j = next_json();
  ASSERT_TRUE(j.contains("ready")) << j.dump();

  for (const auto& f : from_us) ASSERT_EQ(bus.send(f), CanStatus::kOk);
  std::vector<std::string> got;
  CanFrame f;
  while (got.size() < from_python.size() && bus.receive(f, 5.0) == CanStatus::kOk) got.push_back(to_string(f));
  EXPECT_EQ(got, from_python);
  for (const auto& sent : from_us) {
    j = next_json();
    ASSERT_FALSE(j.contains("error")) << j.dump();
    EXPECT_EQ(j["id"].get<std::uint32_t>(), sent.id);
    EXPECT_EQ(j["ext"].get<bool>(), sent.extended);
    EXPECT_EQ(j["rtr"].get<bool>(), false);
    EXPECT_EQ(j["dlc"].get<int>(), sent.dlc);
    CanFrame back = sent;
    EXPECT_EQ(j["data"].get<std::string>(), [&] {
      std::string hex;
      for (int i = 0; i < back.dlc; ++i) {
        char b[3];
        std::snprintf(b, sizeof b, "%02x", back.data[std::size_t(i)]);
        hex += b;
      }
      return hex;
    }());
  }
  EXPECT_EQ(finish(), 0);
  EXPECT_GE(bus.peer_commands(), 1u) << "python-can, a host too, sent its own 'O'";
}

}  // namespace
}  // namespace sleipnir::drivers
