#pragma once
// One classic CAN 2.0 frame as every bus, log and codec in sleipnir sees it.

#include <array>
#include <cstdint>
#include <string>

namespace sleipnir::drivers {

inline constexpr std::uint32_t kCanStandardIdMax = 0x7FF;       // 11-bit identifier
inline constexpr std::uint32_t kCanExtendedIdMax = 0x1FFFFFFF;  // 29-bit identifier

/// Error classes carried in the identifier of an error frame (the same bits as Linux's
/// <linux/can/error.h>, so SocketCAN error frames pass through unchanged).
namespace can_error {
inline constexpr std::uint32_t kTxTimeout = 0x001;
inline constexpr std::uint32_t kLostArbitration = 0x002;
inline constexpr std::uint32_t kController = 0x004;  // data[1] holds the controller state
inline constexpr std::uint32_t kProtocol = 0x008;
inline constexpr std::uint32_t kTransceiver = 0x010;
inline constexpr std::uint32_t kNoAck = 0x020;
inline constexpr std::uint32_t kBusOff = 0x040;
inline constexpr std::uint32_t kBusError = 0x080;
inline constexpr std::uint32_t kRestarted = 0x100;
}  // namespace can_error

struct CanFrame {
  std::uint32_t id = 0;          // 11 or 29 bits; for an error frame, the can_error class bits
  bool extended = false;         // 29-bit identifier
  bool remote = false;           // remote transmission request (no data)
  bool error = false;            // an error frame reported by the controller, not a bus message
  std::uint8_t dlc = 0;          // 0..8 data bytes
  std::array<std::uint8_t, 8> data{};
  double timestamp_s = 0.0;      // receive time on the bus's clock (or the log's time)

  bool operator==(const CanFrame& o) const {
    return id == o.id && extended == o.extended && remote == o.remote && error == o.error && dlc == o.dlc &&
           (remote || data == o.data);
  }
};

/// A data frame with the given payload (at most 8 bytes are taken).
CanFrame make_can_frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended = false);

/// "123#DEADBEEF" / "18FF0A50#0102" / "123#R" (candump's compact notation), for messages and logs.
std::string to_string(const CanFrame& f);

/// True when the identifier fits its format (11 or 29 bits) and dlc <= 8.
bool is_valid(const CanFrame& f);

}  // namespace sleipnir::drivers
