#include "sleipnir/drivers/socketcan.hpp"

#include <gtest/gtest.h>

#include <net/if.h>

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

}  // namespace
}  // namespace sleipnir::drivers
