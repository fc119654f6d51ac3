#include "sleipnir/drivers/socketcan.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace sleipnir::drivers {

static_assert(can_error::kBusOff == CAN_ERR_BUSOFF && can_error::kController == CAN_ERR_CRTL &&
                  can_error::kRestarted == CAN_ERR_RESTARTED,
              "error classes mirror <linux/can/error.h>");

bool socketcan_available(std::string& reason) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    reason = std::string("socket(AF_CAN, SOCK_RAW, CAN_RAW) failed: ") + std::strerror(errno);
    return false;
  }
  ::close(fd);
  reason.clear();
  return true;
}

SocketCanBus::SocketCanBus(std::string interface, const core::Clock& clock)
    : interface_(std::move(interface)), clock_(clock) {
  auto fail = [&](const std::string& what) {
    const std::string msg = name() + ": " + what + ": " + std::strerror(errno);
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(msg);
  };
  if (interface_.size() >= IFNAMSIZ) {
    throw std::runtime_error(name() + ": interface name longer than " + std::to_string(IFNAMSIZ - 1) + " characters");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd_ < 0) fail("socket(AF_CAN, SOCK_RAW, CAN_RAW)");
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface_.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) fail("no such CAN interface");
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) fail("CAN_RAW_ERR_FILTER");
  const int on = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) fail("SO_TIMESTAMP");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) fail("bind");
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

CanStatus SocketCanBus::send(const CanFrame& frame) {
  if (!is_valid(frame) || frame.error) return CanStatus::kInvalid;
  if (fd_ < 0) return CanStatus::kClosed;
  if (health_.bus_off) return CanStatus::kBusOff;
  can_frame f{};
  f.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u) | (frame.remote ? CAN_RTR_FLAG : 0u);
  f.can_dlc = frame.dlc;
  std::memcpy(f.data, frame.data.data(), 8);
  const ssize_t n = ::write(fd_, &f, sizeof f);
  if (n != ssize_t(sizeof f)) {
    if (errno == ENOBUFS || errno == EAGAIN) return CanStatus::kTimeout;
    if (errno == ENETDOWN) return CanStatus::kBusOff;
    return CanStatus::kIoError;
  }
  ++health_.tx_frames;
  return CanStatus::kOk;
}

CanStatus SocketCanBus::receive(CanFrame& out, double timeout_s) {
  if (fd_ < 0) return CanStatus::kClosed;
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_s <= 0 ? 0 : int(std::ceil(timeout_s * 1000.0)));
  if (r == 0) return CanStatus::kTimeout;
  if (r < 0) return errno == EINTR ? CanStatus::kTimeout : CanStatus::kIoError;
  can_frame f{};
  iovec iov{&f, sizeof f};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, 0);
  if (n < ssize_t(sizeof f)) return CanStatus::kIoError;
  last_kernel_time_s_ = 0.0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMP) {
      timeval tv{};
      std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
      last_kernel_time_s_ = double(tv.tv_sec) + 1e-6 * double(tv.tv_usec);
    }
  }
  out = CanFrame{};
  out.error = (f.can_id & CAN_ERR_FLAG) != 0;
  out.extended = !out.error && (f.can_id & CAN_EFF_FLAG) != 0;
  out.remote = !out.error && (f.can_id & CAN_RTR_FLAG) != 0;
  out.id = out.error ? (f.can_id & CAN_ERR_MASK) : out.extended ? (f.can_id & CAN_EFF_MASK) : (f.can_id & CAN_SFF_MASK);
  out.dlc = f.can_dlc > 8 ? 8 : f.can_dlc;
  std::memcpy(out.data.data(), f.data, 8);
  // Kernel time is the wall clock; the frame carries the bus clock's time of receipt.
  out.timestamp_s = clock_.now_s();
  if (out.error) {
    ++health_.error_frames;
    if (out.id & CAN_ERR_BUSOFF) health_.bus_off = true;
    if (out.id & CAN_ERR_RESTARTED) health_.bus_off = false;
  } else {
    ++health_.rx_frames;
  }
  return CanStatus::kOk;
}

void SocketCanBus::set_filters(const std::vector<CanFilter>& filters) {
  std::vector<can_filter> k;
  for (const auto& f : filters) {
    can_filter c{};
    c.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u);
    c.can_mask = f.mask | CAN_EFF_FLAG;  // the format must match, as CanFilter::matches() says
    k.push_back(c);
  }
  if (k.empty()) {  // accept everything again
    can_filter all{0, 0};
    k.push_back(all);
  }
  ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, k.data(), socklen_t(k.size() * sizeof(can_filter)));
}

}  // namespace sleipnir::drivers
