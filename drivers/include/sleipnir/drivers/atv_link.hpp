#pragma once
// The computer's end of the ATV protocol on a bus: each control cycle sends the heartbeat and the
// steering, throttle and brake commands (counters and checksums filled), and poll() keeps the
// latest actuator feedback, wheel speeds and e-stop state with the time each arrived. Frames that
// fail their checksum, counter or range are counted and ignored. No exceptions, no allocation.

#include <cstdint>
#include <optional>

#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/drivers/can_bus.hpp"

namespace sleipnir::drivers {

template <class T>
struct Stamped {
  T value{};
  double time_s = 0.0;  // the bus clock's receive time
};

/// Why a control cycle did not fully go out.
struct AtvSendStatus {
  DbcStatus encode;                  // a command the DBC refused (out of range), naming the signal
  CanStatus bus = CanStatus::kOk;     // the first bus failure
  explicit operator bool() const { return bool(encode) && bus == CanStatus::kOk; }
};

struct AtvLinkCounters {
  std::uint64_t bad_checksum = 0;
  std::uint64_t bad_counter = 0;
  std::uint64_t out_of_range = 0;
  std::uint64_t wrong_length = 0;
  std::uint64_t other_ids = 0;  // frames that are not ATV messages
  std::uint64_t error_frames = 0;
};

class AtvLink {
 public:
  AtvLink(const AtvProtocol& protocol, CanBus& bus) : protocol_(protocol), bus_(bus), encoder_(protocol) {}

  /// Sends one control cycle: heartbeat first, then steering, throttle and brake. Stops at the
  /// first refusal, so the ECU never sees a partial cycle with a bad value in it.
  AtvSendStatus send_cycle(const Heartbeat& hb, const SteeringCommand& steering, const ThrottleCommand& throttle,
                           const BrakeCommand& brake);
  /// Reads every frame waiting on the bus.
  void poll();

  const std::optional<Stamped<ActuatorFeedback>>& feedback() const { return feedback_; }
  const std::optional<Stamped<WheelSpeed>>& wheel_speed() const { return wheel_speed_; }
  const std::optional<Stamped<EstopStatus>>& estop() const { return estop_; }
  const AtvLinkCounters& counters() const { return counters_; }

 private:
  const AtvProtocol& protocol_;
  CanBus& bus_;
  AtvCommandEncoder encoder_;
  RollingCounterCheck feedback_counter_, estop_counter_;
  std::optional<Stamped<ActuatorFeedback>> feedback_;
  std::optional<Stamped<WheelSpeed>> wheel_speed_;
  std::optional<Stamped<EstopStatus>> estop_;
  AtvLinkCounters counters_;
};

}  // namespace sleipnir::drivers
