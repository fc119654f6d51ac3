// Fuzzes the candump log reader: every line is a record or an InputError, and a record written
// back parses to the same frame; and a broken record (its newline lost) before a good line loses
// none of the good ones.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "sleipnir/drivers/candump.hpp"

namespace {

using namespace sleipnir::drivers;

void broken_line_costs_only_itself(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return;
  std::vector<CandumpRecord> good;
  std::vector<std::string> lines;
  for (std::size_t i = 3; i + 4 <= size; i += 4) {
    CandumpRecord r;
    r.time_s = double(data[i]) + double(data[i + 1]) / 256.0;
    r.interface = "can0";
    r.frame.extended = data[i + 2] & 1;
    r.frame.id = r.frame.extended ? std::uint32_t(data[i + 3]) << 12 : std::uint32_t(data[i + 3]) << 3;
    r.frame.dlc = std::uint8_t(data[i + 2] % 9);
    r.frame.timestamp_s = r.time_s;
    lines.push_back(format_candump_line(r));
    CandumpRecord back;
    std::string error;
    parse_candump_line(lines.back(), back, error);  // as it reads back (microseconds)
    good.push_back(back);
  }
  if (good.empty()) return;
  std::string bad;
  for (std::size_t j = 0; j < std::size_t(data[1] % 64); ++j) {
    const char c = char(data[(2 + j) % size]);
    if (c != '\n' && c != '\r') bad += c;
  }
  const std::size_t k = data[0] % lines.size();
  // A comment line is not a broken record: a '#' first, or on the first line after a UTF-8
  // byte-order mark (which the reader drops there), would make the glued record a comment.
  const std::size_t first = k == 0 && bad.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  if (bad.size() > first && bad[first] == '#') bad[first] = '(';
  std::string text;
  for (std::size_t i = 0; i < lines.size(); ++i) text += (i == k ? bad : std::string()) + lines[i] + "\n";
  std::istringstream in(text);
  CandumpReader reader(in, "fuzz.log");
  std::size_t next = 0;
  while (auto r = reader.next())
    if (next < good.size() && r->frame == good[next].frame && r->time_s == good[next].time_s) ++next;
  if (next != good.size()) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  CandumpReader reader(in, "fuzz.log");
  while (auto r = reader.next()) {
    CandumpRecord back;
    std::string error;
    const std::string line = format_candump_line(*r);
    if (!parse_candump_line(line, back, error) || !(back.frame == r->frame)) std::abort();
  }
  broken_line_costs_only_itself(data, size);
  return 0;
}
