#include "sleipnir/drivers/gpsd_capture.hpp"

#include <algorithm>
#include <cctype>
#include <string_view>

#include "sleipnir/drivers/byte_stream.hpp"

namespace sleipnir::drivers {

namespace {
bool is_text(const std::vector<std::uint8_t>& b, std::size_t from) {
  // NMEA is printable ASCII with CR/LF; a capture with other bytes is binary. A few stray
  // control bytes (corrupt NMEA, e.g. NULs) must not make a text log binary.
  std::size_t odd = 0;
  for (std::size_t i = from; i < b.size(); ++i) {
    const std::uint8_t c = b[i];
    if (c >= 0x80 || (c < 0x20 && c != '\r' && c != '\n' && c != '\t')) ++odd;
  }
  return odd * 100 <= (b.size() - from);
}

std::string trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return std::string(s);
}

void read_key(GpsdCapture& c, const std::string& comment) {
  // "Key: value" or "Key = value".
  const auto sep = comment.find_first_of(":=");
  if (sep == std::string::npos) return;
  const std::string key = trim(std::string_view(comment).substr(0, sep));
  const std::string value = trim(std::string_view(comment).substr(sep + 1));
  if (key == "Serial" && !value.empty()) {
    try {
      c.serial_baud = std::stoi(value);
    } catch (...) {  // not a number: leave the baud unknown
    }
  } else if (key == "Date" && value.size() >= 10) {
    c.date = value.substr(0, 10);
  }
}
}  // namespace

GpsdCapture parse_gpsd_capture(const std::vector<std::uint8_t>& file, const std::string& source) {
  GpsdCapture c;
  c.source = source;
  std::size_t i = 0;
  auto take_comment = [&](std::size_t start) {
    std::size_t end = start;
    while (end < file.size() && file[end] != '\n') ++end;
    std::string line(file.begin() + static_cast<std::ptrdiff_t>(start + 1), file.begin() + static_cast<std::ptrdiff_t>(end));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    c.comments.push_back(line);
    return end < file.size() ? end + 1 : end;
  };
  while (i < file.size() && file[i] == '#') {
    const std::size_t next = take_comment(i);
    read_key(c, trim(c.comments.back()));
    i = next;
  }
  c.header_bytes = i;
  if (!is_text(file, i)) {
    c.bytes.assign(file.begin() + static_cast<std::ptrdiff_t>(i), file.end());
    return c;
  }
  c.bytes.reserve(file.size() - i);
  bool line_start = true;
  while (i < file.size()) {
    if (line_start && file[i] == '#') {
      i = take_comment(i);
      continue;
    }
    line_start = file[i] == '\n';
    c.bytes.push_back(file[i]);
    ++i;
  }
  return c;
}

GpsdCapture read_gpsd_capture(const std::string& path) { return parse_gpsd_capture(read_file_bytes(path), path); }

}  // namespace sleipnir::drivers
