#pragma once
// The serial port under an slcan adapter: libserial's SerialPort, with a poll()-based read that
// returns what arrived within a timeout. Private to the slcan transport (the GPS driver has its
// own byte streams; the two are to be unified).

#include <cstddef>
#include <string>
#include <string_view>

#include <libserial/SerialPort.h>

namespace sleipnir::drivers {

/// "9600, 19200, ..., 921600": the serial rates an slcan line may run at.
std::string slcan_serial_bauds_text();

class SlcanSerialPort {
 public:
  /// Opens `device` raw 8N1 at `baud`, one of slcan_serial_bauds_text(). Throws
  /// std::runtime_error for another rate, or with the device and the system's reason.
  SlcanSerialPort(const std::string& device, int baud);
  ~SlcanSerialPort();
  /// Writes every byte; false on an I/O error.
  bool write(std::string_view bytes);
  /// Appends the bytes that arrive within timeout_s (at least one unless it times out) to `out`.
  /// Returns -1 on an I/O error, else the number of bytes appended.
  int read_some(std::string& out, double timeout_s);

 private:
  LibSerial::SerialPort port_;
};

}  // namespace sleipnir::drivers
