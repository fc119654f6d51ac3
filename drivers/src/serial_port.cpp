#include "sleipnir/drivers/serial_port.hpp"

#include <poll.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <libserial/SerialPort.h>

#include "sleipnir/core/error.hpp"

namespace sleipnir::drivers {

namespace {
std::optional<LibSerial::BaudRate> to_libserial(int baud) {
  switch (baud) {
    case 4800: return LibSerial::BaudRate::BAUD_4800;
    case 9600: return LibSerial::BaudRate::BAUD_9600;
    case 19200: return LibSerial::BaudRate::BAUD_19200;
    case 38400: return LibSerial::BaudRate::BAUD_38400;
    case 57600: return LibSerial::BaudRate::BAUD_57600;
    case 115200: return LibSerial::BaudRate::BAUD_115200;
    default: return std::nullopt;
  }
}
}  // namespace

bool is_supported_baud(int baud) { return to_libserial(baud).has_value(); }

struct SerialPortStream::Port {
  LibSerial::SerialPort port;
};

SerialPortStream::SerialPortStream(const SerialPortOptions& options) : port_(std::make_unique<Port>()), options_(options) {
  const auto baud = to_libserial(options.baud);
  if (!baud) {
    throw core::InputError(options.device, "", "baud " + std::to_string(options.baud) +
                                                   " is not supported; use 4800, 9600, 19200, 38400, 57600 or 115200");
  }
  try {
    port_->port.Open(options.device);
    port_->port.SetBaudRate(*baud);
    port_->port.SetCharacterSize(LibSerial::CharacterSize::CHAR_SIZE_8);
    port_->port.SetParity(LibSerial::Parity::PARITY_NONE);
    port_->port.SetStopBits(LibSerial::StopBits::STOP_BITS_1);
    port_->port.SetFlowControl(LibSerial::FlowControl::FLOW_CONTROL_NONE);
  } catch (const std::exception& e) {
    throw core::InputError(options.device, "", std::string("cannot open serial port: ") + e.what());
  }
}

SerialPortStream::~SerialPortStream() {
  try {
    if (port_->port.IsOpen()) port_->port.Close();
  } catch (...) {  // closing a port that vanished: nothing left to do
  }
}

StreamResult SerialPortStream::read(std::span<std::uint8_t> out, double timeout_s) {
  if (out.empty()) return {0, StreamStatus::kOk};
  try {
    // Wait for the first byte with poll() on libserial's descriptor (libserial's own timeouts
    // throw), then take what has arrived without blocking.
    pollfd p{port_->port.GetFileDescriptor(), POLLIN, 0};
    const int ms = timeout_s <= 0.0 ? 0 : static_cast<int>(std::ceil(timeout_s * 1000.0));
    const int r = ::poll(&p, 1, ms);
    // A signal (Ctrl-C: the program's own handler asks it to stop) ends the wait early; that is
    // no error of the port.
    if (r == 0 || (r < 0 && errno == EINTR)) return {0, StreamStatus::kTimeout};
    if (r < 0 || (p.revents & (POLLERR | POLLNVAL))) {
      last_error_ = "poll failed on " + options_.device + (r < 0 ? std::string(": ") + std::strerror(errno) : "");
      return {0, StreamStatus::kError};
    }
    if ((p.revents & POLLHUP) && !(p.revents & POLLIN)) return {0, StreamStatus::kEnd};
    const int available = port_->port.GetNumberOfBytesAvailable();
    if (available <= 0) return {0, StreamStatus::kTimeout};
    const std::size_t n = std::min(out.size(), static_cast<std::size_t>(available));
    LibSerial::DataBuffer buffer;
    port_->port.Read(buffer, n, 0);
    std::copy(buffer.begin(), buffer.end(), out.begin());
    return {buffer.size(), StreamStatus::kOk};
  } catch (const std::exception& e) {
    last_error_ = e.what();
    return {0, StreamStatus::kError};
  }
}

StreamResult SerialPortStream::write(std::span<const std::uint8_t> bytes) {
  try {
    port_->port.Write(LibSerial::DataBuffer(bytes.begin(), bytes.end()));
    port_->port.DrainWriteBuffer();
    return {bytes.size(), StreamStatus::kOk};
  } catch (const std::exception& e) {
    last_error_ = e.what();
    return {0, StreamStatus::kError};
  }
}

}  // namespace sleipnir::drivers
