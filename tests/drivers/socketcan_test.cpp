#include "sleipnir/drivers/socketcan.hpp"

#include <gtest/gtest.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>

#include "fake_can_socket.hpp"

namespace sleipnir::drivers {
namespace {

// Where the kernel has no CAN support, opening says so with the kernel's reason.
TEST(SocketCan, OpeningNamesTheInterfaceAndTheKernelsReason) {
  core::SteadyClock clock;
  std::string reason;
  const bool available = socketcan_available(reason);
  try {
    SocketCanBus bus("nosuchcan9", clock);
    FAIL() << "opened a missing interface";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("socketcan:nosuchcan9: ", 0), 0u) << what;
    if (available) {
      EXPECT_NE(what.find("no such CAN interface"), std::string::npos) << what;
    } else {
      EXPECT_NE(what.find("socket(AF_CAN, SOCK_RAW, CAN_RAW): "), std::string::npos) << what;
      EXPECT_NE(what.find(reason.substr(reason.find(": ") + 2)), std::string::npos) << what << " vs " << reason;
    }
  }
}

/// vcan0 when the kernel has SocketCAN and the interface exists; else skips with the reason.
#define REQUIRE_VCAN0()                                                                                     \
  do {                                                                                                      \
    std::string reason;                                                                                     \
    if (!socketcan_available(reason)) GTEST_SKIP() << "SocketCAN unavailable on this kernel: " << reason;   \
    if (if_nametoindex("vcan0") == 0) {                                                                     \
      GTEST_SKIP() << "no vcan0 interface (modprobe vcan; ip link add dev vcan0 type vcan; ip link set up vcan0)"; \
    }                                                                                                       \
  } while (0)

TEST(SocketCan, FramesGoBetweenTwoSocketsOnVcan) {
  REQUIRE_VCAN0();
  core::SimClock clock(7.0);
  SocketCanBus a("vcan0", clock), b("vcan0", clock);
  ASSERT_EQ(a.send(make_can_frame(0x123, {1, 2, 3})), CanStatus::kOk);
  ASSERT_EQ(a.send(make_can_frame(0x18FF0A50, {9}, true)), CanStatus::kOk);
  CanFrame r = make_can_frame(0x100, {});
  r.remote = true;
  r.dlc = 2;
  ASSERT_EQ(a.send(r), CanStatus::kOk);
  CanFrame f;
  ASSERT_EQ(b.receive(f, 1.0), CanStatus::kOk);
  EXPECT_EQ(f, make_can_frame(0x123, {1, 2, 3}));
  EXPECT_DOUBLE_EQ(f.timestamp_s, 7.0);
  EXPECT_GT(b.last_kernel_time_s(), 1.0e9) << "the kernel's receive time (SO_TIMESTAMP)";
  ASSERT_EQ(b.receive(f, 1.0), CanStatus::kOk);
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x18FF0A50u);
  ASSERT_EQ(b.receive(f, 1.0), CanStatus::kOk);
  EXPECT_TRUE(f.remote);
  EXPECT_EQ(b.receive(f, 0.05), CanStatus::kTimeout);
  EXPECT_EQ(a.send(make_can_frame(0x800, {})), CanStatus::kInvalid);
}

TEST(SocketCan, KernelFiltersSelectByIdMaskAndFormat) {
  REQUIRE_VCAN0();
  core::SimClock clock;
  SocketCanBus a("vcan0", clock), b("vcan0", clock);
  b.set_filters({{0x200, 0x7F0, false}});
  a.send(make_can_frame(0x100, {}));
  a.send(make_can_frame(0x201, {}));
  a.send(make_can_frame(0x201, {}, true));
  a.send(make_can_frame(0x20F, {}));
  std::vector<std::uint32_t> got;
  CanFrame f;
  while (b.receive(f, 0.1) == CanStatus::kOk) got.push_back(f.id);
  EXPECT_EQ(got, (std::vector<std::uint32_t>{0x201, 0x20F}));
}

// The same code over a stand-in for the kernel's socket layer (tests/support/fake_can_socket.hpp):
// only for the kernel's error paths, which a real transport cannot be made to take (a refused
// filter list, error frames, bus-off and restart; vcan sends no error frames). These run everywhere.

TEST(SocketCanOverAStandIn, FiltersReachTheKernelAsCanFiltersAndARefusalIsReported) {
  core::SimClock clock;
  testing::FakeCanSocket kernel;
  SocketCanBus bus("can0", clock, kernel);
  bus.set_filters({{0x200, 0x7F0, false}, {0x18FF0A50, 0x1FFFFFFF, true}});
  ASSERT_EQ(kernel.filters.size(), 1u);
  ASSERT_EQ(kernel.filters[0].size(), 2u);
  EXPECT_EQ(kernel.filters[0][0].can_id, 0x200u);
  EXPECT_EQ(kernel.filters[0][0].can_mask, 0x7F0u | CAN_EFF_FLAG) << "the id format must match";
  EXPECT_EQ(kernel.filters[0][1].can_id, 0x18FF0A50u | CAN_EFF_FLAG);
  bus.set_filters({});
  ASSERT_EQ(kernel.filters.size(), 2u);
  EXPECT_EQ(kernel.filters[1][0].can_mask, 0u) << "no filters: accept everything";

  // More than the kernel takes (CAN_RAW_FILTER_MAX, 512): the kernel's EINVAL, with the count.
  std::vector<CanFilter> many(513, CanFilter{0x100, 0x7FF, false});
  try {
    bus.set_filters(many);
    FAIL() << "513 filters accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "socketcan:can0: setsockopt(CAN_RAW_FILTER) with 513 filters: Invalid argument (the previous filters "
              "stay in force)");
  }
  kernel.filter_errno = ENOMEM;
  EXPECT_THROW(bus.set_filters({{0x100, 0x7FF, false}}), std::runtime_error);
  EXPECT_EQ(kernel.filters.size(), 2u) << "nothing the kernel refused was recorded as in force";
}

TEST(SocketCanOverAStandIn, ErrorFramesComeOutAndBusOffStopsSendingUntilTheRestart) {
  core::SimClock clock(5.0);
  testing::FakeCanSocket kernel;
  SocketCanBus bus("can0", clock, kernel);
  ASSERT_EQ(bus.send(make_can_frame(0x100, {1})), CanStatus::kOk);
  ASSERT_EQ(kernel.written.size(), 1u);
  EXPECT_EQ(kernel.written[0].can_id, 0x100u);

  can_frame data{};
  data.can_id = 0x200;
  data.can_dlc = 2;
  data.data[0] = 0xAB;
  kernel.deliver(data);
  kernel.deliver_error(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE);
  CanFrame f;
  ASSERT_EQ(bus.receive(f, 0.0), CanStatus::kOk);
  EXPECT_EQ(f, make_can_frame(0x200, {0xAB, 0x00}));
  EXPECT_DOUBLE_EQ(f.timestamp_s, 5.0);
  EXPECT_DOUBLE_EQ(bus.last_kernel_time_s(), 1700000000.25) << "SO_TIMESTAMP read from the control message";
  ASSERT_EQ(bus.receive(f, 0.0), CanStatus::kOk);
  EXPECT_TRUE(f.error);
  EXPECT_EQ(f.id, can_error::kController);
  EXPECT_EQ(f.data[1], CAN_ERR_CRTL_RX_PASSIVE);
  EXPECT_FALSE(bus.health().bus_off) << "error passive is not bus-off";

  kernel.go_bus_off();
  ASSERT_EQ(bus.receive(f, 0.0), CanStatus::kOk);
  EXPECT_TRUE(f.error);
  EXPECT_EQ(f.id, can_error::kBusOff);
  EXPECT_TRUE(bus.health().bus_off);
  EXPECT_EQ(bus.send(make_can_frame(0x100, {2})), CanStatus::kBusOff);
  EXPECT_EQ(kernel.written.size(), 1u) << "nothing written while bus-off";
  EXPECT_EQ(bus.receive(f, 0.0), CanStatus::kTimeout);

  kernel.restart();
  ASSERT_EQ(bus.receive(f, 0.0), CanStatus::kOk);
  EXPECT_EQ(f.id, can_error::kRestarted);
  EXPECT_FALSE(bus.health().bus_off);
  EXPECT_EQ(bus.send(make_can_frame(0x100, {3})), CanStatus::kOk);
  EXPECT_EQ(kernel.written.size(), 2u);
  const auto h = bus.health();
  EXPECT_EQ(h.error_frames, 3u);
  EXPECT_EQ(h.rx_frames, 1u);
}

TEST(SocketCanOverAStandIn, AMissingInterfaceIsNamedWithTheKernelsReason) {
  core::SimClock clock;
  testing::FakeCanSocket kernel;
  try {
    SocketCanBus bus("nosuch0", clock, kernel);
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "socketcan:nosuch0: no such CAN interface: No such device");
  }
  EXPECT_TRUE(kernel.closed) << "the socket is closed when opening fails";
}

}  // namespace
}  // namespace sleipnir::drivers
