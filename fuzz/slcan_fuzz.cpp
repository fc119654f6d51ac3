// Fuzzes the slcan line splitter and parser: any byte stream splits into lines that parse or
// are refused with a reason; a parsed frame encodes back to a line that parses to it; and a
// broken line (its carriage return lost) inserted between good frames loses none of them.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "sleipnir/drivers/slcan.hpp"

namespace {

using namespace sleipnir::drivers;

std::vector<CanFrame> frames_of(const std::string& bytes) {
  SlcanLineSplitter splitter;
  std::vector<std::string> lines;
  splitter.feed(bytes, lines);
  std::vector<CanFrame> out;
  for (const auto& line : lines) {
    SlcanLine parsed;
    std::string error;
    if (parse_slcan_line(line, parsed, error) && parsed.kind == SlcanLine::Kind::kFrame) out.push_back(parsed.frame);
  }
  return out;
}

void broken_line_costs_only_itself(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return;
  std::vector<CanFrame> good;
  std::string stream;
  std::vector<std::size_t> starts;
  for (std::size_t i = 3; i + 4 <= size; i += 4) {
    CanFrame f;
    f.extended = data[i] & 1;
    f.remote = data[i] & 2;
    f.id = f.extended ? (std::uint32_t(data[i + 1]) << 16 | data[i + 2]) : (std::uint32_t(data[i + 1] & 7) << 8 | data[i + 2]);
    f.dlc = std::uint8_t(data[i + 3] % 9);
    for (int k = 0; k < f.dlc && !f.remote; ++k) f.data[std::size_t(k)] = std::uint8_t(data[(i + 4 + std::size_t(k)) % size]);
    good.push_back(f);
    starts.push_back(stream.size());
    stream += encode_slcan_frame(f);
  }
  if (good.empty()) return;
  const std::size_t k = data[0] % (starts.size() + 1);
  const std::size_t p = k < starts.size() ? starts[k] : stream.size();
  std::string bad;
  for (std::size_t j = 0; j < std::size_t(data[1] % 48); ++j) {
    const char c = char(data[(2 + j) % size]);
    if (c != '\r' && c != '\n' && c != '\a') bad += c;
  }
  if (!bad.empty() && (bad[0] == 'N' || bad[0] == 'V')) bad[0] = 'x';
  const auto out = frames_of(stream.substr(0, p) + bad + stream.substr(p));
  // Every good frame comes out, in order (the broken line may parse as a frame of its own).
  std::size_t next = 0;
  for (const auto& f : out)
    if (next < good.size() && f == good[next]) ++next;
  if (next != good.size()) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  SlcanLineSplitter splitter;
  std::vector<std::string> lines;
  splitter.feed(std::string_view(reinterpret_cast<const char*>(data), size), lines);
  for (const auto& line : lines) {
    SlcanLine parsed;
    std::string error;
    if (!parse_slcan_line(line, parsed, error)) {
      if (error.empty()) std::abort();
      continue;
    }
    if (parsed.kind != SlcanLine::Kind::kFrame) continue;
    std::string encoded = encode_slcan_frame(parsed.frame);
    encoded.pop_back();  // the CR
    SlcanLine again;
    if (!parse_slcan_line(encoded, again, error) || !(again.frame == parsed.frame)) std::abort();
  }
  broken_line_costs_only_itself(data, size);
  return 0;
}
