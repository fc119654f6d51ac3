// The emulated USB-CAN adapter (sim/slcan_adapter.hpp): its answers line by line on a memory
// stream, and the real drivers::SlcanBus opening it through a pseudo-terminal (libserial).

#include "sleipnir/sim/slcan_adapter.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <future>
#include <mutex>
#include <thread>

#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/drivers/pseudo_terminal.hpp"

namespace sleipnir::sim {
namespace {

using namespace sleipnir::drivers;

CanFrame frame(std::uint32_t id, std::vector<std::uint8_t> data, bool extended = false) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.dlc = std::uint8_t(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) f.data[i] = data[i];
  return f;
}

// The adapter on a memory stream: what the test pushes is the host's line, take_written() its answers.
struct LineRig {
  core::SimClock clock;
  MemoryCanNetwork net{clock};
  std::unique_ptr<MemoryCanNode> adapter_node = net.attach("adapter"), peer = net.attach("peer");
  MemoryStream line{"usb"};
  SlcanAdapterEmulator adapter{line, *adapter_node};

  std::string say(const std::string& host_bytes) {
    line.push(host_bytes);
    adapter.step();
    const auto w = line.take_written();
    return {w.begin(), w.end()};
  }
};

TEST(SlcanAdapter, AnswersLikeALawicelAdapterCrAcceptsBelRefuses) {
  struct Case {
    const char* name;
    std::vector<std::pair<std::string, std::string>> exchange;  // host line, adapter's answer
  };
  const Case cases[] = {
      {"open needs a bitrate", {{"O\r", "\a"}, {"L\r", "\a"}, {"S6\r", "\r"}, {"O\r", "\r"}}},
      {"bitrate S0..S8 only, and only while closed", {{"S9\r", "\a"}, {"S8\r", "\r"}, {"O\r", "\r"}, {"S4\r", "\a"}}},
      {"open twice is refused", {{"S6\r", "\r"}, {"O\r", "\r"}, {"O\r", "\a"}, {"L\r", "\a"}}},
      {"close when closed is refused", {{"C\r", "\a"}, {"S6\r", "\r"}, {"O\r", "\r"}, {"C\r", "\r"}, {"C\r", "\a"}}},
      {"a frame while closed is refused", {{"t1230\r", "\a"}, {"S6\r", "\r"}, {"O\r", "\r"}, {"t1230\r", "z\r"}}},
      {"extended frames are acknowledged with Z", {{"S6\r", "\r"}, {"O\r", "\r"}, {"T18FF0A50102\r", "Z\r"}}},
      {"listen only transmits nothing", {{"S6\r", "\r"}, {"L\r", "\r"}, {"t1230\r", "\a"}}},
      {"malformed frames are refused", {{"S6\r", "\r"}, {"O\r", "\r"}, {"t12G4\r", "\a"}, {"t8000\r", "\a"}, {"t1231AA\r", "z\r"}}},
      {"version, serial number and status", {{"V\r", "V1013\r"}, {"N\r", "NSLEI\r"}, {"F\r", "\a"}, {"S6\r", "\r"}, {"O\r", "\r"}, {"F\r", "F00\r"}}},
      {"unknown commands are refused", {{"Q\r", "\a"}, {"s031C\r", "\a"}, {"X\r", "\a"}}},
      {"timestamps only while closed", {{"Z1\r", "\r"}, {"S6\r", "\r"}, {"O\r", "\r"}, {"Z0\r", "\a"}}},
      {"empty lines and NUL bytes are ignored", {{"\r\r", ""}, {"S6\r\r", "\r"}, {std::string("\0O\r", 3), "\r"}}},
  };
  for (const auto& c : cases) {
    LineRig rig;
    for (const auto& [host, answer] : c.exchange) EXPECT_EQ(rig.say(host), answer) << c.name << ": after " << host;
  }
}

TEST(SlcanAdapter, BridgesFramesBothWaysOnlyWhileOpen) {
  LineRig rig;
  rig.peer->send(frame(0x100, {1}));  // before open: the closed adapter discards it
  EXPECT_EQ(rig.say("S6\rO\r"), "\r\r");
  EXPECT_EQ(rig.adapter.bitrate_bps(), 500000);
  EXPECT_EQ(rig.adapter.counters().bus_dropped, 1u);

  EXPECT_EQ(rig.say("t1234DEADBEEF\rT18FF0A50102\r"), "z\rZ\r");
  CanFrame got;
  ASSERT_EQ(rig.peer->receive(got, 0.0), CanStatus::kOk);
  EXPECT_EQ(got, frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}));
  ASSERT_EQ(rig.peer->receive(got, 0.0), CanStatus::kOk);
  EXPECT_EQ(got, frame(0x18FF0A50, {0x02}, true));

  rig.peer->send(frame(0x7FF, {0x01, 0x02, 0x03}));
  rig.peer->send(frame(0x1ABCDEF0, {}, true));
  EXPECT_EQ(rig.say(""), "t7FF3010203\rT1ABCDEF00\r");
  EXPECT_EQ(rig.adapter.counters().frames_to_bus, 2u);
  EXPECT_EQ(rig.adapter.counters().frames_to_host, 2u);

  EXPECT_EQ(rig.say("C\r"), "\r");
  rig.peer->send(frame(0x200, {}));
  EXPECT_EQ(rig.say(""), "") << "a closed adapter forwards nothing";
}

TEST(SlcanAdapter, TimestampsAreMillisecondsWrappingAtOneMinute) {
  LineRig rig;
  EXPECT_EQ(rig.say("Z1\rS6\rO\r"), "\r\r\r");
  rig.clock.set(61.25);  // 61250 ms -> 1250 = 0x04E2
  rig.peer->send(frame(0x123, {0xAB}));
  EXPECT_EQ(rig.say(""), "t1231AB04E2\r");
}

TEST(SlcanAdapter, OneBadLineDoesNotLoseTheRest) {
  LineRig rig;
  rig.say("S6\rO\r");
  EXPECT_EQ(rig.say("t12\rt1230\rt2222\r"), "\az\r\a");
  EXPECT_EQ(rig.adapter.counters().malformed, 2u) << "t12 is short, t2222 lacks its 2 data bytes";
  EXPECT_EQ(rig.adapter.counters().refused, 2u);
  EXPECT_EQ(rig.adapter.counters().frames_to_bus, 1u);
}

// The real driver against the emulator through a pseudo-terminal; the adapter steps on its own thread
// as the bench's real-time loop does. The emulator belongs to that thread (it is not thread-safe,
// and the bench never shares it): the test reads its state between two steps, through `between`.
struct PtyRig {
  core::SimClock clock;
  MemoryCanNetwork net{clock};
  std::unique_ptr<MemoryCanNode> adapter_node = net.attach("adapter"), peer = net.attach("peer");
  PseudoTerminal pty;
  SlcanAdapterEmulator adapter{pty, *adapter_node};
  std::mutex stepping;
  std::atomic<bool> stop{false};
  std::thread loop{[this] {
    while (!stop) {
      {
        const std::lock_guard lock(stepping);
        adapter.step();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }};
  template <class Read>
  auto between(Read read) {
    const std::lock_guard lock(stepping);
    return read(static_cast<const SlcanAdapterEmulator&>(adapter));
  }
  ~PtyRig() {
    stop = true;
    loop.join();
  }
};

TEST(SlcanAdapter, TheRealSlcanBusOpensItAndFramesPassBothWaysIntact) {
  PtyRig rig;
  SlcanOptions o;
  o.device = rig.pty.slave_path();
  o.bitrate_bps = 250000;
  SlcanBus bus(o, rig.clock);  // C (refused: closed), S5, O: throws if any answer were wrong
  ASSERT_TRUE(rig.between([](const auto& a) { return a.is_open(); }));
  EXPECT_EQ(rig.between([](const auto& a) { return a.bitrate_bps(); }), 250000);
  EXPECT_FALSE(rig.between([](const auto& a) { return a.listen_only(); }));

  const CanFrame out[] = {frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}), frame(0x18FF0A50, {1, 2, 3, 4, 5, 6, 7, 8}, true),
                          frame(0x000, {})};
  for (const auto& f : out) ASSERT_EQ(bus.send(f), CanStatus::kOk);
  std::vector<CanFrame> at_peer;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (at_peer.size() < 3 && std::chrono::steady_clock::now() < deadline) {
    CanFrame f;
    if (rig.peer->receive(f, 0.0) == CanStatus::kOk) at_peer.push_back(f);
    else std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(at_peer.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(at_peer[std::size_t(i)], out[i]) << i;

  rig.clock.set(3.5);
  const CanFrame in[] = {frame(0x7FF, {0x55}), frame(0x1FFFFFFF, {0xAA, 0xBB}, true)};
  for (const auto& f : in) rig.peer->send(f);
  for (const auto& expected : in) {
    CanFrame got;
    ASSERT_EQ(bus.receive(got, 2.0), CanStatus::kOk);
    EXPECT_EQ(got, expected);
    EXPECT_DOUBLE_EQ(got.timestamp_s, 3.5) << "stamped on the host's clock";
  }
  const auto counters = rig.between([](const auto& a) { return a.counters(); });
  EXPECT_EQ(counters.frames_to_bus, 3u);
  EXPECT_EQ(counters.frames_to_host, 2u);
  EXPECT_EQ(bus.refused(), 0u) << "every transmit was acknowledged";
  EXPECT_EQ(counters.refused, 1u) << "only the driver's opening C of a closed channel";
}

TEST(SlcanAdapter, ListenOnlyOpensWithLAndRefusesTransmits) {
  PtyRig rig;
  SlcanOptions o;
  o.device = rig.pty.slave_path();
  o.listen_only = true;
  SlcanBus bus(o, rig.clock);
  EXPECT_TRUE(rig.between([](const auto& a) { return a.listen_only(); }));
  rig.peer->send(frame(0x321, {9}));
  CanFrame got;
  ASSERT_EQ(bus.receive(got, 2.0), CanStatus::kOk);
  EXPECT_EQ(got, frame(0x321, {9}));
  ASSERT_EQ(bus.send(frame(0x100, {})), CanStatus::kOk);  // the driver does not wait for the answer ...
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (bus.refused() == 0 && std::chrono::steady_clock::now() < deadline) bus.receive(got, 0.05);
  EXPECT_EQ(bus.refused(), 1u) << "... but counts the BEL";
  EXPECT_EQ(rig.peer->receive(got, 0.0), CanStatus::kTimeout) << "nothing was transmitted";
}

TEST(SlcanAdapter, AHostThatStopsReadingLosesFramesNotTheAdapter) {
  core::SimClock clock;
  MemoryCanNetwork net{clock};
  auto adapter_node = net.attach("adapter"), peer = net.attach("peer");
  PseudoTerminal pty;
  SlcanAdapterEmulator adapter{pty, *adapter_node};
  {  // a host opens the channel and dies without closing it
    const int fd = ::open(pty.slave_path().c_str(), O_RDWR | O_NOCTTY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::write(fd, "S6\rO\r", 6), 6);
    ::close(fd);
  }
  for (int k = 0; k < 200 && !adapter.is_open(); ++k) {
    adapter.step();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(adapter.is_open());
  for (int k = 0; k < 100; ++k) {  // 8000 frames, about 180 kB of lines: more than a pty holds
    for (int i = 0; i < 80; ++i) peer->send(frame(0x123, {1, 2, 3, 4, 5, 6, 7, 8}));
    adapter.step();
  }
  // Reaching here is the proof that the adapter never waited: a write that waited for a reader
  // would wait for ever (nobody reads the pty), and ctest's timeout would fail the test.
  EXPECT_GT(adapter.counters().host_bytes_dropped, 0u);
  EXPECT_EQ(adapter.counters().frames_to_host, 8000u);

  // A host that comes back and asks for the status flags learns of the overrun after the backlog.
  const int fd = ::open(pty.slave_path().c_str(), O_RDWR | O_NOCTTY);
  ASSERT_GE(fd, 0);
  std::string seen;
  const auto drain = [&](int idle_ms) {
    for (;;) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, idle_ms) != 1) return;
      char buf[4096];
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n <= 0) return;
      seen.append(buf, std::size_t(n));
    }
  };
  drain(50);
  EXPECT_GT(seen.size(), 4000u) << "the backlog the pty held";
  ASSERT_EQ(::write(fd, "F\r", 2), 2);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (seen.find("F09\r") == std::string::npos && std::chrono::steady_clock::now() < deadline) {
    adapter.step();
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 5) == 1) {
      char buf[4096];
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) seen.append(buf, std::size_t(n));
    }
  }
  ::close(fd);
  EXPECT_NE(seen.find("F09\r"), std::string::npos)
      << "receive FIFO full + data overrun; commands " << adapter.counters().commands << " refused "
      << adapter.counters().refused << " malformed " << adapter.counters().malformed << " open " << adapter.is_open() << ", tail "
      << seen.substr(seen.size() > 60 ? seen.size() - 60 : 0);
}

}  // namespace
}  // namespace sleipnir::sim
