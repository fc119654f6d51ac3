#pragma once
// candump's log format, as written by `candump -l` and read by canplayer, log2asc and python-can:
//   (1436509052.249713) can0 123#DEADBEEF
// one frame a line: the receive time in seconds since the Unix epoch with microseconds, the
// interface, and the frame in compact notation (3 hex digits: 11-bit id; 8: 29-bit id; "R":
// remote; an error frame has CAN_ERR_FLAG 0x20000000 in its 8-digit id).

#include <cstdint>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "sleipnir/core/error.hpp"
#include "sleipnir/drivers/can_frame.hpp"

namespace sleipnir::drivers {

struct CandumpRecord {
  double time_s = 0.0;      // seconds since the Unix epoch (microsecond resolution)
  std::string interface;    // "can0"
  CanFrame frame;           // frame.timestamp_s == time_s
};

/// Parses one log line. Returns false and sets `error` (the character position and what was
/// expected) when it is malformed. CAN FD frames ("##") are refused: the bus is classic CAN.
bool parse_candump_line(std::string_view line, CandumpRecord& out, std::string& error);

/// The record as one log line, without the newline.
std::string format_candump_line(const CandumpRecord& r);

/// Reads a log record by record; a malformed line is recorded as an InputError ("FILE:LINE:
/// reason") and skipped, so one bad line does not lose the rest; a good record glued to its end
/// (a newline lost) is still read. A UTF-8 byte-order mark before the first line is skipped.
class CandumpReader {
 public:
  CandumpReader(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}
  /// The next good record, or nullopt at the end of the stream.
  std::optional<CandumpRecord> next();
  const std::vector<core::InputError>& errors() const { return errors_; }
  std::size_t line() const { return line_; }

 private:
  std::istream& in_;
  std::string source_;
  std::size_t line_ = 0;
  std::vector<core::InputError> errors_;
};

/// Writes records as candump does (one line each, flushed by the caller's stream).
class CandumpWriter {
 public:
  explicit CandumpWriter(std::ostream& out) : out_(out) {}
  void write(const CandumpRecord& r) { out_ << format_candump_line(r) << '\n'; }
  void write(const CanFrame& f, const std::string& interface, double time_s) {
    write(CandumpRecord{time_s, interface, f});
  }

 private:
  std::ostream& out_;
};

}  // namespace sleipnir::drivers
