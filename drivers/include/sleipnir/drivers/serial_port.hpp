#pragma once
// A serial port through libserial: 8 data bits, no parity, 1 stop bit, raw mode, 4800 to 115200 baud.

#include <memory>
#include <string>

#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/byte_stream.hpp"

namespace sleipnir::drivers {

struct SerialPortOptions {
  std::string device = "/dev/ttyUSB0";
  int baud = 57600;

  static const core::ParamTable<SerialPortOptions>& params() {
    using O = SerialPortOptions;
    static const auto t = core::ParamTable<O>()
                              .add(SLEIPNIR_PARAM(device), "serial device path")
                              .add(SLEIPNIR_PARAM(baud), "bit/s", 4800, 115200,
                                   "line speed, 8N1: 4800, 9600, 19200, 38400, 57600 or 115200");
    return t;
  }
};

/// True for the baud rates the driver supports.
bool is_supported_baud(int baud);

class SerialPortStream final : public ByteStream {
 public:
  /// Opens and configures the port; throws core::InputError naming the device for an
  /// unsupported baud rate or a port that cannot be opened.
  explicit SerialPortStream(const SerialPortOptions& options);
  ~SerialPortStream() override;

  StreamResult read(std::span<std::uint8_t> out, double timeout_s) override;
  StreamResult write(std::span<const std::uint8_t> bytes) override;
  std::string name() const override { return options_.device; }
  std::string last_error() const override { return last_error_; }

 private:
  struct Port;
  std::unique_ptr<Port> port_;
  SerialPortOptions options_;
  std::string last_error_;
};

}  // namespace sleipnir::drivers
