// Fuzzes the slcan line splitter and parser: any byte stream splits into lines that parse or
// are refused with a reason; a parsed frame encodes back to a line that parses to it.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "sleipnir/drivers/slcan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sleipnir::drivers;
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
  return 0;
}
