// libFuzzer: NCT framing and the block decoders must survive any bytes.

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "sleipnir/drivers/navcom.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sleipnir::drivers;
  const std::span<const std::uint8_t> all(data, size);
  // The block decoders on raw payloads.
  if (auto p = decode_pvt(all)) {
    const GpsFix f = pvt_to_fix(*p);
    if (!(std::abs(*f.latitude_deg) < 1.0e3) || !std::isfinite(*f.speed_mps)) __builtin_trap();
  }
  decode_channel_status(all);
  decode_identification(all);
  // The framer, fed in two reads.
  NavcomDecoder decoder;
  std::vector<GpsFix> fixes;
  const std::size_t cut = size ? data[0] % size : 0;
  decoder.push(all.subspan(0, cut), fixes);
  decoder.push(all.subspan(cut), fixes);
  decoder.flush(fixes);
  const auto& s = decoder.stats();
  if (s.epochs > s.frames) __builtin_trap();
  // Any frame found re-encodes to bytes that frame again.
  NctFramer framer;
  std::vector<NctFrame> frames;
  framer.push(all, frames);
  for (const auto& f : frames) {
    NctFramer again;
    std::vector<NctFrame> out;
    again.push(encode_nct_frame(f.id, f.payload), out);
    if (out.size() != 1 || out[0].payload != f.payload) __builtin_trap();
  }
  return 0;
}
