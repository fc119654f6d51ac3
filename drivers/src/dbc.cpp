#include "sleipnir/drivers/dbc.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"

namespace sleipnir::drivers {

// ---------------------------------------------------------------------------------------------
// Bit layout

namespace {

/// The data bit (byte * 8 + bit-in-byte) of the signal's i-th bit counted from the least
/// significant one.
int bit_position(const DbcSignal& s, int i) {
  if (s.order == ByteOrder::kLittleEndian) return s.start_bit + i;
  // Motorola: start_bit is the MSB; walk towards the LSB in sawtooth order.
  int pos = s.start_bit;
  for (int k = s.length - 1; k > i; --k) pos = (pos % 8 == 0) ? pos + 15 : pos - 1;
  return pos;
}

std::uint64_t bit_mask(const DbcSignal& s, int bytes) {
  std::uint64_t m = 0;
  for (int i = 0; i < s.length; ++i) {
    const int p = bit_position(s, i);
    if (p >= 0 && p < bytes * 8) m |= std::uint64_t(1) << p;
  }
  return m;
}

std::string number_text(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

}  // namespace

namespace {
/// The payload as one 64-bit word, little-endian and big-endian (missing bytes read as zero).
struct PayloadWords {
  std::uint64_t le = 0, be = 0;
  explicit PayloadWords(std::span<const std::uint8_t> data) {
    const std::size_t n = data.size() < 8 ? data.size() : 8;
    for (std::size_t i = 0; i < n; ++i) {
      le |= std::uint64_t(data[i]) << (8 * i);
      be |= std::uint64_t(data[i]) << (8 * (7 - i));
    }
  }
};

std::int64_t raw_from_words(const DbcSignal& s, const PayloadWords& w) {
  const std::uint64_t mask = s.length >= 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << s.length) - 1;
  std::uint64_t raw = 0;
  if (s.order == ByteOrder::kLittleEndian) {
    raw = s.start_bit + s.length <= 64 ? (w.le >> s.start_bit) & mask : 0;
  } else {
    // Motorola: the MSB's position counted from the word's top bit (byte 0 bit 7 is 0).
    const int msb = (s.start_bit / 8) * 8 + (7 - s.start_bit % 8);
    raw = msb + s.length <= 64 ? (w.be >> (64 - msb - s.length)) & mask : 0;
  }
  if (s.is_signed && s.length < 64 && (raw >> (s.length - 1)) & 1u) raw |= ~std::uint64_t(0) << s.length;
  return std::int64_t(raw);
}
}  // namespace

std::int64_t DbcSignal::extract_raw(std::span<const std::uint8_t> data) const {
  return raw_from_words(*this, PayloadWords(data));
}

void DbcSignal::insert_raw(std::span<std::uint8_t> data, std::int64_t raw) const {
  const auto u = std::uint64_t(raw);
  for (int i = 0; i < length; ++i) {
    const int p = bit_position(*this, i);
    if (std::size_t(p / 8) >= data.size()) continue;
    const auto bit = std::uint8_t(1u << (p % 8));
    if ((u >> i) & 1u) {
      data[std::size_t(p / 8)] |= bit;
    } else {
      data[std::size_t(p / 8)] &= std::uint8_t(~bit);
    }
  }
}

std::int64_t DbcSignal::to_raw(double physical) const { return std::llround((physical - offset) / factor); }

std::int64_t DbcSignal::raw_min() const {
  if (!is_signed) return 0;
  return length >= 64 ? std::numeric_limits<std::int64_t>::min() : -(std::int64_t(1) << (length - 1));
}

std::int64_t DbcSignal::raw_max() const {
  if (length >= 64) return std::numeric_limits<std::int64_t>::max();
  return is_signed ? (std::int64_t(1) << (length - 1)) - 1 : (std::int64_t(1) << length) - 1;
}

const DbcSignal* DbcMessage::signal(std::string_view n) const {
  const int i = signal_index(n);
  return i < 0 ? nullptr : &signals[std::size_t(i)];
}

int DbcMessage::signal_index(std::string_view n) const {
  for (std::size_t i = 0; i < signals.size(); ++i) {
    if (signals[i].name == n) return int(i);
  }
  return -1;
}

std::string DbcStatus::message_text() const {
  const std::string sig = signal ? signal->name : "?";
  const std::string unit = signal && !signal->unit.empty() ? " " + signal->unit : "";
  switch (code) {
    case DbcCode::kOk: return "ok";
    case DbcCode::kOutOfRange:
      return sig + " = " + number_text(value) + unit + " is out of range [" + number_text(signal->min) + ", " +
             number_text(signal->max) + "]";
    case DbcCode::kNotRepresentable:
      return sig + " = " + number_text(value) + unit + " does not fit its " + std::to_string(signal->length) + " bits";
    case DbcCode::kNotFinite: return sig + " is not a finite number";
    case DbcCode::kUnknownSignal: return "no such signal in " + (message ? message->name : std::string("?"));
    case DbcCode::kWrongLength:
      return (message ? message->name : std::string("?")) + " needs " + std::to_string(message ? message->length : 0) +
             " bytes, the frame has " + number_text(value);
    case DbcCode::kUnknownMessage: return "no message with this id in the DBC";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Encode / decode

namespace {
DbcStatus encode_one(const DbcMessage& m, const DbcSignal& s, double physical, CanFrame& out) {
  DbcStatus st;
  st.message = &m;
  st.signal = &s;
  st.value = physical;
  if (!std::isfinite(physical)) {
    st.code = DbcCode::kNotFinite;
    return st;
  }
  // The range check allows half a step of rounding slack, so a value read back from the wire
  // at the limit encodes again.
  const double slack = std::abs(s.factor) * 0.5;
  if (s.has_range() && (physical < s.min - slack || physical > s.max + slack)) {
    st.code = DbcCode::kOutOfRange;
    return st;
  }
  const double raw_d = std::round((physical - s.offset) / s.factor);
  if (raw_d < double(s.raw_min()) || raw_d > double(s.raw_max())) {
    st.code = DbcCode::kNotRepresentable;
    return st;
  }
  s.insert_raw(std::span(out.data.data(), std::size_t(m.length)), std::int64_t(raw_d));
  return DbcStatus{DbcCode::kOk, &m, nullptr, 0.0};
}

double default_physical(const DbcSignal& s) {
  // Zero when allowed, else the range's lower end.
  if (!s.has_range() || (s.min <= 0.0 && s.max >= 0.0)) return 0.0;
  return s.min;
}

void start_frame(const DbcMessage& m, CanFrame& out) {
  out = CanFrame{};
  out.id = m.id;
  out.extended = m.extended;
  out.dlc = std::uint8_t(m.length);
}
}  // namespace

DbcStatus Dbc::encode(const DbcMessage& m, std::span<const DbcValue> values, CanFrame& out) {
  start_frame(m, out);
  for (const auto& v : values) {
    if (m.signal_index(v.signal) < 0) return DbcStatus{DbcCode::kUnknownSignal, &m, nullptr, v.physical};
  }
  for (const auto& s : m.signals) {
    double phys = default_physical(s);
    for (const auto& v : values) {
      if (v.signal == s.name) phys = v.physical;
    }
    const DbcStatus st = encode_one(m, s, phys, out);
    if (!st) return st;
  }
  return DbcStatus{DbcCode::kOk, &m, nullptr, 0.0};
}

DbcStatus Dbc::encode(const DbcMessage& m, std::span<const double> physical, CanFrame& out) {
  start_frame(m, out);
  if (physical.size() != m.signals.size()) return DbcStatus{DbcCode::kUnknownSignal, &m, nullptr, double(physical.size())};
  for (std::size_t i = 0; i < m.signals.size(); ++i) {
    const DbcStatus st = encode_one(m, m.signals[i], physical[i], out);
    if (!st) return st;
  }
  return DbcStatus{DbcCode::kOk, &m, nullptr, 0.0};
}

DbcStatus Dbc::decode(const CanFrame& f, std::vector<double>& physical) const {
  const DbcMessage* m = find(f.id, f.extended);
  physical.resize(m ? m->signals.size() : 0);
  return decode(f, std::span<double>(physical));
}

DbcStatus Dbc::decode(const CanFrame& f, std::span<double> physical) const {
  const DbcMessage* m = find(f.id, f.extended);
  if (!m || f.error || f.remote) return DbcStatus{DbcCode::kUnknownMessage, nullptr, nullptr, 0.0};
  if (f.dlc < m->length) return DbcStatus{DbcCode::kWrongLength, m, nullptr, double(f.dlc)};
  if (physical.size() < m->signals.size()) return DbcStatus{DbcCode::kUnknownSignal, m, nullptr, double(physical.size())};
  const PayloadWords words(std::span<const std::uint8_t>(f.data.data(), f.dlc));
  std::optional<std::int64_t> mux;
  for (const auto& s : m->signals) {
    if (s.is_multiplexor) mux = raw_from_words(s, words);
  }
  for (std::size_t i = 0; i < m->signals.size(); ++i) {
    const auto& s = m->signals[i];
    if (s.multiplex_value && (!mux || *mux != *s.multiplex_value)) {
      physical[i] = std::numeric_limits<double>::quiet_NaN();
    } else {
      physical[i] = double(raw_from_words(s, words)) * s.factor + s.offset;
    }
  }
  return DbcStatus{DbcCode::kOk, m, nullptr, 0.0};
}

const DbcMessage* Dbc::find(std::uint32_t id, bool extended) const {
  const auto it = by_key_.find((std::uint64_t(extended) << 32) | id);
  return it == by_key_.end() ? nullptr : &messages_[it->second];
}

const DbcMessage* Dbc::find(std::string_view name) const {
  for (const auto& m : messages_) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Parser

namespace {

constexpr std::uint32_t kDbcExtendedFlag = 0x80000000u;
constexpr std::uint32_t kIndependentSignals = 0xC0000000u;  // VECTOR__INDEPENDENT_SIG_MSG

class Cursor {
 public:
  Cursor(std::string_view text, const std::string& source) : t_(text), source_(source) {}

  bool at_end() {
    skip_space();
    return p_ >= t_.size();
  }
  std::size_t line() const { return line_; }

  [[noreturn]] void fail(const std::string& reason) const { throw core::InputError::at_line(source_, line_, reason); }

  /// Skips spaces, tabs and newlines (and // comments).
  void skip_space() {
    while (p_ < t_.size()) {
      const char c = t_[p_];
      if (c == '\n') {
        ++line_;
        ++p_;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        ++p_;
      } else if (c == '/' && p_ + 1 < t_.size() && t_[p_ + 1] == '/') {
        while (p_ < t_.size() && t_[p_] != '\n') ++p_;
      } else {
        break;
      }
    }
  }
  /// Skips spaces and tabs on the current line only.
  void skip_blank() {
    while (p_ < t_.size() && (t_[p_] == ' ' || t_[p_] == '\t' || t_[p_] == '\r')) ++p_;
  }
  bool at_line_end() {
    skip_blank();
    return p_ >= t_.size() || t_[p_] == '\n';
  }
  char peek() {
    skip_space();
    return p_ < t_.size() ? t_[p_] : '\0';
  }
  bool accept(char c) {
    if (peek() != c) return false;
    ++p_;
    return true;
  }
  void expect(char c, const char* what) {
    if (!accept(c)) fail(std::string("expected '") + c + "' " + what + found());
  }
  std::string found() {
    skip_space();
    if (p_ >= t_.size()) return ", found the end of the file";
    std::size_t e = p_;
    while (e < t_.size() && e - p_ < 12 && !std::isspace(static_cast<unsigned char>(t_[e]))) ++e;
    return ", found '" + std::string(t_.substr(p_, e - p_)) + "'";
  }
  static bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
  std::string ident(const char* what) {
    skip_space();
    const std::size_t s = p_;
    while (p_ < t_.size() && ident_char(t_[p_])) ++p_;
    if (p_ == s) fail(std::string("expected ") + what + found());
    return std::string(t_.substr(s, p_ - s));
  }
  /// An identifier on the current line, or "" at the line's end.
  std::string ident_on_line() {
    skip_blank();
    const std::size_t s = p_;
    while (p_ < t_.size() && ident_char(t_[p_])) ++p_;
    return std::string(t_.substr(s, p_ - s));
  }
  double number(const char* what) {
    skip_space();
    const std::size_t s = p_;
    while (p_ < t_.size() && (std::isdigit(static_cast<unsigned char>(t_[p_])) || t_[p_] == '+' || t_[p_] == '-' ||
                              t_[p_] == '.' || t_[p_] == 'e' || t_[p_] == 'E')) {
      ++p_;
    }
    const std::string tok(t_.substr(s, p_ - s));
    char* end = nullptr;
    const double v = tok.empty() ? 0.0 : std::strtod(tok.c_str(), &end);
    if (tok.empty() || end != tok.c_str() + tok.size() || !std::isfinite(v)) {
      p_ = s;
      fail(std::string("expected ") + what + " (a number)" + found());
    }
    return v;
  }
  std::int64_t integer(const char* what) {
    const double v = number(what);
    if (v != std::floor(v) || std::abs(v) > 9.0e15) fail(std::string(what) + " must be a whole number");
    return std::int64_t(v);
  }
  std::string quoted(const char* what) {
    skip_space();
    if (p_ >= t_.size() || t_[p_] != '"') fail(std::string("expected ") + what + " in double quotes" + found());
    const std::size_t start_line = line_;
    ++p_;
    std::string s;
    while (p_ < t_.size() && t_[p_] != '"') {
      if (t_[p_] == '\\' && p_ + 1 < t_.size()) ++p_;
      if (t_[p_] == '\n') ++line_;
      s += t_[p_++];
    }
    if (p_ >= t_.size()) {
      line_ = start_line;
      fail(std::string(what) + ": string opened here is never closed");
    }
    ++p_;
    return s;
  }
  void rest_of_line() {
    while (p_ < t_.size() && t_[p_] != '\n') ++p_;
  }
  /// Skips a statement up to and including its ';' (strings may contain ';').
  void skip_statement() {
    const std::size_t start_line = line_;
    while (p_ < t_.size() && t_[p_] != ';') {
      if (t_[p_] == '"') {
        quoted("text");
        continue;
      }
      if (t_[p_] == '\n') ++line_;
      ++p_;
    }
    if (p_ >= t_.size()) {
      line_ = start_line;
      fail("statement is not ended by ';'");
    }
    ++p_;
  }
  /// True when the next line starts with blank space (NS_ entries are indented).
  bool next_line_indented() {
    std::size_t q = p_;
    while (q < t_.size() && t_[q] != '\n') ++q;
    if (q >= t_.size()) return false;
    ++q;
    return q < t_.size() && (t_[q] == ' ' || t_[q] == '\t' || t_[q] == '\r' || t_[q] == '\n');
  }
  void next_line() {
    rest_of_line();
    if (p_ < t_.size()) {
      ++p_;
      ++line_;
    }
  }

 private:
  std::string_view t_;
  const std::string& source_;
  std::size_t p_ = 0;
  std::size_t line_ = 1;
};

struct Builder {
  std::vector<DbcMessage> messages;
  std::vector<std::size_t> message_lines;
  std::vector<std::vector<std::size_t>> signal_lines;
  bool last_is_pseudo = false;

  DbcMessage* by_raw_id(std::uint32_t raw_id) {
    const bool ext = raw_id & kDbcExtendedFlag;
    const std::uint32_t id = raw_id & (ext ? kCanExtendedIdMax : 0xFFFFFFFFu);
    for (auto& m : messages) {
      if (m.id == id && m.extended == ext) return &m;
    }
    return nullptr;
  }
};

void parse_message(Cursor& c, Builder& b) {
  const std::size_t line = c.line();
  const double raw = c.number("message id");
  if (raw < 0 || raw > 4294967295.0 || raw != std::floor(raw)) c.fail("message id must be a whole number");
  const auto raw_id = std::uint32_t(raw);
  const std::string name = c.ident("message name");
  c.expect(':', "after the message name");
  const auto length = c.integer("message length in bytes");
  std::string tx = c.ident_on_line();
  c.rest_of_line();
  if (raw_id == kIndependentSignals) {  // the CANdb++ pseudo-message for unplaced signals
    b.last_is_pseudo = true;
    return;
  }
  b.last_is_pseudo = false;
  if (length < 0 || length > 8) c.fail("message '" + name + "' has length " + std::to_string(length) + "; classic CAN carries 0..8 bytes");
  DbcMessage m;
  m.extended = (raw_id & kDbcExtendedFlag) != 0;
  m.id = m.extended ? raw_id & ~kDbcExtendedFlag : raw_id;
  if (m.extended ? m.id > kCanExtendedIdMax : m.id > kCanStandardIdMax) {
    c.fail("message '" + name + "' id " + std::to_string(raw_id) + " does not fit " + (m.extended ? "29" : "11") +
           " bits (set bit 31 for an extended id)");
  }
  for (std::size_t i = 0; i < b.messages.size(); ++i) {
    if (b.messages[i].name == name) c.fail("message '" + name + "' is defined twice (first on line " + std::to_string(b.message_lines[i]) + ")");
    if (b.messages[i].id == m.id && b.messages[i].extended == m.extended) {
      c.fail("message '" + name + "' reuses the id of '" + b.messages[i].name + "' (line " + std::to_string(b.message_lines[i]) + ")");
    }
  }
  m.name = name;
  m.length = int(length);
  m.transmitter = tx;
  b.messages.push_back(std::move(m));
  b.message_lines.push_back(line);
  b.signal_lines.emplace_back();
}

void parse_signal(Cursor& c, Builder& b) {
  const std::size_t line = c.line();
  DbcSignal s;
  s.name = c.ident("signal name");
  // multiplexing: "M" (the multiplexor) or "mN" (selected when the multiplexor is N)
  if (c.peek() != ':') {
    const std::string mux = c.ident("multiplexer indicator or ':'");
    if (mux == "M") {
      s.is_multiplexor = true;
    } else if (mux.size() > 1 && mux[0] == 'm' && std::all_of(mux.begin() + 1, mux.end(), ::isdigit)) {
      s.multiplex_value = std::atoi(mux.c_str() + 1);
    } else {
      c.fail("signal '" + s.name + "': multiplexer indicator '" + mux + "' is not M or mN (extended multiplexing is not supported)");
    }
  }
  c.expect(':', "after the signal name");
  s.start_bit = int(c.integer("start bit"));
  c.expect('|', "between start bit and length");
  s.length = int(c.integer("signal length"));
  c.expect('@', "before the byte order");
  const char order = c.peek();
  if (order == '0' || order == '1') c.accept(order);
  if (order != '0' && order != '1') c.fail("signal '" + s.name + "': byte order must be 0 (Motorola) or 1 (Intel)");
  s.order = order == '1' ? ByteOrder::kLittleEndian : ByteOrder::kBigEndian;
  const char sign = c.peek();
  if (sign != '+' && sign != '-') c.fail("signal '" + s.name + "': expected '+' (unsigned) or '-' (signed)" + c.found());
  c.accept(sign);
  s.is_signed = sign == '-';
  c.expect('(', "before factor,offset");
  s.factor = c.number("factor");
  c.expect(',', "between factor and offset");
  s.offset = c.number("offset");
  c.expect(')', "after factor,offset");
  c.expect('[', "before min|max");
  s.min = c.number("minimum");
  c.expect('|', "between minimum and maximum");
  s.max = c.number("maximum");
  c.expect(']', "after min|max");
  s.unit = c.quoted("unit");
  while (true) {
    const std::string r = c.ident_on_line();
    if (r.empty()) break;
    s.receivers.push_back(r);
    c.skip_blank();
    if (!c.at_line_end() && !c.accept(',')) break;
  }
  c.rest_of_line();
  if (b.last_is_pseudo) return;
  if (b.messages.empty()) c.fail("signal '" + s.name + "' comes before any BO_ message");
  DbcMessage& m = b.messages.back();
  const std::string where = "signal '" + s.name + "' of '" + m.name + "'";
  if (s.length < 1 || s.length > 64) c.fail(where + ": length " + std::to_string(s.length) + " is not 1..64 bits");
  if (s.factor == 0.0) c.fail(where + ": factor must not be 0");
  if (s.min > s.max) c.fail(where + ": minimum " + number_text(s.min) + " is above maximum " + number_text(s.max));
  if (s.start_bit < 0 || s.start_bit > 63) c.fail(where + ": start bit " + std::to_string(s.start_bit) + " is not 0..63");
  if (s.is_multiplexor && s.multiplex_value) c.fail(where + ": cannot be both multiplexor and multiplexed");
  // Every bit inside the message.
  for (int i = 0; i < s.length; ++i) {
    const int p = bit_position(s, i);
    if (p < 0 || p >= m.length * 8) {
      c.fail(where + " reaches bit " + std::to_string(p) + " but the message has " + std::to_string(m.length) + " bytes");
    }
  }
  const std::uint64_t mask = bit_mask(s, m.length);
  for (std::size_t i = 0; i < m.signals.size(); ++i) {
    const auto& o = m.signals[i];
    if (o.name == s.name) c.fail(where + " is defined twice (first on line " + std::to_string(b.signal_lines.back()[i]) + ")");
    const bool exclusive = s.multiplex_value && o.multiplex_value && *s.multiplex_value != *o.multiplex_value;
    if (!exclusive && (bit_mask(o, m.length) & mask)) {
      c.fail(where + " overlaps the bits of '" + o.name + "' (line " + std::to_string(b.signal_lines.back()[i]) + ")");
    }
  }
  if (s.multiplex_value) {
    bool has_mux = false;
    for (const auto& o : m.signals) has_mux = has_mux || o.is_multiplexor;
    if (!has_mux) c.fail(where + " is multiplexed but no multiplexor (M) signal comes before it");
  }
  m.signals.push_back(std::move(s));
  b.signal_lines.back().push_back(line);
}

DbcSignal* find_signal(Cursor& c, Builder& b, std::uint32_t raw_id, const std::string& name, const char* what) {
  if (raw_id == kIndependentSignals) return nullptr;
  DbcMessage* m = b.by_raw_id(raw_id);
  if (!m) c.fail(std::string(what) + " names message id " + std::to_string(raw_id) + ", which no BO_ defines");
  for (auto& s : m->signals) {
    if (s.name == name) return &s;
  }
  c.fail(std::string(what) + " names signal '" + name + "', which message '" + m->name + "' does not have");
}

void parse_comment(Cursor& c, Builder& b) {
  if (c.peek() == '"') {
    c.quoted("comment");
  } else {
    const std::string kind = c.ident("BU_, BO_, SG_ or EV_");
    if (kind == "BO_") {
      const auto id = std::uint32_t(c.integer("message id"));
      const std::string text = c.quoted("comment");
      if (id != kIndependentSignals) {
        DbcMessage* m = b.by_raw_id(id);
        if (!m) c.fail("comment names message id " + std::to_string(id) + ", which no BO_ defines");
        m->comment = text;
      }
    } else if (kind == "SG_") {
      const auto id = std::uint32_t(c.integer("message id"));
      const std::string name = c.ident("signal name");
      const std::string text = c.quoted("comment");
      if (DbcSignal* s = find_signal(c, b, id, name, "comment")) s->comment = text;
    } else if (kind == "BU_" || kind == "EV_") {
      c.ident("name");
      c.quoted("comment");
    } else {
      c.fail("comment for '" + kind + "': expected BU_, BO_, SG_ or EV_");
    }
  }
  c.expect(';', "at the end of the comment");
}

void parse_values(Cursor& c, Builder& b) {
  if (!std::isdigit(static_cast<unsigned char>(c.peek()))) {  // VAL_ for an environment variable
    c.skip_statement();
    return;
  }
  const auto id = std::uint32_t(c.integer("message id"));
  const std::string name = c.ident("signal name");
  DbcSignal* s = find_signal(c, b, id, name, "value table");
  while (!c.accept(';')) {
    const auto v = c.integer("raw value");
    const std::string text = c.quoted("value name");
    if (s) s->value_names[v] = text;
  }
}

void parse_attribute(Cursor& c, Builder& b) {
  const std::string attr = c.quoted("attribute name");
  if (attr == "GenMsgCycleTime" && c.peek() == 'B') {
    const std::string kind = c.ident("object kind");
    if (kind == "BO_") {
      const auto id = std::uint32_t(c.integer("message id"));
      const auto v = c.integer("cycle time in ms");
      if (DbcMessage* m = b.by_raw_id(id)) m->cycle_time_ms = int(v);
      c.expect(';', "at the end of the attribute");
      return;
    }
  }
  c.skip_statement();
}

}  // namespace

Dbc Dbc::parse(std::string_view text, const std::string& source) {
  Cursor c(text, source);
  Builder b;
  Dbc dbc;
  dbc.source_ = source;
  while (!c.at_end()) {
    const std::string kw = c.ident("a keyword (BO_, SG_, CM_, ...)");
    if (kw == "VERSION") {
      dbc.version_ = c.quoted("version");
    } else if (kw == "NS_") {
      c.expect(':', "after NS_");
      while (c.next_line_indented()) c.next_line();
      c.next_line();
    } else if (kw == "BS_") {
      c.expect(':', "after BS_");
      c.rest_of_line();
    } else if (kw == "BU_") {
      c.expect(':', "after BU_");
      for (std::string n = c.ident_on_line(); !n.empty(); n = c.ident_on_line()) dbc.nodes_.push_back(n);
      c.rest_of_line();
    } else if (kw == "BO_") {
      parse_message(c, b);
    } else if (kw == "SG_") {
      parse_signal(c, b);
    } else if (kw == "CM_") {
      parse_comment(c, b);
    } else if (kw == "VAL_") {
      parse_values(c, b);
    } else if (kw == "BA_") {
      parse_attribute(c, b);
    } else if (kw == "SIG_VALTYPE_") {
      c.fail("SIG_VALTYPE_: IEEE float signals are not supported; use scaled integers");
    } else if (kw == "BA_DEF_" || kw == "BA_DEF_DEF_" || kw == "BA_DEF_REL_" || kw == "BA_REL_" ||
               kw == "BA_DEF_DEF_REL_" || kw == "VAL_TABLE_" || kw == "BO_TX_BU_" || kw == "EV_" ||
               kw == "ENVVAR_DATA_" || kw == "SGTYPE_" || kw == "SIG_GROUP_" || kw == "SIG_TYPE_REF_" ||
               kw == "SG_MUL_VAL_" || kw == "BU_SG_REL_" || kw == "BU_EV_REL_" || kw == "BU_BO_REL_" ||
               kw == "CAT_DEF_" || kw == "CAT_" || kw == "FILTER" || kw == "SGTYPE_VAL_" || kw == "SIGTYPE_VALTYPE_" ||
               kw == "NS_DESC_" || kw == "ENVVAR_DATA") {
      if (kw == "SG_MUL_VAL_") c.fail("SG_MUL_VAL_: extended multiplexing is not supported");
      c.skip_statement();
    } else {
      c.fail("unknown keyword '" + kw + "'");
    }
  }
  dbc.messages_ = std::move(b.messages);
  for (std::size_t i = 0; i < dbc.messages_.size(); ++i) {
    const auto& m = dbc.messages_[i];
    dbc.by_key_[(std::uint64_t(m.extended) << 32) | m.id] = i;
  }
  return dbc;
}

Dbc Dbc::load(const std::string& path) { return parse(core::read_text_file(path, 64 << 20, "the 64 MiB a DBC file may hold"), path); }

}  // namespace sleipnir::drivers
