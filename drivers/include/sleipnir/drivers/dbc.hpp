#pragma once
// DBC: the CAN database format (Vector CANdb++) that defines messages, their signals, scaling,
// units and ranges. sleipnir reads config/atv.dbc at start-up; encoding and decoding go through
// it, so the file is the single source of truth for the wire format.
//
// Supported: VERSION, NS_, BS_, BU_, BO_, SG_ (Intel @1 and Motorola @0 byte order, signed and
// unsigned, multiplexor M and multiplexed mN signals), CM_, BA_DEF_, BA_DEF_DEF_, BA_
// (GenMsgCycleTime is kept), VAL_, VAL_TABLE_ and the other sections (skipped). Float signals
// (SIG_VALTYPE_) are refused. Motorola start bits follow Vector's convention: the most
// significant bit, in the sawtooth numbering (bit 7 of byte 0 is 7, bit 0 of byte 1 is 8).

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "sleipnir/drivers/can_frame.hpp"

namespace sleipnir::drivers {

enum class ByteOrder { kLittleEndian /* Intel, @1 */, kBigEndian /* Motorola, @0 */ };

struct DbcSignal {
  std::string name;
  int start_bit = 0;
  int length = 1;  // bits, 1..64
  ByteOrder order = ByteOrder::kLittleEndian;
  bool is_signed = false;
  double factor = 1.0;
  double offset = 0.0;
  double min = 0.0;  // physical range; min == max == 0 means "not given"
  double max = 0.0;
  std::string unit;
  std::vector<std::string> receivers;
  std::string comment;
  std::map<std::int64_t, std::string> value_names;  // VAL_: raw value -> name
  bool is_multiplexor = false;
  std::optional<int> multiplex_value;  // present for a multiplexed signal (mN)

  bool has_range() const { return !(min == 0.0 && max == 0.0); }

  /// The raw integer the bits hold (sign-extended when signed).
  std::int64_t extract_raw(std::span<const std::uint8_t> data) const;
  /// Physical value: raw * factor + offset.
  double decode(std::span<const std::uint8_t> data) const { return double(extract_raw(data)) * factor + offset; }
  /// Writes `raw` into the signal's bits, leaving the others as they are.
  void insert_raw(std::span<std::uint8_t> data, std::int64_t raw) const;
  /// The raw value for a physical one (rounded to the nearest step).
  std::int64_t to_raw(double physical) const;
  /// Smallest and largest raw value the bits can hold.
  std::int64_t raw_min() const;
  std::int64_t raw_max() const;
};

struct DbcMessage {
  std::uint32_t id = 0;  // without DBC's bit 31 (the extended flag is kept separately)
  bool extended = false;
  std::string name;
  int length = 0;  // bytes
  std::string transmitter;
  std::string comment;
  std::optional<int> cycle_time_ms;  // GenMsgCycleTime
  std::vector<DbcSignal> signals;

  /// The signal named `name`, or nullptr.
  const DbcSignal* signal(std::string_view name) const;
  /// Index of the signal named `name`, or -1.
  int signal_index(std::string_view name) const;
};

/// Why an encode or decode did not happen (hot path: no exceptions, no allocation).
enum class DbcCode { kOk, kOutOfRange, kNotRepresentable, kNotFinite, kUnknownSignal, kWrongLength, kUnknownMessage };

struct DbcStatus {
  DbcCode code = DbcCode::kOk;
  const DbcMessage* message = nullptr;
  const DbcSignal* signal = nullptr;  // the offending signal, when there is one
  double value = 0.0;                 // the offending value (physical, or the frame's length)
  explicit operator bool() const { return code == DbcCode::kOk; }
  /// "SteeringAngleCmd = 0.8 rad is out of range [-0.6, 0.6]" and the like.
  std::string message_text() const;
};

/// A signal's value by name, for encoding.
struct DbcValue {
  std::string_view signal;
  double physical = 0.0;
};

class Dbc {
 public:
  /// Parses DBC text; `source` names it in errors. Throws core::InputError ("atv.dbc:17:
  /// signal 'X' needs bits 30..37 but message 'Y' has 4 bytes") on anything it cannot read.
  static Dbc parse(std::string_view text, const std::string& source);
  /// Reads and parses a file.
  static Dbc load(const std::string& path);

  const std::vector<DbcMessage>& messages() const { return messages_; }
  const std::string& version() const { return version_; }
  const std::vector<std::string>& nodes() const { return nodes_; }
  const std::string& source() const { return source_; }

  const DbcMessage* find(std::uint32_t id, bool extended) const;
  const DbcMessage* find(std::string_view name) const;

  /// Encodes every signal of `m` from `values` (a signal not listed takes the physical value 0,
  /// or its minimum when 0 is outside its range) into `out`. Refuses a value outside the
  /// signal's range or its bits, naming the signal.
  static DbcStatus encode(const DbcMessage& m, std::span<const DbcValue> values, CanFrame& out);
  /// As above, with one physical value per signal in the message's order.
  static DbcStatus encode(const DbcMessage& m, std::span<const double> physical, CanFrame& out);
  /// Decodes every signal of `f` into `physical` (resized to the signal count). Multiplexed
  /// signals whose multiplexor does not select them decode as NaN.
  DbcStatus decode(const CanFrame& f, std::vector<double>& physical) const;
  /// As above into a caller's buffer of at least the message's signal count (no allocation);
  /// a buffer too small is refused as unknown_signal.
  DbcStatus decode(const CanFrame& f, std::span<double> physical) const;

 private:
  std::string source_;
  std::string version_;
  std::vector<std::string> nodes_;
  std::vector<DbcMessage> messages_;
  std::unordered_map<std::uint64_t, std::size_t> by_key_;  // (extended << 32 | id) -> index
};

}  // namespace sleipnir::drivers
