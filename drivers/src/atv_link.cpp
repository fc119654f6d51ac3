#include "sleipnir/drivers/atv_link.hpp"

namespace sleipnir::drivers {

AtvSendStatus AtvLink::send_cycle(const Heartbeat& hb, const SteeringCommand& steering, const ThrottleCommand& throttle,
                                  const BrakeCommand& brake) {
  // Encode everything before sending anything.
  CanFrame frames[4];
  const AtvMessage messages[4] = {hb, steering, throttle, brake};
  for (int i = 0; i < 4; ++i) {
    // Encode with the counter it will carry, but only advance counters once all four are good.
    const DbcStatus st = protocol_.encode(messages[i], 0, frames[i]);
    if (!st) return AtvSendStatus{st, CanStatus::kOk};
  }
  AtvSendStatus out;
  for (int i = 0; i < 4; ++i) {
    encoder_.encode(messages[i], frames[i]);
    const CanStatus s = bus_.send(frames[i]);
    if (s != CanStatus::kOk) {
      out.bus = s;
      return out;
    }
  }
  return out;
}

void AtvLink::poll() {
  CanFrame f;
  while (bus_.receive(f, 0.0) == CanStatus::kOk) {
    if (f.error) {
      ++counters_.error_frames;
      continue;
    }
    const AtvDecoded d = protocol_.decode(f);
    switch (d.status) {
      case AtvStatus::kUnknownMessage: ++counters_.other_ids; continue;
      case AtvStatus::kWrongLength: ++counters_.wrong_length; continue;
      case AtvStatus::kBadChecksum: ++counters_.bad_checksum; continue;
      case AtvStatus::kOutOfRange: ++counters_.out_of_range; continue;
      case AtvStatus::kOk: break;
    }
    if (const auto* fb = std::get_if<ActuatorFeedback>(&d.message)) {
      if (d.counter && !feedback_counter_.accept(*d.counter)) ++counters_.bad_counter;
      feedback_ = Stamped<ActuatorFeedback>{*fb, f.timestamp_s};
    } else if (const auto* w = std::get_if<WheelSpeed>(&d.message)) {
      wheel_speed_ = Stamped<WheelSpeed>{*w, f.timestamp_s};
    } else if (const auto* e = std::get_if<EstopStatus>(&d.message)) {
      if (d.counter && !estop_counter_.accept(*d.counter)) ++counters_.bad_counter;
      estop_ = Stamped<EstopStatus>{*e, f.timestamp_s};
    } else {
      ++counters_.other_ids;  // another computer's commands: not ours to read
    }
  }
}

}  // namespace sleipnir::drivers
