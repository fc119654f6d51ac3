#pragma once
// One CAN bus interface with three transports: SocketCAN (socketcan.hpp), slcan over a serial
// line (slcan.hpp) and an in-memory bus for lock-step simulation (memory_can_bus.hpp).
// send() and receive() are the hot path: they return a status, never throw or print.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/drivers/can_frame.hpp"

namespace sleipnir::drivers {

enum class CanStatus {
  kOk,
  kTimeout,   // nothing arrived (receive) or the transmit queue stayed full (send) within the kTimeout
  kBusOff,   // the controller left the bus after too many errors; nothing is sent
  kInvalid,   // the frame itself is malformed (id too large, dlc > 8)
  kIoError,  // the transport failed (serial line gone, socket error)
  kClosed,
};

const char* to_string(CanStatus s);

/// Accepts a frame when (frame.id & mask) == (id & mask) and the id format matches.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;  // 0 accepts every id
  bool extended = false;
  bool matches(const CanFrame& f) const { return f.extended == extended && (f.id & mask) == (id & mask); }
};

/// What the bus has seen of its own health since it was opened.
struct CanBusHealth {
  bool bus_off = false;
  std::uint64_t error_frames = 0;   // error frames received (also delivered to receive())
  std::uint64_t rx_dropped = 0;     // frames lost to a full queue or an unparsable line
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  /// Queues one frame for transmission.
  virtual CanStatus send(const CanFrame& frame) = 0;
  /// Waits up to timeout_s for one frame that passes the filters; error frames always pass.
  virtual CanStatus receive(CanFrame& out, double timeout_s) = 0;
  /// Replaces the receive filters; an empty list accepts every frame. Throws std::runtime_error
  /// naming the bus when the transport refuses them (SocketCAN: the kernel's reason).
  virtual void set_filters(const std::vector<CanFilter>& filters) = 0;
  virtual CanBusHealth health() const = 0;
  /// The bus string it was opened with ("slcan:/dev/ttyACM0@500000").
  virtual std::string name() const = 0;
};

/// True when `filters` is empty or one of them matches (error frames always pass).
bool passes_filters(const std::vector<CanFilter>& filters, const CanFrame& f);

/// Opens a bus from its string: "socketcan:IFACE" or "slcan:DEVICE@BITRATE".
/// Receive timestamps come from `clock`; an slcan adapter is asked for its status every
/// `slcan_status_period_s` (0: never). Throws core::InputError naming the bus string when it
/// is malformed and std::runtime_error with the system's reason when the transport cannot open.
std::unique_ptr<CanBus> open_can_bus(const std::string& spec, const core::Clock& clock, double slcan_status_period_s = 0.0);

}  // namespace sleipnir::drivers
