#include "slcan_serial.hpp"

#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace sleipnir::drivers {

namespace {
struct Rate {
  int bps;
  LibSerial::BaudRate code;
};
using B = LibSerial::BaudRate;
constexpr Rate kRates[] = {{9600, B::BAUD_9600},     {19200, B::BAUD_19200},   {38400, B::BAUD_38400},
                           {57600, B::BAUD_57600},   {115200, B::BAUD_115200}, {230400, B::BAUD_230400},
                           {460800, B::BAUD_460800}, {921600, B::BAUD_921600}};
}  // namespace

std::string slcan_serial_bauds_text() {
  std::string s;
  for (const auto& r : kRates) s += (s.empty() ? "" : ", ") + std::to_string(r.bps);
  return s;
}

SlcanSerialPort::SlcanSerialPort(const std::string& device, int baud) {
  const Rate* rate = nullptr;
  for (const auto& r : kRates) {
    if (r.bps == baud) rate = &r;
  }
  if (!rate) {  // a rate the line cannot run is refused, never rounded to a neighbour
    throw std::runtime_error("serial baud " + std::to_string(baud) + " is not supported; use one of " +
                             slcan_serial_bauds_text());
  }
  if (::access(device.c_str(), R_OK | W_OK) != 0) {
    throw std::runtime_error(device + ": cannot open serial port: " + std::strerror(errno));
  }
  try {
    port_.Open(device);
    port_.SetBaudRate(rate->code);
    port_.SetCharacterSize(LibSerial::CharacterSize::CHAR_SIZE_8);
    port_.SetParity(LibSerial::Parity::PARITY_NONE);
    port_.SetStopBits(LibSerial::StopBits::STOP_BITS_1);
    port_.SetFlowControl(LibSerial::FlowControl::FLOW_CONTROL_NONE);
  } catch (const std::exception& e) {
    throw std::runtime_error(device + ": cannot open serial port: " + e.what());
  }
}

SlcanSerialPort::~SlcanSerialPort() {
  try {
    if (port_.IsOpen()) port_.Close();
  } catch (const std::exception&) {
    // closing a vanished device: nothing left to do
  }
}

bool SlcanSerialPort::write(std::string_view bytes) {
  try {
    port_.Write(std::string(bytes));
    port_.DrainWriteBuffer();
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

int SlcanSerialPort::read_some(std::string& out, double timeout_s) {
  try {
    pollfd p{port_.GetFileDescriptor(), POLLIN, 0};
    const int ms = timeout_s <= 0.0 ? 0 : int(std::ceil(timeout_s * 1000.0));
    const int r = ::poll(&p, 1, ms);
    if (r < 0) return errno == EINTR ? 0 : -1;
    if (r == 0) return 0;
    if (p.revents & (POLLERR | POLLNVAL)) return -1;
    const int n = port_.GetNumberOfBytesAvailable();
    if (n <= 0) return (p.revents & POLLHUP) ? -1 : 0;
    LibSerial::DataBuffer buf;
    port_.Read(buf, std::size_t(n), 100);
    out.append(buf.begin(), buf.end());
    return int(buf.size());
  } catch (const LibSerial::ReadTimeout&) {
    return 0;
  } catch (const std::exception&) {
    return -1;
  }
}

}  // namespace sleipnir::drivers
