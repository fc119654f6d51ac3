#pragma once
// slcan: the serial-line CAN protocol (Lawicel CAN232/CANUSB ASCII) that USB-CAN adapters speak.
// Frames are ASCII lines ended by CR: "t" 3 hex id, 1 digit dlc, 2 hex per byte (standard),
// "T" with 8 hex id (extended), "r"/"R" for remote frames; an optional 4-hex-digit millisecond
// timestamp may follow (adapters with timestamps on). The adapter acknowledges a command with
// CR, refuses it with BEL (0x07), acknowledges a transmit with "z"/"Z" and reports its status
// flags as "Fxx". The host selects the bitrate with "S0".."S8" and opens the channel with "O".

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sleipnir/drivers/can_bus.hpp"

namespace sleipnir::drivers {

/// The "Sn" command for a bitrate in bit/s, or nullopt when slcan has none for it.
std::optional<std::string> slcan_bitrate_command(int bitrate_bps);
/// "10000, 20000, ..." for messages.
std::string slcan_bitrates_text();

/// Status flag bits of the adapter's "Fxx" answer (Lawicel).
namespace slcan_status {
inline constexpr std::uint8_t kRxFifoFull = 0x01;
inline constexpr std::uint8_t kTxFifoFull = 0x02;
inline constexpr std::uint8_t kErrorWarning = 0x04;
inline constexpr std::uint8_t kDataOverrun = 0x08;
inline constexpr std::uint8_t kErrorPassive = 0x20;
inline constexpr std::uint8_t kArbitrationLost = 0x40;
inline constexpr std::uint8_t kBusError = 0x80;
}  // namespace slcan_status

/// The frame as an slcan line, CR included ("t1234DEADBEEF\r").
std::string encode_slcan_frame(const CanFrame& f);

/// One line received from an slcan peer.
struct SlcanLine {
  enum class Kind {
    kFrame,     // a CAN frame ("t", "T", "r", "R")
    kAck,       // CR alone: the last command was accepted
    kNack,      // BEL: the last command was refused
    kTxAck,    // "z" / "Z": a transmitted frame left the adapter
    kStatus,    // "Fxx": status flags
    kCommand,   // a host command ("O", "C", "S6", ...), seen when the peer is another host
    kOther,     // version, serial number and other answers
  };
  Kind kind = Kind::kOther;
  CanFrame frame;                 // for Kind::kFrame
  std::uint8_t status_flags = 0;  // for Kind::kStatus
  std::string text;               // the line without its terminator
};

/// Parses one line (without its CR; a lone BEL is passed as "\a"). Returns false and sets
/// `error` (what was expected, at which character) when the line is malformed.
bool parse_slcan_line(std::string_view line, SlcanLine& out, std::string& error);

/// Splits a byte stream into lines: CR ends a line; BEL is a line by itself.
class SlcanLineSplitter {
 public:
  /// Adds bytes; complete lines are appended to `lines`. A line longer than any slcan line
  /// is discarded (counted in overlong()). A frame letter (t, T, r, R) after the first character
  /// of a line (but a serial number's or version's, N or V) starts a new line: a broken line
  /// whose carriage return was lost does not take the next frame with it.
  void feed(std::string_view bytes, std::vector<std::string>& lines);
  std::uint64_t overlong() const { return overlong_; }

 private:
  std::string partial_;
  std::uint64_t overlong_ = 0;
  bool discarding_ = false;
};

struct SlcanOptions {
  std::string device;             // serial device, e.g. /dev/ttyACM0
  int bitrate_bps = 500000;       // CAN bitrate; one of slcan_bitrates_text()
  int serial_baud = 115200;       // the serial line's own rate (ignored by USB CDC adapters)
  double ack_timeout_s = 0.5;     // how long open() waits for the adapter to answer a command
  bool listen_only = false;       // "L" instead of "O": receive without acknowledging frames
  double status_period_s = 0.0;   // ask the adapter for its status flags ("F") this often, on the bus's clock; 0: never
};

class SlcanSerialPort;

/// An slcan adapter on a serial port (through libserial). Opening selects the bitrate and opens
/// the channel, waiting for the adapter's acknowledgement of each command. With a status period,
/// receive() asks for the adapter's status flags ("F") that often; flags other than zero (bus
/// error, error passive, overruns) come out of receive() as an error frame, as SocketCAN reports
/// its controller's problems, so an adapter's bus errors reach the stack.
class SlcanBus final : public CanBus {
 public:
  /// Throws std::runtime_error naming the bus when the serial baud is not one the line can run
  /// at, the port cannot be opened or the adapter refuses or does not answer a command.
  SlcanBus(SlcanOptions options, const core::Clock& clock);
  ~SlcanBus() override;

  CanStatus send(const CanFrame& frame) override;
  CanStatus receive(CanFrame& out, double timeout_s) override;
  void set_filters(const std::vector<CanFilter>& filters) override { filters_ = filters; }
  CanBusHealth health() const override;
  std::string name() const override;

  /// Lines the adapter refused (BEL) after open, and host commands seen from the peer.
  std::uint64_t refused() const { return refused_; }
  std::uint64_t peer_commands() const { return peer_commands_; }
  /// Status requests ("F") sent.
  std::uint64_t status_requests() const { return status_requests_; }

 private:
  void command(const std::string& cmd, bool must_ack);
  CanStatus read_lines(double timeout_s);
  bool handle_line(const std::string& line, CanFrame& out);

  SlcanOptions options_;
  const core::Clock& clock_;
  std::unique_ptr<SlcanSerialPort> port_;
  SlcanLineSplitter splitter_;
  std::vector<std::string> lines_;
  std::size_t next_line_ = 0;
  std::vector<CanFilter> filters_;
  CanBusHealth health_;
  std::uint64_t refused_ = 0;
  std::uint64_t peer_commands_ = 0;
  std::uint64_t status_requests_ = 0;
  double next_status_s_ = 0.0;
};

}  // namespace sleipnir::drivers
