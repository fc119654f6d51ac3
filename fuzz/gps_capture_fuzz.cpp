// libFuzzer: a gpsd capture file (comments around raw bytes) through protocol auto-detection.

#include <cstdint>
#include <vector>

#include "sleipnir/drivers/gps_decoder.hpp"
#include "sleipnir/drivers/gpsd_capture.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sleipnir::drivers;
  const std::vector<std::uint8_t> file(data, data + size);
  const GpsdCapture c = parse_gpsd_capture(file, "fuzz.log");
  if (c.bytes.size() + c.header_bytes > size) __builtin_trap();
  GpsDecoder decoder;
  std::vector<GpsFix> fixes;
  decoder.push(c.bytes, fixes);
  decoder.flush(fixes);
  const auto s = decoder.summary();
  if (s.bytes != c.bytes.size()) __builtin_trap();
  (void)summary_json(s);
  for (const auto& f : fixes) (void)tpv_json(f);
  return 0;
}
