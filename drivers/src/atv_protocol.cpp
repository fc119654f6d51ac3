#include "sleipnir/drivers/atv_protocol.hpp"

#include <cmath>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/paths.hpp"

namespace sleipnir::drivers {

const char* to_string(EstopState s) {
  switch (s) {
    case EstopState::kDisable: return "DISABLE";
    case EstopState::kPause: return "PAUSE";
    case EstopState::kRun: return "RUN";
  }
  return "?";
}

const char* to_string(EcuMode m) {
  switch (m) {
    case EcuMode::kStandby: return "STANDBY";
    case EcuMode::kActive: return "ACTIVE";
    case EcuMode::kFault: return "FAULT";
    case EcuMode::kPaused: return "PAUSED";
    case EcuMode::kDisabled: return "DISABLED";
  }
  return "?";
}

const char* to_string(AtvStatus s) {
  switch (s) {
    case AtvStatus::kOk: return "ok";
    case AtvStatus::kUnknownMessage: return "unknown message";
    case AtvStatus::kWrongLength: return "wrong length";
    case AtvStatus::kBadChecksum: return "bad checksum";
    case AtvStatus::kOutOfRange: return "out of range";
  }
  return "?";
}

std::uint8_t atv_checksum(std::uint32_t id, bool extended, std::span<const std::uint8_t> payload, int checksum_byte) {
  unsigned sum = (id & 0xFF) + ((id >> 8) & 0xFF);
  if (extended) sum += ((id >> 16) & 0xFF) + ((id >> 24) & 0xFF);
  for (std::size_t i = 0; i < payload.size(); ++i) {
    if (int(i) != checksum_byte) sum += payload[i];
  }
  return std::uint8_t(0xFF - (sum & 0xFF));
}

AtvProtocol::Layout AtvProtocol::resolve(const char* message, std::initializer_list<const char*> fields,
                                         const char* counter, const char* checksum) const {
  Layout l;
  l.message = dbc_.find(message);
  if (!l.message) throw core::InputError(dbc_.source(), "", std::string("the ATV protocol needs message '") + message + "'");
  auto index = [&](const char* name) {
    const int i = l.message->signal_index(name);
    if (i < 0) {
      throw core::InputError(dbc_.source(), "", std::string("message '") + message + "' needs signal '" + name + "'");
    }
    return i;
  };
  std::size_t k = 0;
  for (const char* f : fields) l.signal[k++] = index(f);
  if (counter) {
    l.counter = index(counter);
    const auto& s = l.message->signals[std::size_t(l.counter)];
    if (s.length != 4 || s.is_signed || s.factor != 1.0 || s.offset != 0.0) {
      throw core::InputError(dbc_.source(), "", std::string("signal '") + counter + "' must be a 4-bit unsigned counter (1,0)");
    }
  }
  if (checksum) {
    l.checksum = index(checksum);
    const auto& s = l.message->signals[std::size_t(l.checksum)];
    if (s.length != 8 || s.start_bit % 8 != 0 || s.order != ByteOrder::kLittleEndian || s.is_signed || s.factor != 1.0) {
      throw core::InputError(dbc_.source(), "", std::string("signal '") + checksum + "' must be one whole unsigned byte");
    }
    l.checksum_byte = s.start_bit / 8;
  }
  return l;
}

AtvProtocol::AtvProtocol(Dbc dbc) : dbc_(std::move(dbc)) {
  // Order: the alternatives of AtvMessage.
  layouts_[0] = resolve("SteeringCommand", {"SteeringAngleCmd"}, "SteeringCounter", "SteeringChecksum");
  layouts_[1] = resolve("ThrottleCommand", {"ThrottleCmd"}, "ThrottleCounter", "ThrottleChecksum");
  layouts_[2] = resolve("BrakeCommand", {"BrakeCmd"}, "BrakeCounter", "BrakeChecksum");
  layouts_[3] = resolve("Heartbeat", {"AutonomyRequest", "FaultReset"}, "HeartbeatCounter", "HeartbeatChecksum");
  layouts_[4] = resolve("ActuatorFeedback",
                        {"SteeringAngleMeas", "ThrottleMeas", "BrakeMeas", "FaultCommandTimeout", "FaultHeartbeatTimeout",
                         "FaultCounter", "FaultChecksum", "FaultEstopTimeout", "FaultCommandRange", "DriverOverride",
                         "EcuMode"},
                        "FeedbackCounter", "FeedbackChecksum");
  layouts_[5] = resolve("WheelSpeed", {"WheelSpeedFL", "WheelSpeedFR", "WheelSpeedRL", "WheelSpeedRR"}, nullptr, nullptr);
  layouts_[6] = resolve("EstopStatus", {"EstopState"}, "EstopCounter", "EstopChecksum");
}

AtvProtocol AtvProtocol::load(const std::string& path) {
  const std::string p = path.empty() ? core::resolve_project_file("config/atv.dbc").string() : path;
  return AtvProtocol(Dbc::load(p));
}

const DbcMessage& AtvProtocol::message_of(const AtvMessage& msg) const { return *layouts_[msg.index()].message; }

namespace {
constexpr std::size_t kMaxFields = 16;
using Fields = std::array<double, kMaxFields>;

Fields fields_of(const AtvMessage& msg) {
  Fields f{};
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, SteeringCommand>) {
          f[0] = m.angle_rad;
        } else if constexpr (std::is_same_v<T, ThrottleCommand>) {
          f[0] = m.throttle;
        } else if constexpr (std::is_same_v<T, BrakeCommand>) {
          f[0] = m.brake;
        } else if constexpr (std::is_same_v<T, Heartbeat>) {
          f = {double(m.autonomy_request), double(m.fault_reset)};
        } else if constexpr (std::is_same_v<T, ActuatorFeedback>) {
          f = {m.steering_angle_rad,
               m.throttle,
               m.brake,
               double(m.faults.command_timeout),
               double(m.faults.heartbeat_timeout),
               double(m.faults.counter),
               double(m.faults.checksum),
               double(m.faults.estop_timeout),
               double(m.faults.command_range),
               double(m.driver_override),
               double(static_cast<int>(m.mode))};
        } else if constexpr (std::is_same_v<T, WheelSpeed>) {
          f = {m.front_left_mps, m.front_right_mps, m.rear_left_mps, m.rear_right_mps};
        } else if constexpr (std::is_same_v<T, EstopStatus>) {
          f[0] = double(static_cast<int>(m.state));
        }
      },
      msg);
  return f;
}

AtvMessage message_from(std::size_t index, const Fields& f) {
  auto b = [](double v) { return v != 0.0; };
  switch (index) {
    case 0: return SteeringCommand{f[0]};
    case 1: return ThrottleCommand{f[0]};
    case 2: return BrakeCommand{f[0]};
    case 3: return Heartbeat{b(f[0]), b(f[1])};
    case 4: {
      ActuatorFeedback fb;
      fb.steering_angle_rad = f[0];
      fb.throttle = f[1];
      fb.brake = f[2];
      fb.faults = EcuFaults{b(f[3]), b(f[4]), b(f[5]), b(f[6]), b(f[7]), b(f[8])};
      fb.driver_override = b(f[9]);
      fb.mode = static_cast<EcuMode>(int(f[10]));
      return fb;
    }
    case 5: return WheelSpeed{f[0], f[1], f[2], f[3]};
    default: return EstopStatus{static_cast<EstopState>(int(f[0]))};
  }
}

std::size_t field_count(std::size_t index) {
  static constexpr std::size_t counts[] = {1, 1, 1, 2, 11, 4, 1};
  return counts[index];
}
}  // namespace

DbcStatus AtvProtocol::encode(const AtvMessage& msg, std::uint8_t counter, CanFrame& out) const {
  const Layout& l = layouts_[msg.index()];
  const DbcMessage& m = *l.message;
  std::array<double, 64> physical{};
  for (std::size_t i = 0; i < m.signals.size() && i < physical.size(); ++i) {
    const auto& s = m.signals[i];
    physical[i] = (!s.has_range() || (s.min <= 0.0 && s.max >= 0.0)) ? 0.0 : s.min;
  }
  const Fields f = fields_of(msg);
  for (std::size_t k = 0; k < field_count(msg.index()); ++k) physical[std::size_t(l.signal[k])] = f[k];
  if (l.counter >= 0) physical[std::size_t(l.counter)] = double(counter & 0x0F);
  const DbcStatus st = Dbc::encode(m, std::span<const double>(physical.data(), m.signals.size()), out);
  if (!st) return st;
  if (l.checksum_byte >= 0) {
    out.data[std::size_t(l.checksum_byte)] =
        atv_checksum(out.id, out.extended, std::span(out.data.data(), out.dlc), l.checksum_byte);
  }
  return st;
}

AtvDecoded AtvProtocol::decode(const CanFrame& f) const {
  AtvDecoded d;
  if (f.error || f.remote) return d;
  const DbcMessage* m = dbc_.find(f.id, f.extended);
  std::size_t index = layouts_.size();
  for (std::size_t i = 0; i < layouts_.size(); ++i) {
    if (layouts_[i].message == m) index = i;
  }
  if (!m || index == layouts_.size()) return d;
  const Layout& l = layouts_[index];
  if (f.dlc < m->length) {
    d.status = AtvStatus::kWrongLength;
    return d;
  }
  const std::span<const std::uint8_t> data(f.data.data(), std::size_t(m->length));
  std::array<double, 64> physical{};
  dbc_.decode(f, std::span<double>(physical));
  d.status = AtvStatus::kOk;
  Fields fields{};
  for (std::size_t k = 0; k < field_count(index); ++k) {
    const auto& s = m->signals[std::size_t(l.signal[k])];
    fields[k] = physical[std::size_t(l.signal[k])];
    const double slack = std::abs(s.factor) * 0.5;
    if (s.has_range() && (fields[k] < s.min - slack || fields[k] > s.max + slack)) d.status = AtvStatus::kOutOfRange;
  }
  d.message = message_from(index, fields);
  if (l.counter >= 0) d.counter = std::uint8_t(std::llround(physical[std::size_t(l.counter)]));
  if (l.checksum_byte >= 0 && data[std::size_t(l.checksum_byte)] != atv_checksum(f.id, f.extended, data, l.checksum_byte)) {
    d.status = AtvStatus::kBadChecksum;
  }
  return d;
}

DbcStatus AtvCommandEncoder::encode(const AtvMessage& msg, CanFrame& out) {
  std::uint8_t& c = counters_[msg.index()];
  const DbcStatus st = protocol_.encode(msg, c, out);
  if (st) c = std::uint8_t((c + 1) & 0x0F);
  return st;
}

}  // namespace sleipnir::drivers
