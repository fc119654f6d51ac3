#pragma once
// One GPS decoder for any receiver: NMEA 0183 or Navcom NCT, chosen by the caller or detected
// from the stream itself (the first verified sentence or frame decides).

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/byte_stream.hpp"
#include "sleipnir/drivers/gps_fix.hpp"
#include "sleipnir/drivers/navcom.hpp"
#include "sleipnir/drivers/nmea.hpp"

namespace sleipnir::drivers {

enum class GpsProtocol { kAuto, kNmea, kNavcom };

/// "auto", "nmea", "navcom"; throws core::InputError naming `source` for another word.
GpsProtocol parse_gps_protocol(const std::string& word, const std::string& source = "--protocol");
const char* protocol_name(GpsProtocol p);

struct GpsDecoderOptions {
  std::string protocol = "auto";
  NmeaOptions nmea;
  NavcomOptions navcom;

  static const core::ParamTable<GpsDecoderOptions>& params() {
    using O = GpsDecoderOptions;
    static const auto t = core::ParamTable<O>()
                              .add(SLEIPNIR_PARAM(protocol), "receiver protocol; auto detects it from the stream",
                                   {"auto", "nmea", "navcom"})
                              .nest(SLEIPNIR_PARAM(nmea))
                              .nest(SLEIPNIR_PARAM(navcom));
    return t;
  }
};

/// What a decode run saw, for the summary line.
struct GpsDecodeSummary {
  GpsProtocol protocol = GpsProtocol::kAuto;  // kAuto: not detected (yet)
  std::uint64_t bytes = 0;
  std::uint64_t units = 0;          // NMEA sentences or NCT frames accepted
  std::uint64_t bad_checksum = 0;
  std::uint64_t truncated = 0;
  std::uint64_t garbage_bytes = 0;
  std::uint64_t epochs = 0;
  std::vector<StreamProblem> problems;  // the first few, with stream offsets
  std::uint64_t problems_unlisted = 0;  // and how many more there were
};
/// `{"class":"SUMMARY","protocol":..,"sentences"|"frames":..,"bad_checksum":..,"truncated":..,"epochs":..}`
std::string summary_json(const GpsDecodeSummary& s);

class GpsDecoder {
 public:
  explicit GpsDecoder(GpsDecoderOptions options = {});
  /// Decodes bytes; completed epochs are appended to `fixes`. Never throws.
  void push(std::span<const std::uint8_t> bytes, std::vector<GpsFix>& fixes);
  /// End of stream.
  void flush(std::vector<GpsFix>& fixes);
  GpsProtocol protocol() const { return protocol_; }
  GpsDecodeSummary summary() const;
  NmeaDecoder& nmea() { return nmea_; }
  NavcomDecoder& navcom() { return navcom_; }

 private:
  GpsDecoderOptions options_;
  GpsProtocol protocol_;
  bool detecting_;
  std::uint64_t bytes_ = 0;
  NmeaDecoder nmea_;
  NavcomDecoder navcom_;
  std::vector<GpsFix> nmea_pending_, navcom_pending_;
};

/// Reads a stream until it ends (replay) and decodes it; `on_fix` gets each epoch as it completes.
template <class OnFix>
GpsDecodeSummary decode_stream(ByteStream& stream, GpsDecoder& decoder, OnFix&& on_fix, double timeout_s = 0.5) {
  std::vector<std::uint8_t> buf(4096);
  std::vector<GpsFix> fixes;
  while (true) {
    const StreamResult r = stream.read(buf, timeout_s);
    if (r.bytes > 0) decoder.push(std::span(buf.data(), r.bytes), fixes);
    for (auto& f : fixes) on_fix(f);
    fixes.clear();
    if (r.status == StreamStatus::kEnd || r.status == StreamStatus::kError) break;
  }
  decoder.flush(fixes);
  for (auto& f : fixes) on_fix(f);
  return decoder.summary();
}

}  // namespace sleipnir::drivers
