// libFuzzer: NCT framing and the block decoders must survive any bytes; and a lie costs only
// itself: one corrupt header (02 99 66 with a length up to the largest frame) inserted into a
// stream of good frames loses at most the frame it lands inside.

#include <cmath>
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "sleipnir/drivers/navcom.hpp"

namespace {

using namespace sleipnir::drivers;

std::vector<NctFrame> frame_all(std::span<const std::uint8_t> bytes) {
  NctFramer framer;
  std::vector<NctFrame> frames;
  framer.push(bytes, frames);
  framer.flush(frames);
  return frames;
}

// The input as good frames (id, length, payload from its bytes), one bad header at a chosen offset.
void bad_header_costs_only_itself(std::span<const std::uint8_t> in) {
  if (in.size() < 6) return;
  const std::uint8_t id = in[0] == kNctStx ? 0xB1 : in[0];
  std::uint8_t lo = in[1] == kNctStx ? 0xFC : in[1], hi = std::uint8_t(in[2] & 0x07);  // length <= 2044 + ...
  if (hi == kNctStx) hi = 0x07;
  const std::size_t where = std::size_t(in[3]) << 8 | in[4];
  std::vector<std::uint8_t> stream;
  struct Span {
    std::size_t start, end;
    std::uint8_t id;
    std::vector<std::uint8_t> payload;
  };
  std::vector<Span> good;
  for (std::size_t i = 5; i + 2 <= in.size();) {
    const std::uint8_t fid = in[i];
    const std::size_t n = std::min<std::size_t>(in[i + 1] % 96, in.size() - i - 2);
    std::vector<std::uint8_t> payload(in.begin() + std::ptrdiff_t(i + 2), in.begin() + std::ptrdiff_t(i + 2 + n));
    const auto f = encode_nct_frame(fid, payload);
    good.push_back({stream.size(), stream.size() + f.size(), fid, payload});
    stream.insert(stream.end(), f.begin(), f.end());
    i += 2 + n;
  }
  if (good.empty()) return;
  const std::size_t p = where % (stream.size() + 1);
  const std::vector<std::uint8_t> bad = {kNctStx, kNctSync1, kNctSync2, id, lo, hi};
  std::vector<std::uint8_t> corrupted(stream.begin(), stream.begin() + std::ptrdiff_t(p));
  corrupted.insert(corrupted.end(), bad.begin(), bad.end());
  corrupted.insert(corrupted.end(), stream.begin() + std::ptrdiff_t(p), stream.end());

  std::map<std::uint64_t, const NctFrame*> found;
  const auto frames = frame_all(corrupted);
  for (const auto& f : frames) found[f.offset] = &f;
  // Where the original frames lie in the corrupted stream; a frame found elsewhere was made by
  // the insertion (the bad header itself checked out, or bytes around it did): no lie to test.
  std::map<std::uint64_t, const Span*> expected;
  for (const auto& g : good) expected[g.start >= p ? g.start + bad.size() : g.start] = &g;
  for (const auto& [offset, f] : found) {
    if (!expected.count(offset)) return;
  }
  for (const auto& [offset, g] : expected) {
    const bool overlapped = g->start < p && p < g->end;
    if (overlapped) continue;
    const auto it = found.find(offset);
    if (it == found.end() || it->second->id != g->id || it->second->payload != g->payload) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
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
  for (const auto& f : frame_all(all)) {
    const auto out = frame_all(encode_nct_frame(f.id, f.payload));
    if (out.size() != 1 || out[0].payload != f.payload) __builtin_trap();
  }
  bad_header_costs_only_itself(all);
  return 0;
}
