#include "sleipnir/drivers/memory_can_bus.hpp"

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"

namespace sleipnir::drivers {
namespace {

TEST(MemoryCanBus, EveryOtherNodeReceivesInOrderStampedOnTheClock) {
  core::SimClock clock(10.0);
  MemoryCanNetwork net(clock);
  auto a = net.attach("computer");
  auto b = net.attach("ecu");
  auto c = net.attach("logger");
  EXPECT_EQ(a->name(), "memory:computer");
  ASSERT_EQ(a->send(make_can_frame(0x100, {1})), CanStatus::kOk);
  clock.advance(0.02);
  ASSERT_EQ(a->send(make_can_frame(0x101, {2})), CanStatus::kOk);
  CanFrame f;
  EXPECT_EQ(a->receive(f, 0.0), CanStatus::kTimeout) << "a node does not hear itself";
  for (auto* node : {b.get(), c.get()}) {
    ASSERT_EQ(node->receive(f, 0.0), CanStatus::kOk);
    EXPECT_EQ(f.id, 0x100u);
    EXPECT_DOUBLE_EQ(f.timestamp_s, 10.0);
    ASSERT_EQ(node->receive(f, 0.0), CanStatus::kOk);
    EXPECT_EQ(f.id, 0x101u);
    EXPECT_DOUBLE_EQ(f.timestamp_s, 10.02);
    EXPECT_EQ(node->receive(f, 0.0), CanStatus::kTimeout);
  }
  EXPECT_EQ(a->health().tx_frames, 2u);
  EXPECT_EQ(b->health().rx_frames, 2u);
}

TEST(MemoryCanBus, FiltersSelectByIdMaskAndFormat) {
  core::SimClock clock;
  MemoryCanNetwork net(clock);
  auto tx = net.attach("tx");
  auto rx = net.attach("rx");
  rx->set_filters({{0x200, 0x7F0, false}, {0x18FF0A50, 0x1FFFFFFF, true}});
  tx->send(make_can_frame(0x100, {}));
  tx->send(make_can_frame(0x201, {}));
  tx->send(make_can_frame(0x20F, {}));
  tx->send(make_can_frame(0x201, {}, true));  // extended 0x201: format differs
  tx->send(make_can_frame(0x18FF0A50, {}, true));
  std::vector<std::uint32_t> got;
  CanFrame f;
  while (rx->receive(f, 0.0) == CanStatus::kOk) got.push_back(f.id);
  EXPECT_EQ(got, (std::vector<std::uint32_t>{0x201, 0x20F, 0x18FF0A50}));
}

TEST(MemoryCanBus, RefusesMalformedFrames) {
  core::SimClock clock;
  MemoryCanNetwork net(clock);
  auto a = net.attach("a");
  CanFrame f = make_can_frame(0x800, {});
  EXPECT_EQ(a->send(f), CanStatus::kInvalid);
  f = make_can_frame(0x100, {});
  f.dlc = 9;
  EXPECT_EQ(a->send(f), CanStatus::kInvalid);
  EXPECT_EQ(a->send(make_can_frame(0x1FFFFFFF, {}, true)), CanStatus::kOk);
}

TEST(MemoryCanBus, BusOffIsReportedAndStopsTransmission) {
  core::SimClock clock(1.0);
  MemoryCanNetwork net(clock);
  auto a = net.attach("a");
  auto b = net.attach("b");
  net.set_bus_off(true);
  EXPECT_TRUE(a->health().bus_off);
  EXPECT_EQ(a->send(make_can_frame(0x100, {})), CanStatus::kBusOff);
  CanFrame f;
  ASSERT_EQ(b->receive(f, 0.0), CanStatus::kOk);
  EXPECT_TRUE(f.error);
  EXPECT_EQ(f.id & can_error::kBusOff, can_error::kBusOff);
  EXPECT_EQ(b->health().error_frames, 1u);
  net.set_bus_off(false);
  EXPECT_EQ(a->send(make_can_frame(0x100, {})), CanStatus::kOk);
}

TEST(MemoryCanBus, AFullQueueDropsTheOldestAndCountsIt) {
  core::SimClock clock;
  MemoryCanNetwork net(clock, 3);
  auto a = net.attach("a");
  auto b = net.attach("b");
  for (std::uint8_t i = 0; i < 5; ++i) a->send(make_can_frame(0x100, {i}));
  EXPECT_EQ(b->pending(), 3u);
  EXPECT_EQ(b->health().rx_dropped, 2u);
  CanFrame f;
  b->receive(f, 0.0);
  EXPECT_EQ(f.data[0], 2);
}

TEST(CanBusSpec, MalformedBusStringsAreRefusedWithTheReason) {
  core::SimClock clock;
  auto message = [&](const std::string& spec) {
    try {
      open_can_bus(spec, clock);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    } catch (const std::exception& e) {
      return std::string("other: ") + e.what();
    }
    return std::string("opened");
  };
  EXPECT_EQ(message("can0"), "can0: bus must be 'socketcan:IFACE' or 'slcan:DEVICE@BITRATE'");
  EXPECT_EQ(message("slcan:/dev/ttyACM0"),
            "slcan:/dev/ttyACM0: slcan bus needs a bitrate: 'slcan:DEVICE@BITRATE', e.g. slcan:/dev/ttyACM0@500000");
  EXPECT_EQ(message("slcan:/dev/ttyACM0@fast"), "slcan:/dev/ttyACM0@fast: bitrate 'fast' is not a whole number of bit/s");
  EXPECT_EQ(message("slcan:/dev/ttyACM0@300000"),
            "slcan:/dev/ttyACM0@300000: slcan has no bitrate 300000 bit/s; use one of 10000, 20000, 50000, 100000, "
            "125000, 250000, 500000, 800000, 1000000");
  EXPECT_EQ(message("usb:0"), "usb:0: unknown bus kind 'usb'; use socketcan:IFACE or slcan:DEVICE@BITRATE");
  EXPECT_EQ(message("slcan:/nonexistent/tty@500000").rfind("other: slcan:/nonexistent/tty@500000: /nonexistent/tty: cannot open", 0), 0u)
      << message("slcan:/nonexistent/tty@500000");
}

}  // namespace
}  // namespace sleipnir::drivers
