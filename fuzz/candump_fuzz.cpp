// Fuzzes the candump log reader: every line is a record or an InputError, and a record written
// back parses to the same frame.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "sleipnir/drivers/candump.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sleipnir::drivers;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  CandumpReader reader(in, "fuzz.log");
  while (auto r = reader.next()) {
    CandumpRecord back;
    std::string error;
    const std::string line = format_candump_line(*r);
    if (!parse_candump_line(line, back, error) || !(back.frame == r->frame)) std::abort();
  }
  return 0;
}
