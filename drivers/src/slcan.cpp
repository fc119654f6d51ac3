#include "sleipnir/drivers/slcan.hpp"

#include <chrono>
#include <stdexcept>

#include "slcan_serial.hpp"

namespace sleipnir::drivers {

namespace {

struct BitrateCode {
  int bps;
  const char* cmd;
};
// Lawicel's table (S7 is 800 kbit/s in the CAN232/CANUSB manuals).
constexpr BitrateCode kBitrates[] = {{10000, "S0"},  {20000, "S1"},  {50000, "S2"},  {100000, "S3"}, {125000, "S4"},
                                     {250000, "S5"}, {500000, "S6"}, {800000, "S7"}, {1000000, "S8"}};

constexpr std::size_t kMaxLineLength = 1 + 8 + 1 + 16 + 4;  // "T" id dlc data timestamp

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool parse_hex(std::string_view s, std::size_t pos, std::size_t n, std::uint32_t& v, std::string& error) {
  v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (pos + i >= s.size()) {
      error = "line ends at character " + std::to_string(pos + i + 1) + ", expected " + std::to_string(n) + " hex digits";
      return false;
    }
    const int h = hex_value(s[pos + i]);
    if (h < 0) {
      error = "character " + std::to_string(pos + i + 1) + " '" + std::string(1, s[pos + i]) + "' is not a hex digit";
      return false;
    }
    v = v * 16 + std::uint32_t(h);
  }
  return true;
}

}  // namespace

std::optional<std::string> slcan_bitrate_command(int bitrate_bps) {
  for (const auto& b : kBitrates) {
    if (b.bps == bitrate_bps) return std::string(b.cmd);
  }
  return std::nullopt;
}

std::string slcan_bitrates_text() {
  std::string s;
  for (const auto& b : kBitrates) s += (s.empty() ? "" : ", ") + std::to_string(b.bps);
  return s;
}

std::string encode_slcan_frame(const CanFrame& f) {
  static const char* hex = "0123456789ABCDEF";
  std::string s;
  s.reserve(kMaxLineLength + 1);
  s += f.extended ? (f.remote ? 'R' : 'T') : (f.remote ? 'r' : 't');
  const int id_digits = f.extended ? 8 : 3;
  for (int i = id_digits - 1; i >= 0; --i) s += hex[(f.id >> (4 * i)) & 0xF];
  s += char('0' + (f.dlc > 8 ? 8 : f.dlc));
  if (!f.remote) {
    for (int i = 0; i < f.dlc && i < 8; ++i) {
      s += hex[f.data[std::size_t(i)] >> 4];
      s += hex[f.data[std::size_t(i)] & 0xF];
    }
  }
  s += '\r';
  return s;
}

bool parse_slcan_line(std::string_view line, SlcanLine& out, std::string& error) {
  out = SlcanLine{};
  out.text = std::string(line);
  if (line == "\a") {
    out.kind = SlcanLine::Kind::kNack;
    return true;
  }
  if (line.empty()) {
    out.kind = SlcanLine::Kind::kAck;
    return true;
  }
  const char c = line[0];
  if (c == 't' || c == 'T' || c == 'r' || c == 'R') {
    CanFrame& f = out.frame;
    f.extended = c == 'T' || c == 'R';
    f.remote = c == 'r' || c == 'R';
    const std::size_t id_digits = f.extended ? 8 : 3;
    std::uint32_t v = 0;
    if (!parse_hex(line, 1, id_digits, v, error)) return false;
    if (v > (f.extended ? kCanExtendedIdMax : kCanStandardIdMax)) {
      error = "identifier " + std::string(line.substr(1, id_digits)) + " does not fit " + (f.extended ? "29" : "11") + " bits";
      return false;
    }
    f.id = v;
    const std::size_t dlc_pos = 1 + id_digits;
    if (dlc_pos >= line.size() || line[dlc_pos] < '0' || line[dlc_pos] > '8') {
      error = "character " + std::to_string(dlc_pos + 1) + ": expected a data length 0..8";
      return false;
    }
    f.dlc = std::uint8_t(line[dlc_pos] - '0');
    std::size_t pos = dlc_pos + 1;
    if (!f.remote) {
      for (std::size_t i = 0; i < f.dlc; ++i, pos += 2) {
        if (!parse_hex(line, pos, 2, v, error)) return false;
        f.data[i] = std::uint8_t(v);
      }
    }
    const std::size_t rest = line.size() - pos;
    if (rest == 4) {  // the adapter's millisecond timestamp; the bus stamps frames on its own clock
      if (!parse_hex(line, pos, 4, v, error)) return false;
    } else if (rest != 0) {
      error = "expected " + std::to_string(pos) + " characters for dlc " + std::to_string(f.dlc) + ", got " +
              std::to_string(line.size());
      return false;
    }
    out.kind = SlcanLine::Kind::kFrame;
    return true;
  }
  if (c == 'z' || c == 'Z') {
    out.kind = SlcanLine::Kind::kTxAck;
    return true;
  }
  if (c == 'F' && line.size() == 3) {
    std::uint32_t v = 0;
    if (!parse_hex(line, 1, 2, v, error)) return false;
    out.kind = SlcanLine::Kind::kStatus;
    out.status_flags = std::uint8_t(v);
    return true;
  }
  if (c == 'O' || c == 'C' || c == 'L' || (c == 'S' && line.size() == 2) || c == 's') {
    out.kind = SlcanLine::Kind::kCommand;
    return true;
  }
  out.kind = SlcanLine::Kind::kOther;
  return true;
}

void SlcanLineSplitter::feed(std::string_view bytes, std::vector<std::string>& lines) {
  for (char c : bytes) {
    if (c == '\a') {
      partial_.clear();
      discarding_ = false;
      lines.emplace_back("\a");
    } else if (c == '\r' || c == '\n') {
      if (c == '\n' && partial_.empty()) continue;  // tolerate CRLF endings
      if (!discarding_) lines.push_back(partial_);
      partial_.clear();
      discarding_ = false;
    } else if ((c == 't' || c == 'T' || c == 'r' || c == 'R') &&
               (discarding_ || (!partial_.empty() && partial_[0] != 'N' && partial_[0] != 'V'))) {
      // No slcan line holds a frame letter after its first character (a frame's holds hex
      // digits; only a serial number or a version reply may hold letters): one starts the next
      // frame, the carriage return before it lost. The broken line before it is refused.
      if (!discarding_) lines.push_back(partial_);
      partial_.assign(1, c);
      discarding_ = false;
    } else if (!discarding_) {
      partial_ += c;
      if (partial_.size() > kMaxLineLength) {
        ++overlong_;
        discarding_ = true;
        partial_.clear();
      }
    }
  }
}

SlcanBus::SlcanBus(SlcanOptions options, const core::Clock& clock) : options_(std::move(options)), clock_(clock) {
  const auto rate = slcan_bitrate_command(options_.bitrate_bps);
  if (!rate) {
    throw std::runtime_error(name() + ": slcan has no bitrate " + std::to_string(options_.bitrate_bps) +
                             " bit/s; use one of " + slcan_bitrates_text());
  }
  try {
    port_ = std::make_unique<SlcanSerialPort>(options_.device, options_.serial_baud);
  } catch (const std::exception& e) {
    throw std::runtime_error(name() + ": " + e.what());
  }
  command("C", false);  // close a channel left open; an adapter that is already closed may refuse
  command(*rate, true);
  command(options_.listen_only ? "L" : "O", true);
  next_status_s_ = clock_.now_s();  // the first receive asks for the status
}

SlcanBus::~SlcanBus() {
  if (port_) port_->write("C\r");
}

CanBusHealth SlcanBus::health() const {
  CanBusHealth h = health_;
  h.rx_dropped += splitter_.overlong();
  return h;
}

std::string SlcanBus::name() const {
  return "slcan:" + options_.device + "@" + std::to_string(options_.bitrate_bps);
}

void SlcanBus::command(const std::string& cmd, bool must_ack) {
  if (!port_->write(cmd + "\r")) throw std::runtime_error(name() + ": cannot write '" + cmd + "' to the adapter");
  // I/O deadline on the steady clock: it bounds a wait on the device, it is not module time.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.ack_timeout_s);
  for (;;) {
    while (next_line_ < lines_.size()) {
      const std::string line = lines_[next_line_++];
      SlcanLine parsed;
      std::string error;
      if (!parse_slcan_line(line, parsed, error)) continue;
      if (parsed.kind == SlcanLine::Kind::kAck) return;
      if (parsed.kind == SlcanLine::Kind::kNack) {
        if (!must_ack) return;
        throw std::runtime_error(name() + ": adapter refused '" + cmd + "' (answered BEL)");
      }
      // frames and other lines before the answer are not ours to keep while opening
    }
    const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0.0) {
      if (!must_ack) return;
      throw std::runtime_error(name() + ": no answer to '" + cmd + "' within " + std::to_string(options_.ack_timeout_s) +
                               " s (is it an slcan adapter?)");
    }
    std::string bytes;
    if (port_->read_some(bytes, left) < 0) throw std::runtime_error(name() + ": serial port failed while opening");
    splitter_.feed(bytes, lines_);
  }
}

CanStatus SlcanBus::send(const CanFrame& frame) {
  if (!is_valid(frame) || frame.error) return CanStatus::kInvalid;
  if (!port_) return CanStatus::kClosed;
  if (!port_->write(encode_slcan_frame(frame))) return CanStatus::kIoError;
  ++health_.tx_frames;
  return CanStatus::kOk;
}

bool SlcanBus::handle_line(const std::string& line, CanFrame& out) {
  SlcanLine parsed;
  std::string error;
  if (!parse_slcan_line(line, parsed, error)) {
    ++health_.rx_dropped;
    return false;
  }
  switch (parsed.kind) {
    case SlcanLine::Kind::kFrame:
      parsed.frame.timestamp_s = clock_.now_s();
      if (!passes_filters(filters_, parsed.frame)) return false;
      out = parsed.frame;
      ++health_.rx_frames;
      return true;
    case SlcanLine::Kind::kStatus: {
      // The adapter's error flags become an error frame, as SocketCAN reports controller problems.
      const std::uint8_t s = parsed.status_flags;
      if (s == 0) return false;
      CanFrame e;
      e.error = true;
      e.dlc = 8;
      e.timestamp_s = clock_.now_s();
      if (s & (slcan_status::kRxFifoFull | slcan_status::kTxFifoFull | slcan_status::kDataOverrun |
               slcan_status::kErrorWarning | slcan_status::kErrorPassive)) {
        e.id |= can_error::kController;
      }
      if (s & slcan_status::kArbitrationLost) e.id |= can_error::kLostArbitration;
      if (s & slcan_status::kBusError) e.id |= can_error::kBusError;
      e.data[1] = s;  // the raw flags, for a person reading the log
      ++health_.error_frames;
      out = e;
      return true;
    }
    case SlcanLine::Kind::kNack:
      ++refused_;
      return false;
    case SlcanLine::Kind::kCommand:
      ++peer_commands_;
      return false;
    default:
      return false;
  }
}

CanStatus SlcanBus::receive(CanFrame& out, double timeout_s) {
  if (!port_) return CanStatus::kClosed;
  if (options_.status_period_s > 0.0) {
    const double now = clock_.now_s();
    if (now >= next_status_s_) {  // the answer ("Fxx") arrives among the frames
      if (!port_->write("F\r")) return CanStatus::kIoError;
      ++status_requests_;
      next_status_s_ = now + options_.status_period_s;
    }
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    while (next_line_ < lines_.size()) {
      if (handle_line(lines_[next_line_++], out)) return CanStatus::kOk;
    }
    lines_.clear();
    next_line_ = 0;
    const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    std::string bytes;
    const int n = port_->read_some(bytes, left > 0.0 ? left : 0.0);
    if (n < 0) return CanStatus::kIoError;
    splitter_.feed(bytes, lines_);
    if (n == 0 && left <= 0.0) return CanStatus::kTimeout;
  }
}

}  // namespace sleipnir::drivers
