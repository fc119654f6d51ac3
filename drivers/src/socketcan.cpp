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

namespace {
class KernelSocketCan final : public SocketCanSyscalls {
 public:
  int open_raw() override { return ::socket(PF_CAN, SOCK_RAW, CAN_RAW); }
  int interface_index(int fd, const std::string& name) override {
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, name.c_str(), IFNAMSIZ - 1);
    return ::ioctl(fd, SIOCGIFINDEX, &ifr) < 0 ? -1 : ifr.ifr_ifindex;
  }
  int set_option(int fd, int level, int option, const void* value, socklen_t size) override {
    return ::setsockopt(fd, level, option, value, size);
  }
  int bind_to(int fd, int index) override {
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = index;
    return ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  }
  int wait_readable(int fd, int timeout_ms) override {
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, timeout_ms);
  }
  ssize_t receive(int fd, msghdr& message) override { return ::recvmsg(fd, &message, 0); }
  ssize_t send(int fd, const can_frame& frame) override { return ::write(fd, &frame, sizeof frame); }
  void close_fd(int fd) override { ::close(fd); }
};
}  // namespace

SocketCanSyscalls& kernel_socketcan() {
  static KernelSocketCan kernel;
  return kernel;
}

SocketCanBus::SocketCanBus(std::string interface, const core::Clock& clock, SocketCanSyscalls& system)
    : interface_(std::move(interface)), clock_(clock), sys_(system) {
  auto fail = [&](const std::string& what) {
    const std::string msg = name() + ": " + what + ": " + std::strerror(errno);
    if (fd_ >= 0) sys_.close_fd(fd_);
    fd_ = -1;
    throw std::runtime_error(msg);
  };
  if (interface_.size() >= IFNAMSIZ) {
    throw std::runtime_error(name() + ": interface name longer than " + std::to_string(IFNAMSIZ - 1) + " characters");
  }
  fd_ = sys_.open_raw();
  if (fd_ < 0) fail("socket(AF_CAN, SOCK_RAW, CAN_RAW)");
  const int index = sys_.interface_index(fd_, interface_);
  if (index < 0) fail("no such CAN interface");
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  if (sys_.set_option(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) fail("CAN_RAW_ERR_FILTER");
  const int on = 1;
  if (sys_.set_option(fd_, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) fail("SO_TIMESTAMP");
  if (sys_.bind_to(fd_, index) < 0) fail("bind");
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) sys_.close_fd(fd_);
}

CanStatus SocketCanBus::send(const CanFrame& frame) {
  if (!is_valid(frame) || frame.error) return CanStatus::kInvalid;
  if (fd_ < 0) return CanStatus::kClosed;
  if (health_.bus_off) return CanStatus::kBusOff;
  can_frame f{};
  f.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u) | (frame.remote ? CAN_RTR_FLAG : 0u);
  f.can_dlc = frame.dlc;
  std::memcpy(f.data, frame.data.data(), 8);
  const ssize_t n = sys_.send(fd_, f);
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
  const int r = sys_.wait_readable(fd_, timeout_s <= 0 ? 0 : int(std::ceil(timeout_s * 1000.0)));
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
  const ssize_t n = sys_.receive(fd_, msg);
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
  if (fd_ < 0) throw std::runtime_error(name() + ": setsockopt(CAN_RAW_FILTER): the socket is closed");
  if (sys_.set_option(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, k.data(), socklen_t(k.size() * sizeof(can_filter))) < 0) {
    // The kernel keeps the filters it had: say so, rather than let frames through (or not) unknowingly.
    throw std::runtime_error(name() + ": setsockopt(CAN_RAW_FILTER) with " + std::to_string(filters.size()) +
                             " filter" + (filters.size() == 1 ? "" : "s") + ": " + std::strerror(errno) +
                             " (the previous filters stay in force)");
  }
}

}  // namespace sleipnir::drivers
