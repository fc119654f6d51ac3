#pragma once
// A pseudo-terminal pair (openpty): the device side writes into the master, and the driver opens
// the slave path like a serial port. Used by the pty tests and the simulator's real-time mode.

#include <string>

#include "sleipnir/drivers/byte_stream.hpp"

namespace sleipnir::drivers {

/// The master side of a raw-mode pty, as a byte stream; slave_path() is what a serial driver opens.
class PseudoTerminal final : public ByteStream {
 public:
  /// Throws std::runtime_error when the system has no pty to give.
  PseudoTerminal();
  ~PseudoTerminal() override;
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;

  const std::string& slave_path() const { return slave_path_; }
  /// Writes what the slave's input has room for now and never waits (write() waits for a reader):
  /// for a device whose host may not be reading, which drops the rest as a UART would.
  StreamResult try_write(std::span<const std::uint8_t> bytes);

  StreamResult read(std::span<std::uint8_t> out, double timeout_s) override;
  StreamResult write(std::span<const std::uint8_t> bytes) override;
  std::string name() const override { return "pty " + slave_path_; }
  std::string last_error() const override { return last_error_; }

 private:
  int master_fd_ = -1;
  int slave_fd_ = -1;  // held open so the master never sees a hang-up between readers
  std::string slave_path_;
  std::string last_error_;
};

}  // namespace sleipnir::drivers
