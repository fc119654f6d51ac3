#pragma once
// A GPS receiver on a byte stream, as the stack uses it: it reads what has arrived, decodes it,
// stamps each fix with the time it was received on the clock it is given, and configures a
// Navcom (its data requests) as soon as it recognises one.

#include <vector>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/drivers/byte_stream.hpp"
#include "sleipnir/drivers/gps_decoder.hpp"

namespace sleipnir::drivers {

struct ReceivedFix {
  GpsFix fix;
  double received_s = 0.0;  // on the stack's clock
};

class GpsReceiver {
 public:
  /// `stream` and `clock` must outlive the receiver. Throws core::InputError for a Navcom
  /// output interval the receiver has no rate code for (check_navcom_interval).
  GpsReceiver(ByteStream& stream, const core::Clock& clock, GpsDecoderOptions options = {}, bool configure_navcom = true);

  /// Reads what the stream has (waiting at most timeout_s for the first byte) and appends the
  /// completed epochs to `out`. Returns the stream's status (kEnd when a replay is over).
  StreamStatus poll(double timeout_s, std::vector<ReceivedFix>& out);

  /// At the end of a session: emits the epoch still being assembled (NMEA).
  void flush(std::vector<ReceivedFix>& out);

  GpsProtocol protocol() const { return decoder_.protocol(); }
  GpsDecodeSummary summary() const { return decoder_.summary(); }
  bool configured() const { return configured_; }
  const GpsDecoder& decoder() const { return decoder_; }

 private:
  ByteStream& stream_;
  const core::Clock& clock_;
  GpsDecoderOptions options_;
  GpsDecoder decoder_;
  bool configure_navcom_;
  bool configured_ = false;
  std::vector<std::uint8_t> buf_;
  std::vector<GpsFix> fixes_;
};

}  // namespace sleipnir::drivers
