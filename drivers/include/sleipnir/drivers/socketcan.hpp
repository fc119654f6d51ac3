#pragma once
// SocketCAN: a raw CAN socket (PF_CAN, SOCK_RAW, CAN_RAW) bound to a named interface (can0,
// vcan0), with kernel receive filters, kernel receive timestamps (SO_TIMESTAMP), error frames
// (CAN_RAW_ERR_FILTER: every error class) and bus-off detection from those error frames.

#include <sys/socket.h>
#include <sys/types.h>

#include <string>
#include <vector>

#include "sleipnir/drivers/can_bus.hpp"

struct can_frame;
struct msghdr;

namespace sleipnir::drivers {

/// Whether this kernel offers SocketCAN; when not, `reason` says what socket(AF_CAN) answered.
bool socketcan_available(std::string& reason);

/// The system calls SocketCanBus makes, one for one, with their return values and errno: the
/// kernel's by default (kernel_socketcan()), or a stand-in where the kernel has no CAN, so that
/// a test runs the bus's own code from the socket's frames up (tests/support/fake_can_socket.hpp).
class SocketCanSyscalls {
 public:
  virtual ~SocketCanSyscalls() = default;
  virtual int open_raw() = 0;                                             // socket(PF_CAN, SOCK_RAW, CAN_RAW)
  virtual int interface_index(int fd, const std::string& name) = 0;       // ioctl(SIOCGIFINDEX): the index
  virtual int set_option(int fd, int level, int name, const void* value, socklen_t size) = 0;  // setsockopt
  virtual int bind_to(int fd, int interface_index) = 0;                   // bind(sockaddr_can)
  virtual int wait_readable(int fd, int timeout_ms) = 0;                  // poll(POLLIN): > 0 readable
  virtual ssize_t receive(int fd, msghdr& message) = 0;                   // recvmsg
  virtual ssize_t send(int fd, const can_frame& frame) = 0;               // write
  virtual void close_fd(int fd) = 0;
};
/// The kernel's SocketCAN.
SocketCanSyscalls& kernel_socketcan();

class SocketCanBus final : public CanBus {
 public:
  /// Opens and binds a raw socket on `interface`. Throws std::runtime_error with the interface
  /// and the kernel's reason ("socketcan:can0: socket(AF_CAN): Address family not supported").
  /// Frames are stamped on `clock`: the kernel's receive time, shifted onto the clock.
  SocketCanBus(std::string interface, const core::Clock& clock, SocketCanSyscalls& system = kernel_socketcan());
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  CanStatus send(const CanFrame& frame) override;
  /// Error frames come out too; CAN_ERR_BUSOFF sets health().bus_off, CAN_ERR_RESTARTED clears it.
  CanStatus receive(CanFrame& out, double timeout_s) override;
  /// Kernel filters (CAN_RAW_FILTER). Throws std::runtime_error with the bus, the filter count
  /// and the kernel's reason when setsockopt refuses them (more than CAN_RAW_FILTER_MAX, no memory).
  void set_filters(const std::vector<CanFilter>& filters) override;
  CanBusHealth health() const override { return health_; }
  std::string name() const override { return "socketcan:" + interface_; }

  /// Kernel receive time of the last frame, seconds since the Unix epoch (for candump logs).
  double last_kernel_time_s() const { return last_kernel_time_s_; }

 private:
  std::string interface_;
  const core::Clock& clock_;
  SocketCanSyscalls& sys_;
  int fd_ = -1;
  CanBusHealth health_;
  double last_kernel_time_s_ = 0.0;
};

}  // namespace sleipnir::drivers
