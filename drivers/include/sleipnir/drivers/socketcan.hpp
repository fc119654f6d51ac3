#pragma once
// SocketCAN: a raw CAN socket (PF_CAN, SOCK_RAW, CAN_RAW) bound to a named interface (can0,
// vcan0), with kernel receive filters, kernel receive timestamps (SO_TIMESTAMP), error frames
// (CAN_RAW_ERR_FILTER: every error class) and bus-off detection from those error frames.

#include <string>
#include <vector>

#include "sleipnir/drivers/can_bus.hpp"

namespace sleipnir::drivers {

/// Whether this kernel offers SocketCAN; when not, `reason` says what socket(AF_CAN) answered.
bool socketcan_available(std::string& reason);

class SocketCanBus final : public CanBus {
 public:
  /// Opens and binds a raw socket on `interface`. Throws std::runtime_error with the interface
  /// and the kernel's reason ("socketcan:can0: socket(AF_CAN): Address family not supported").
  /// Frames are stamped on `clock`: the kernel's receive time, shifted onto the clock.
  SocketCanBus(std::string interface, const core::Clock& clock);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  CanStatus send(const CanFrame& frame) override;
  CanStatus receive(CanFrame& out, double timeout_s) override;
  void set_filters(const std::vector<CanFilter>& filters) override;
  CanBusHealth health() const override { return health_; }
  std::string name() const override { return "socketcan:" + interface_; }

  /// Kernel receive time of the last frame, seconds since the Unix epoch (for candump logs).
  double last_kernel_time_s() const { return last_kernel_time_s_; }

 private:
  std::string interface_;
  const core::Clock& clock_;
  int fd_ = -1;
  CanBusHealth health_;
  double last_kernel_time_s_ = 0.0;
};

}  // namespace sleipnir::drivers
