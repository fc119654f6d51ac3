#pragma once
// A stand-in for the kernel's SocketCAN (drivers::SocketCanSyscalls), for what no real transport
// produces on demand: the kernel refusing CAN_RAW_FILTER, error-passive and bus-off error frames,
// the controller's restart (vcan, where a kernel has it, never sends an error frame; this
// machine's kernel has no CAN at all). Frame exchange itself is tested over real transports
// (slcan through a pty; vcan in socketcan_test.cpp where the kernel has it). SocketCanBus's own
// code runs over it, from can_frame structs with their SO_TIMESTAMP up. The test queues frames (error frames among them) and reads what the
// bus wrote; setsockopt keeps the kernel's rules for CAN_RAW_FILTER (a whole number of filters,
// at most CAN_RAW_FILTER_MAX). Bridged to an in-memory bus node, a whole stack drives over it; while
// the controller is bus-off nothing crosses the bridge either way, as on a bus the controller has left.

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <sys/socket.h>
#include <sys/time.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include "sleipnir/drivers/socketcan.hpp"

namespace sleipnir::testing {

class FakeCanSocket final : public drivers::SocketCanSyscalls {
 public:
  /// `bridge`: frames it receives come out of the socket, frames written go to it (may be null).
  explicit FakeCanSocket(drivers::CanBus* bridge = nullptr) : bridge_(bridge) {}

  // What the test does.
  void deliver(const can_frame& f) { queue_.push_back(f); }
  /// An error frame of `error_class` (CAN_ERR_BUSOFF, CAN_ERR_CRTL, ...), with `detail` in data[1].
  void deliver_error(canid_t error_class, std::uint8_t detail = 0) {
    can_frame f{};
    f.can_id = CAN_ERR_FLAG | error_class;
    f.can_dlc = CAN_ERR_DLC;
    f.data[1] = detail;
    queue_.push_back(f);
  }
  /// The controller leaves the bus: a bus-off error frame, and nothing crosses the bridge.
  void go_bus_off() {
    deliver_error(CAN_ERR_BUSOFF);
    bus_off_ = true;
  }
  /// The controller restarts (ip link ... restart-ms): CAN_ERR_RESTARTED, and the bridge is back.
  void restart() {
    bus_off_ = false;
    deliver_error(CAN_ERR_RESTARTED);
  }
  int filter_errno = 0;                        // nonzero: CAN_RAW_FILTER fails with this errno
  std::vector<can_frame> written;              // what the bus sent
  std::vector<std::vector<can_filter>> filters;  // each CAN_RAW_FILTER the kernel accepted
  bool closed = false;

  // The system calls.
  int open_raw() override { return 7; }
  int interface_index(int, const std::string& name) override {
    if (name.rfind("nosuch", 0) == 0) {
      errno = ENODEV;
      return -1;
    }
    return 3;
  }
  int set_option(int, int level, int option, const void* value, socklen_t size) override {
    if (level == SOL_CAN_RAW && option == CAN_RAW_FILTER) {
      if (size % sizeof(can_filter) != 0 || size > CAN_RAW_FILTER_MAX * sizeof(can_filter)) {  // net/can/raw.c
        errno = EINVAL;
        return -1;
      }
      if (filter_errno != 0) {
        errno = filter_errno;
        return -1;
      }
      const auto* f = static_cast<const can_filter*>(value);
      filters.emplace_back(f, f + size / sizeof(can_filter));
    }
    return 0;
  }
  int bind_to(int, int) override { return 0; }
  int wait_readable(int, int) override {
    pull();
    return queue_.empty() ? 0 : 1;
  }
  ssize_t receive(int, msghdr& m) override {
    pull();
    if (queue_.empty()) {
      errno = EAGAIN;
      return -1;
    }
    std::memcpy(m.msg_iov[0].iov_base, &queue_.front(), sizeof(can_frame));
    queue_.pop_front();
    // The kernel's receive time, as SO_TIMESTAMP gives it.
    if (m.msg_control && m.msg_controllen >= CMSG_SPACE(sizeof(timeval))) {
      cmsghdr* c = CMSG_FIRSTHDR(&m);
      c->cmsg_level = SOL_SOCKET;
      c->cmsg_type = SO_TIMESTAMP;
      c->cmsg_len = CMSG_LEN(sizeof(timeval));
      const timeval tv{1700000000, 250000};
      std::memcpy(CMSG_DATA(c), &tv, sizeof tv);
      m.msg_controllen = CMSG_SPACE(sizeof(timeval));
    }
    return ssize_t(sizeof(can_frame));
  }
  ssize_t send(int, const can_frame& f) override {
    if (bus_off_) {
      errno = ENETDOWN;
      return -1;
    }
    written.push_back(f);
    if (bridge_) {
      drivers::CanFrame out;
      out.extended = (f.can_id & CAN_EFF_FLAG) != 0;
      out.remote = (f.can_id & CAN_RTR_FLAG) != 0;
      out.id = out.extended ? (f.can_id & CAN_EFF_MASK) : (f.can_id & CAN_SFF_MASK);
      out.dlc = f.can_dlc;
      std::memcpy(out.data.data(), f.data, 8);
      bridge_->send(out);
    }
    return ssize_t(sizeof f);
  }
  void close_fd(int) override { closed = true; }

 private:
  void pull() {
    if (!bridge_) return;
    drivers::CanFrame f;
    while (bridge_->receive(f, 0.0) == drivers::CanStatus::kOk) {
      if (bus_off_ || f.error) continue;  // off the bus: the frames on it are not seen
      can_frame k{};
      k.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u) | (f.remote ? CAN_RTR_FLAG : 0u);
      k.can_dlc = f.dlc;
      std::memcpy(k.data, f.data.data(), 8);
      queue_.push_back(k);
    }
  }

  drivers::CanBus* bridge_;
  std::deque<can_frame> queue_;
  bool bus_off_ = false;
};

}  // namespace sleipnir::testing
