#pragma once
// The fail-safe drill: a scripted lock-step run of the computer, the e-stop receiver and the
// emulated actuator ECU on the in-memory bus, that goes through each fail-safe case in turn
// (stale command, corrupt checksum, PAUSE/RUN, missing heartbeat, DISABLE) and records what the
// actuators did, every CAN frame, and the time from each fault to the brake. For people:
// `sleipnir can drill` draws it (drill_trace, report/actuator_plot.hpp) and writes the frames as
// a candump log.

#include <string>
#include <vector>

#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/report/actuator_plot.hpp"
#include "sleipnir/sim/actuator_ecu.hpp"

namespace sleipnir::eval {

struct EcuDrillSample {
  double t_s = 0.0;
  double steering_cmd_rad = 0.0, throttle_cmd = 0.0, brake_cmd = 0.0;  // what the computer asked
  sim::ActuatorPositions measured;
  drivers::EcuMode mode = drivers::EcuMode::kStandby;
};

struct EcuDrillEvent {
  double t_s = 0.0;         // when the drill broke (or restored) a rule
  std::string what;         // "steering command stops", "PAUSE", ...
  bool expects_stop = false;
  double detect_s = -1.0;   // fault bit or mode change seen, seconds after t_s (-1: never)
  double brake90_s = -1.0;  // brake at 90 % of its target and throttle closed, seconds after t_s
};

struct EcuDrillResult {
  std::vector<EcuDrillSample> samples;  // every 5 ms
  std::vector<EcuDrillEvent> events;
  std::vector<drivers::CanFrame> frames;  // every frame on the bus, stamped on the drill's clock
};

/// Runs the drill (about 9 simulated seconds at 1 kHz).
EcuDrillResult run_ecu_drill(const drivers::AtvProtocol& protocol, const sim::ActuatorEcuOptions& options = {});

/// The drill as the actuator plot draws it (steering, throttle and brake, commanded and measured,
/// over the ECU's mode, each event a labelled line).
report::ActuatorTrace drill_trace(const EcuDrillResult& drill);

}  // namespace sleipnir::eval
