#include "sleipnir/eval/ecu_drill.hpp"

#include <cmath>

#include "sleipnir/drivers/memory_can_bus.hpp"

namespace sleipnir::eval {

using namespace sleipnir::drivers;
using sim::ActuatorEcu;
using sim::ActuatorEcuOptions;

EcuDrillResult run_ecu_drill(const AtvProtocol& protocol, const ActuatorEcuOptions& options) {
  EcuDrillResult r;
  core::SimClock clock;
  MemoryCanNetwork net(clock);
  auto ecu_node = net.attach("ecu"), computer = net.attach("computer"), estop = net.attach("estop"),
       logger = net.attach("logger");
  ActuatorEcu ecu(protocol, *ecu_node, options);
  AtvCommandEncoder enc(protocol), estop_enc(protocol);

  // The script, in milliseconds.
  struct Step {
    long ms;
    const char* what;
    bool stop;
  };
  const Step script[] = {{1500, "steering command stops", true}, {2300, "commands back + fault reset", false},
                         {3300, "corrupt checksum", true},       {4000, "fault reset", false},
                         {5000, "e-stop PAUSE", true},           {5800, "e-stop RUN", false},
                         {6600, "heartbeat stops", true},        {7200, "heartbeat back + fault reset", false},
                         {8000, "e-stop DISABLE", true}};
  for (const auto& s : script) r.events.push_back(EcuDrillEvent{double(s.ms) * 1e-3, s.what, s.stop});

  bool steering_on = true, heartbeat_on = true;
  long reset_until_ms = -1;  // the heartbeat asks for a fault reset until then
  EstopState estop_state = EstopState::kRun;
  std::size_t next_event = 0;
  CanFrame f;
  for (long ms = 0; ms <= 9000; ++ms) {
    const double t = double(ms) * 1e-3;
    clock.set(t);
    while (next_event < std::size(script) && script[next_event].ms == ms) {
      switch (next_event) {
        case 0: steering_on = false; break;
        case 1: steering_on = true, reset_until_ms = ms + 60; break;
        case 2: {  // one throttle frame with a flipped bit
          enc.encode(ThrottleCommand{0.4}, f);
          f.data[0] ^= 0x04;
          computer->send(f);
          break;
        }
        case 3: reset_until_ms = ms + 60; break;
        case 4: estop_state = EstopState::kPause; break;
        case 5: estop_state = EstopState::kRun; break;
        case 6: heartbeat_on = false; break;
        case 7: heartbeat_on = true, reset_until_ms = ms + 60; break;
        case 8: estop_state = EstopState::kDisable; break;
      }
      ++next_event;
    }
    const double steer = 0.35 * std::sin(2.0 * t);
    const double throttle = 0.4, brake = 0.0;
    if (ms % 20 == 0) {
      if (heartbeat_on) enc.encode(Heartbeat{true, ms < reset_until_ms}, f), computer->send(f);
      if (steering_on) enc.encode(SteeringCommand{steer}, f), computer->send(f);
      enc.encode(ThrottleCommand{throttle}, f), computer->send(f);
      enc.encode(BrakeCommand{brake}, f), computer->send(f);
    }
    if (ms % 100 == 0) estop_enc.encode(EstopStatus{estop_state}, f), estop->send(f);
    ecu.step(t);
    while (logger->receive(f, 0.0) == CanStatus::kOk) r.frames.push_back(f);
    if (ms % 5 == 0) r.samples.push_back({t, steer, throttle, brake, ecu.measured(), ecu.mode()});
    // Event timings: the first step after each stopping event where the ECU is stopping, and
    // where the brake reaches 90 % of its target with the throttle closed.
    for (auto& e : r.events) {
      if (!e.expects_stop || t < e.t_s) continue;
      const bool stopping = ecu.mode() == EcuMode::kFault || ecu.mode() == EcuMode::kPaused || ecu.mode() == EcuMode::kDisabled;
      if (e.detect_s < 0 && stopping) e.detect_s = t - e.t_s;
      const double target = ecu.mode() == EcuMode::kPaused ? options.hold_brake : options.fault_brake;
      if (e.detect_s >= 0 && e.brake90_s < 0 && ecu.measured().brake >= 0.9 * target && ecu.measured().throttle <= 0.02) {
        e.brake90_s = t - e.t_s;
      }
    }
  }
  return r;
}

report::ActuatorTrace drill_trace(const EcuDrillResult& d) {
  report::ActuatorTrace t;
  t.title = "ATV actuator ECU fail-safe drill";
  for (const auto& s : d.samples) {
    t.samples.push_back({s.t_s, s.steering_cmd_rad, s.throttle_cmd, s.brake_cmd, s.measured.steering_angle_rad,
                         s.measured.throttle, s.measured.brake, s.mode});
  }
  for (const auto& e : d.events) t.events.push_back({e.t_s, e.what, e.expects_stop});
  return t;
}

}  // namespace sleipnir::eval
