#pragma once
// gpsd's regression captures (test/daemon/*.log): `#` comment lines (a header, and in text logs
// also mid-file segment markers) around the bytes exactly as the serial port delivered them.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sleipnir::drivers {

struct GpsdCapture {
  std::string source;
  std::vector<std::string> comments;  // every comment line, without the leading "#"
  std::optional<int> serial_baud;     // from a "Serial: <baud> 8N1" header line
  std::optional<std::string> date;    // from a "Date: yyyy-mm-dd" header line
  std::vector<std::uint8_t> bytes;    // what the receiver sent, comments removed
  std::size_t header_bytes = 0;       // size of the leading comment block in the file
};

/// Splits a capture. The leading comment block is always removed; later lines that start with
/// `#` are removed only when the data is text (NMEA), never inside binary data, where 0x23 is
/// an ordinary byte.
GpsdCapture parse_gpsd_capture(const std::vector<std::uint8_t>& file_bytes, const std::string& source);

/// Reads and splits a capture file; throws core::InputError naming the file when it cannot be read.
GpsdCapture read_gpsd_capture(const std::string& path);

}  // namespace sleipnir::drivers
