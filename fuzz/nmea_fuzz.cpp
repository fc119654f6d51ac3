// libFuzzer: NMEA framing and epoch assembly must survive any bytes, and what they report must be sane.

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "sleipnir/drivers/nmea.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  using namespace sleipnir::drivers;
  NmeaOptions options;
  options.accept_missing_checksum = data[0] & 1;
  NmeaDecoder decoder(options);
  std::vector<GpsFix> fixes;
  // Split the input at a point the fuzzer chooses: framing must not depend on read boundaries.
  const std::span<const std::uint8_t> all(data + 1, size - 1);
  const std::size_t cut = all.empty() ? 0 : data[0] % all.size();
  decoder.push(all.subspan(0, cut), fixes);
  decoder.push(all.subspan(cut), fixes);
  decoder.flush(fixes);
  for (const auto& f : fixes) {
    if (f.latitude_deg && !(std::abs(*f.latitude_deg) <= 90.0)) __builtin_trap();
    if (f.longitude_deg && !(std::abs(*f.longitude_deg) <= 180.0)) __builtin_trap();
    if (f.has_position() && !(f.latitude_deg && f.longitude_deg)) __builtin_trap();
  }
  const auto& s = decoder.stats();
  if (s.epochs > s.sentences) __builtin_trap();
  return 0;
}
