// libFuzzer: NMEA framing and epoch assembly must survive any bytes, and what they report must be
// sane; and one bad unit (a sentence cut short: "$" and text with no line end) inserted between
// good sentences loses none of them.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sleipnir/drivers/nmea.hpp"

namespace {

using namespace sleipnir::drivers;

// A printable character that cannot start, end or checksum a sentence.
char body_char(std::uint8_t b) {
  static const std::string kChars = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789.,-+ ";
  return kChars[b % kChars.size()];
}

void cut_sentence_costs_only_itself(std::span<const std::uint8_t> in) {
  if (in.size() < 4) return;
  const std::size_t where = std::size_t(in[0]) << 8 | in[1];
  const std::size_t bad_length = in[2] % 150;  // past max_sentence_chars too
  std::vector<std::string> good;
  std::string stream;
  std::vector<std::size_t> starts;
  for (std::size_t i = 3; i + 1 < in.size();) {
    const std::size_t n = std::min<std::size_t>(in[i] % 60, in.size() - i - 1);
    std::string body = "GP" + std::string(1, char('A' + in[i + 1] % 26)) + "XY,";
    for (std::size_t k = 0; k < n; ++k) body += body_char(in[i + 1 + k]);
    const std::string s = nmea_sentence(body);
    starts.push_back(stream.size());
    stream += s;
    good.push_back(s.substr(0, s.size() - 2));  // as the framer hands it on, without CR LF
    i += 1 + n;
  }
  if (good.empty()) return;
  // Between two sentences (the only places where it overlaps none of them).
  const std::size_t k = where % (starts.size() + 1);
  const std::size_t p = k < starts.size() ? starts[k] : stream.size();
  std::string bad = "$GPGGA";
  for (std::size_t j = 0; j < bad_length; ++j) bad += body_char(in[(3 + j) % in.size()]);
  const std::string corrupted = stream.substr(0, p) + bad + stream.substr(p);
  NmeaDecoder decoder;
  decoder.record_sentences(true);
  std::vector<GpsFix> fixes;
  decoder.push(std::span(reinterpret_cast<const std::uint8_t*>(corrupted.data()), corrupted.size()), fixes);
  decoder.flush(fixes);
  if (decoder.recorded() != good) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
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
    // A negative speed or a course outside [0, 360) is dropped, never passed on.
    if (f.speed_mps && !f.speed_derived && !(*f.speed_mps >= 0.0)) __builtin_trap();
    if (f.track_deg && !(*f.track_deg >= 0.0 && *f.track_deg < 360.0)) __builtin_trap();
  }
  const auto& s = decoder.stats();
  if (s.epochs > s.sentences) __builtin_trap();
  cut_sentence_costs_only_itself(all);
  return 0;
}
