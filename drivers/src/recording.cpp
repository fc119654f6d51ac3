#include "sleipnir/drivers/recording.hpp"

#include <fmt/format.h>

namespace sleipnir::drivers {

void write_gpsd_capture_header(std::ostream& out, const std::string& name, int serial_baud) {
  out << "# Name: " << name << "\n"
      << "# Serial: " << serial_baud << " 8N1\n"
      << "# Recorded by sleipnir: the bytes as the GPS driver read them; gps_index.csv says when.\n";
}

RecordingByteStream::RecordingByteStream(ByteStream& inner, const core::Clock& clock, std::ostream& capture,
                                         std::ostream& index)
    : inner_(inner), clock_(clock), capture_(capture), index_(index) {}

StreamResult RecordingByteStream::read(std::span<std::uint8_t> out, double timeout_s) {
  const StreamResult r = inner_.read(out, timeout_s);
  if (r.bytes > 0) {
    capture_.write(reinterpret_cast<const char*>(out.data()), std::streamsize(r.bytes));
    index_ << fmt::format("{:.6f},{}\n", clock_.now_s(), r.bytes);
    recorded_ += r.bytes;
  }
  return r;
}

RecordingCanBus::RecordingCanBus(CanBus& inner, const core::Clock& clock, std::ostream& rx, std::ostream& tx,
                                 std::string interface)
    : inner_(inner), clock_(clock), rx_(rx), tx_(tx), interface_(std::move(interface)) {}

CanStatus RecordingCanBus::send(const CanFrame& frame) {
  const CanStatus s = inner_.send(frame);
  if (s == CanStatus::kOk) tx_.write(frame, interface_, clock_.now_s());
  return s;
}

CanStatus RecordingCanBus::receive(CanFrame& out, double timeout_s) {
  const CanStatus s = inner_.receive(out, timeout_s);
  if (s == CanStatus::kOk) rx_.write(out, interface_, out.timestamp_s);
  return s;
}

}  // namespace sleipnir::drivers
