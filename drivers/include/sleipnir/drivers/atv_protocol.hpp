#pragma once
// The ATV's drive-by-wire protocol: typed messages on top of config/atv.dbc. Every name, id,
// bit position, scale and range comes from the DBC; this layer maps them to SI-unit structs and
// adds the integrity checks the DBC describes in words (rolling counter, checksum).
//
// Integrity (the DBC's CM_): the counter counts 0..15 and wraps, one step per message; the
// checksum is 255 minus the low byte of the sum of the identifier's bytes (2 for an 11-bit id,
// 4 for a 29-bit id) and every other payload byte.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <variant>

#include "sleipnir/drivers/can_frame.hpp"
#include "sleipnir/drivers/dbc.hpp"

namespace sleipnir::drivers {

/// The Grand Challenge e-stop receiver's states.
enum class EstopState : std::uint8_t { kDisable = 0, kPause = 1, kRun = 2 };
/// The actuator ECU's mode as it reports it.
enum class EcuMode : std::uint8_t { kStandby = 0, kActive = 1, kFault = 2, kPaused = 3, kDisabled = 4 };

const char* to_string(EstopState s);
const char* to_string(EcuMode m);

/// Latched fault bits the ECU reports in ActuatorFeedback.
struct EcuFaults {
  bool command_timeout = false;    // a steering/throttle/brake command older than its timeout
  bool heartbeat_timeout = false;  // the computer's heartbeat went missing
  bool counter = false;            // a command's rolling counter skipped or repeated
  bool checksum = false;           // a command's checksum did not match
  bool estop_timeout = false;      // the e-stop receiver went quiet
  bool command_range = false;      // a command outside its DBC range
  bool any() const { return command_timeout || heartbeat_timeout || counter || checksum || estop_timeout || command_range; }
  bool operator==(const EcuFaults&) const = default;
};

struct SteeringCommand {
  double angle_rad = 0.0;  // front wheel angle, positive left
};
struct ThrottleCommand {
  double throttle = 0.0;  // fraction of full travel, 0..1
};
struct BrakeCommand {
  double brake = 0.0;  // fraction of full brake force, 0..1
};
struct Heartbeat {
  bool autonomy_request = false;  // the computer asks to drive
  bool fault_reset = false;       // clear latched faults once every input is valid again
};
struct ActuatorFeedback {
  double steering_angle_rad = 0.0;
  double throttle = 0.0;
  double brake = 0.0;
  EcuFaults faults;
  bool driver_override = false;
  EcuMode mode = EcuMode::kStandby;
};
struct WheelSpeed {
  double front_left_mps = 0.0, front_right_mps = 0.0, rear_left_mps = 0.0, rear_right_mps = 0.0;
};
struct EstopStatus {
  EstopState state = EstopState::kDisable;
};

using AtvMessage =
    std::variant<SteeringCommand, ThrottleCommand, BrakeCommand, Heartbeat, ActuatorFeedback, WheelSpeed, EstopStatus>;

/// The checksum law above: the byte to put at `checksum_byte` of `payload`.
std::uint8_t atv_checksum(std::uint32_t id, bool extended, std::span<const std::uint8_t> payload, int checksum_byte);

/// A receiver's rolling-counter check: each counter must be the previous one plus one (mod 16).
/// The first counter after construction or reset() is taken as it comes.
class RollingCounterCheck {
 public:
  /// True when `counter` follows the last one; either way the check follows `counter` from now on.
  bool accept(std::uint8_t counter) {
    const bool ok = !last_ || counter == std::uint8_t((*last_ + 1) & 0x0F);
    last_ = std::uint8_t(counter & 0x0F);
    return ok;
  }
  void reset() { last_.reset(); }

 private:
  std::optional<std::uint8_t> last_;
};

enum class AtvStatus {
  kOk,
  kUnknownMessage,  // not one of the ATV messages (other ids share the bus)
  kWrongLength,
  kBadChecksum,
  kOutOfRange,     // a value outside the signal's DBC range
};

const char* to_string(AtvStatus s);

struct AtvDecoded {
  AtvStatus status = AtvStatus::kUnknownMessage;
  AtvMessage message;
  std::optional<std::uint8_t> counter;  // for messages that carry one
};

class AtvProtocol {
 public:
  /// Resolves every ATV message and signal in `dbc`; throws core::InputError naming the DBC and
  /// what is missing or laid out wrongly (a checksum must be a whole byte).
  explicit AtvProtocol(Dbc dbc);
  /// Loads config/atv.dbc (or `path`).
  static AtvProtocol load(const std::string& path = "");

  const Dbc& dbc() const { return dbc_; }

  /// Encodes with the given rolling counter (ignored by messages without one) and fills the
  /// checksum. A value outside its DBC range is refused, naming the signal.
  DbcStatus encode(const AtvMessage& msg, std::uint8_t counter, CanFrame& out) const;
  /// Decodes an ATV frame and checks its checksum and ranges.
  AtvDecoded decode(const CanFrame& f) const;

  /// The DBC message a typed message travels in.
  const DbcMessage& message_of(const AtvMessage& msg) const;

 private:
  struct Layout {
    const DbcMessage* message = nullptr;
    std::array<int, 16> signal{};  // indices into message->signals, in the order of the struct's fields
    int counter = -1;              // signal index of the rolling counter, or -1
    int checksum = -1;             // signal index of the checksum, or -1
    int checksum_byte = -1;
  };
  Layout resolve(const char* message, std::initializer_list<const char*> fields, const char* counter,
                 const char* checksum) const;
  const Layout& layout_of(std::size_t variant_index) const { return layouts_[variant_index]; }

  Dbc dbc_;
  std::array<Layout, std::variant_size_v<AtvMessage>> layouts_;
};

/// The computer's side of the protocol: one rolling counter per message it sends.
class AtvCommandEncoder {
 public:
  explicit AtvCommandEncoder(const AtvProtocol& protocol) : protocol_(protocol) {}
  /// Encodes `msg` with its message's next counter value; the counter advances only on success.
  DbcStatus encode(const AtvMessage& msg, CanFrame& out);

 private:
  const AtvProtocol& protocol_;
  std::array<std::uint8_t, std::variant_size_v<AtvMessage>> counters_{};
};

}  // namespace sleipnir::drivers
