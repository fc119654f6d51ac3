#pragma once
// Recording taps on the stack's two device links, for logs a bench can replay: a ByteStream that
// copies every byte the GPS driver reads into a gpsd-style capture (with a side index of when each
// read returned them), and a CanBus that copies every frame received and sent into candump logs.
// They wrap the real link (serial port, SocketCAN, or the simulator's memory links) and change
// nothing the stack sees.
//
//   drivers::RecordingByteStream gps(serial, clock, capture_file, index_file);
//   drivers::RecordingCanBus can(socketcan, clock, rx_log, tx_log, "can0");

#include <ostream>
#include <string>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/drivers/byte_stream.hpp"
#include "sleipnir/drivers/can_bus.hpp"
#include "sleipnir/drivers/candump.hpp"

namespace sleipnir::drivers {

/// Writes the leading comment block of a gpsd regression capture ("# ..." lines).
void write_gpsd_capture_header(std::ostream& out, const std::string& name, int serial_baud);

class RecordingByteStream final : public ByteStream {
 public:
  /// `capture` receives the bytes read (after any header the caller wrote); `index` one CSV line
  /// "t_s,bytes" per read that returned data (t_s with microsecond resolution, the clock's time at
  /// the read; the caller writes any header line). Each read is one whole record on each stream.
  RecordingByteStream(ByteStream& inner, const core::Clock& clock, std::ostream& capture, std::ostream& index);

  StreamResult read(std::span<std::uint8_t> out, double timeout_s) override;
  StreamResult write(std::span<const std::uint8_t> bytes) override { return inner_.write(bytes); }
  std::string name() const override { return inner_.name(); }
  std::string last_error() const override { return inner_.last_error(); }
  std::uint64_t bytes_recorded() const { return recorded_; }

 private:
  ByteStream& inner_;
  const core::Clock& clock_;
  std::ostream& capture_;
  std::ostream& index_;
  std::uint64_t recorded_ = 0;
};

class RecordingCanBus final : public CanBus {
 public:
  /// Frames received go to `rx` with their receive timestamps, frames sent (successfully) to `tx`
  /// with the clock's time; both as candump -l lines on `interface`.
  RecordingCanBus(CanBus& inner, const core::Clock& clock, std::ostream& rx, std::ostream& tx,
                  std::string interface = "can0");

  CanStatus send(const CanFrame& frame) override;
  CanStatus receive(CanFrame& out, double timeout_s) override;
  void set_filters(const std::vector<CanFilter>& filters) override { inner_.set_filters(filters); }
  CanBusHealth health() const override { return inner_.health(); }
  std::string name() const override { return inner_.name(); }

 private:
  CanBus& inner_;
  const core::Clock& clock_;
  CandumpWriter rx_, tx_;
  std::string interface_;
};

}  // namespace sleipnir::drivers
