#include "sleipnir/drivers/gps_decoder.hpp"

#include <nlohmann/json.hpp>

#include "sleipnir/core/error.hpp"

namespace sleipnir::drivers {

GpsProtocol parse_gps_protocol(const std::string& word, const std::string& source) {
  if (word == "auto") return GpsProtocol::kAuto;
  if (word == "nmea") return GpsProtocol::kNmea;
  if (word == "navcom" || word == "nct") return GpsProtocol::kNavcom;
  throw core::InputError(source, "", "protocol '" + word + "' is not one of: auto, nmea, navcom");
}

const char* protocol_name(GpsProtocol p) {
  switch (p) {
    case GpsProtocol::kNmea: return "nmea";
    case GpsProtocol::kNavcom: return "navcom";
    default: return "unknown";
  }
}

GpsDecoder::GpsDecoder(GpsDecoderOptions options)
    : options_(options),
      protocol_(parse_gps_protocol(options.protocol, "gps.protocol")),
      detecting_(protocol_ == GpsProtocol::kAuto),
      nmea_(options.nmea),
      navcom_(options.navcom) {}

void GpsDecoder::push(std::span<const std::uint8_t> bytes, std::vector<GpsFix>& fixes) {
  bytes_ += bytes.size();
  if (!detecting_) {
    if (protocol_ == GpsProtocol::kNmea) nmea_.push(bytes, fixes);
    if (protocol_ == GpsProtocol::kNavcom) navcom_.push(bytes, fixes);
    return;
  }
  // Both decoders read the stream until one of them verifies a sentence or a frame; that one
  // keeps what it decoded so far, and the other is dropped.
  nmea_.push(bytes, nmea_pending_);
  navcom_.push(bytes, navcom_pending_);
  const bool nmea_seen = nmea_.stats().sentences > 0, navcom_seen = navcom_.stats().frames > 0;
  if (!nmea_seen && !navcom_seen) return;
  detecting_ = false;
  // A stream whose first verified unit is a frame is NCT, even if a stray "$...*hh" appeared.
  protocol_ = navcom_seen ? GpsProtocol::kNavcom : GpsProtocol::kNmea;
  auto& keep = protocol_ == GpsProtocol::kNmea ? nmea_pending_ : navcom_pending_;
  fixes.insert(fixes.end(), keep.begin(), keep.end());
  nmea_pending_.clear();
  navcom_pending_.clear();
}

void GpsDecoder::flush(std::vector<GpsFix>& fixes) {
  if (detecting_) {  // nothing verified: finish both and report whichever found anything
    nmea_.flush(nmea_pending_);
    navcom_.flush(navcom_pending_);
    return;
  }
  if (protocol_ == GpsProtocol::kNmea) nmea_.flush(fixes);
  if (protocol_ == GpsProtocol::kNavcom) navcom_.flush(fixes);
}

GpsDecodeSummary GpsDecoder::summary() const {
  GpsDecodeSummary s;
  s.protocol = detecting_ ? GpsProtocol::kAuto : protocol_;
  s.bytes = bytes_;
  if (s.protocol == GpsProtocol::kNavcom) {
    const NctStats& n = navcom_.stats();
    s.units = n.frames;
    s.bad_checksum = n.bad_checksum;
    s.truncated = n.truncated;
    s.garbage_bytes = n.garbage_bytes;
    s.epochs = n.epochs;
    s.problems = navcom_.problems();
    s.problems_unlisted = navcom_.problems_unlisted();
  } else {
    const NmeaStats& n = nmea_.stats();
    s.units = n.sentences;
    s.bad_checksum = n.bad_checksum;
    s.truncated = n.truncated;
    s.garbage_bytes = n.garbage_bytes;
    s.epochs = n.epochs;
    s.problems = nmea_.problems();
    s.problems_unlisted = nmea_.problems_unlisted();
  }
  return s;
}

std::string summary_json(const GpsDecodeSummary& s) {
  nlohmann::ordered_json j;
  j["class"] = "SUMMARY";
  j["protocol"] = protocol_name(s.protocol);
  j["bytes"] = s.bytes;
  j[s.protocol == GpsProtocol::kNavcom ? "frames" : "sentences"] = s.units;
  j["bad_checksum"] = s.bad_checksum;
  j["truncated"] = s.truncated;
  j["garbage_bytes"] = s.garbage_bytes;
  j["epochs"] = s.epochs;
  return j.dump();
}

}  // namespace sleipnir::drivers
