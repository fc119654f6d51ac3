#include "sleipnir/drivers/candump.hpp"

#include <cmath>
#include <cstdio>

namespace sleipnir::drivers {

namespace {
constexpr std::uint32_t kErrFlag = 0x20000000;  // CAN_ERR_FLAG in a candump id

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

std::string at(std::size_t pos, const std::string& what) { return "character " + std::to_string(pos + 1) + ": " + what; }
}  // namespace

bool parse_candump_line(std::string_view line, CandumpRecord& out, std::string& error) {
  out = CandumpRecord{};
  std::size_t p = 0;
  if (line.empty() || line[0] != '(') {
    error = at(0, "expected '(' and a time in seconds");
    return false;
  }
  ++p;
  // (seconds.microseconds) as decimal digits: read exactly, not through a float parser.
  std::uint64_t sec = 0, frac = 0;
  std::size_t sec_digits = 0, frac_digits = 0;
  while (p < line.size() && line[p] >= '0' && line[p] <= '9' && sec_digits < 12) {
    sec = sec * 10 + std::uint64_t(line[p++] - '0');
    ++sec_digits;
  }
  if (sec_digits == 0 || p >= line.size() || line[p] != '.') {
    error = at(p, "expected a time 'SECONDS.MICROSECONDS'");
    return false;
  }
  ++p;
  while (p < line.size() && line[p] >= '0' && line[p] <= '9' && frac_digits < 9) {
    frac = frac * 10 + std::uint64_t(line[p++] - '0');
    ++frac_digits;
  }
  if (frac_digits == 0 || p >= line.size() || line[p] != ')') {
    error = at(p, "expected the time's fraction and ')'");
    return false;
  }
  ++p;
  out.time_s = double(sec) + double(frac) / std::pow(10.0, double(frac_digits));
  if (p >= line.size() || line[p] != ' ') {
    error = at(p, "expected a space and the interface name");
    return false;
  }
  while (p < line.size() && line[p] == ' ') ++p;
  const std::size_t if_start = p;
  while (p < line.size() && line[p] != ' ') ++p;
  out.interface = std::string(line.substr(if_start, p - if_start));
  if (out.interface.empty() || out.interface.size() > 15) {
    error = at(if_start, "expected an interface name of 1..15 characters");
    return false;
  }
  while (p < line.size() && line[p] == ' ') ++p;
  const std::size_t id_start = p;
  std::uint32_t id = 0;
  while (p < line.size() && hex_digit(line[p]) >= 0 && p - id_start < 8) id = id * 16 + std::uint32_t(hex_digit(line[p++]));
  const std::size_t id_digits = p - id_start;
  if ((id_digits != 3 && id_digits != 8) || p >= line.size() || line[p] != '#') {
    error = at(id_start, "expected a 3-digit (11-bit) or 8-digit (29-bit) hex id and '#'");
    return false;
  }
  ++p;
  CanFrame& f = out.frame;
  if (p < line.size() && line[p] == '#') {
    error = at(p, "CAN FD frames ('##') are not supported on this classic CAN bus");
    return false;
  }
  if (id_digits == 8 && (id & kErrFlag)) {
    if (id & ~(kErrFlag | kCanExtendedIdMax)) {
      error = at(id_start, "error frame id has bits beyond CAN_ERR_FLAG and the 29-bit class mask");
      return false;
    }
    if (p < line.size() && (line[p] == 'R' || line[p] == 'r')) {
      error = at(p, "an error frame carries data, not a remote request");
      return false;
    }
    f.error = true;
    f.id = id & kCanExtendedIdMax;
  } else if (id_digits == 8) {
    if (id > kCanExtendedIdMax) {
      error = at(id_start, "identifier does not fit 29 bits");
      return false;
    }
    f.extended = true;
    f.id = id;
  } else {
    if (id > kCanStandardIdMax) {
      error = at(id_start, "identifier " + std::string(line.substr(id_start, 3)) + " does not fit 11 bits");
      return false;
    }
    f.id = id;
  }
  if (p < line.size() && (line[p] == 'R' || line[p] == 'r')) {
    f.remote = true;
    ++p;
    if (p < line.size() && line[p] >= '0' && line[p] <= '8') f.dlc = std::uint8_t(line[p++] - '0');
  } else {
    while (p < line.size() && line[p] != ' ') {
      if (line[p] == '.') {  // candump -l never writes them, but its notation allows byte separators
        ++p;
        continue;
      }
      const int hi = hex_digit(line[p]);
      const int lo = p + 1 < line.size() ? hex_digit(line[p + 1]) : -1;
      if (hi < 0 || lo < 0) {
        error = at(p, "expected data as pairs of hex digits");
        return false;
      }
      if (f.dlc == 8) {
        error = at(p, "more than 8 data bytes");
        return false;
      }
      f.data[f.dlc++] = std::uint8_t(hi * 16 + lo);
      p += 2;
    }
  }
  // An optional direction flag (" R" / " T", candump -x) may follow; anything else is an error.
  while (p < line.size() && line[p] == ' ') ++p;
  if (p < line.size()) {
    const std::string_view rest = line.substr(p);
    if (rest != "R" && rest != "T" && rest != "\r") {
      error = at(p, "unexpected text after the frame");
      return false;
    }
  }
  f.timestamp_s = out.time_s;
  return true;
}

std::string format_candump_line(const CandumpRecord& r) {
  const double t = r.time_s < 0 ? 0.0 : r.time_s;
  auto sec = static_cast<long long>(std::floor(t));
  auto usec = static_cast<long long>(std::llround((t - double(sec)) * 1e6));
  if (usec >= 1000000) {
    ++sec;
    usec -= 1000000;
  }
  char head[48];
  std::snprintf(head, sizeof head, "(%010lld.%06lld) ", sec, usec);
  std::string s = head;
  s += r.interface;
  s += ' ';
  if (r.frame.error) {
    CanFrame f = r.frame;
    char id[16];
    std::snprintf(id, sizeof id, "%08X#", unsigned(f.id | kErrFlag));
    s += id;
    static const char* hex = "0123456789ABCDEF";
    for (int i = 0; i < f.dlc && i < 8; ++i) {
      s += hex[f.data[std::size_t(i)] >> 4];
      s += hex[f.data[std::size_t(i)] & 0xF];
    }
    return s;
  }
  return s + to_string(r.frame);
}

std::optional<CandumpRecord> CandumpReader::next() {
  std::string text;
  while (std::getline(in_, text)) {
    ++line_;
    if (line_ == 1 && text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // a UTF-8 byte-order mark
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.empty() || text[0] == '#') continue;  // blank lines and comments
    CandumpRecord r;
    std::string error;
    if (parse_candump_line(text, r, error)) return r;
    errors_.push_back(core::InputError::at_line(source_, line_, error));
    // A record glued to the end of a broken one (its newline lost): the search restarts at each
    // later "(", which begins a record and appears nowhere else in one.
    for (std::size_t p = text.find('(', 1); p != std::string::npos; p = text.find('(', p + 1)) {
      std::string e2;
      if (parse_candump_line(std::string_view(text).substr(p), r, e2)) return r;
    }
  }
  return std::nullopt;
}

}  // namespace sleipnir::drivers
