#pragma once
// Injected faults for simulated trials: what goes wrong with each input of the stack, and when.
// A schedule is written compactly (`sleipnir sim --faults SPEC`) or as a YAML list (`sim.faults`
// in a configuration or scenario file). Compact form, items separated by commas:
//
//   TYPE@AT[+DURATION][:VALUE]      times in seconds of simulated time from the trial's start
//
//   gps_dropout@20+5        no GPS bytes at all for 5 s
//   gps_no_fix@20+5         the receiver reports "no fix" for 5 s
//   gps_jump@20+2:10        the reported position is 10 m north of the truth for 2 s (VALUE: metres, required)
//   camera_frozen@30+3      the camera repeats its last frame for 3 s
//   camera_black@30+3       all-dark frames for 3 s
//   camera_dropped@30+3     no frames for 3 s
//   can_loss@40+2           every CAN frame lost for 2 s (both directions)
//   can_delay@40+2:0.5      every CAN frame sent in those 2 s arrives 0.5 s late (VALUE: seconds, required)
//   ecu_fault@45+1          the actuator ECU has an internal fault for 1 s (it latches until reset)
//   estop_pause@50          the e-stop receiver says PAUSE from 50 s ...
//   estop_run@55            ... and RUN again from 55 s
//   estop_disable@70        DISABLE from 70 s: the vehicle stops for good
//
// Without +DURATION a fault lasts to the end of the trial; e-stop events are instants and take no
// duration. YAML: a list of maps, or of compact strings:
//
//   sim:
//     faults:
//       - {type: gps_dropout, at_s: 20, duration_s: 5}
//       - {type: gps_jump, at_s: 30, duration_s: 2, value: 10}
//       - "estop_pause@50"
//
// Bad specs are refused with core::InputError: "--faults:char 13: unknown fault type 'gps_drop'".

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/drivers/memory_can_bus.hpp"

namespace sleipnir::sim {

enum class FaultType : std::uint8_t {
  kGpsDropout,
  kGpsNoFix,
  kGpsJump,
  kCameraFrozen,
  kCameraBlack,
  kCameraDropped,
  kCanLoss,
  kCanDelay,
  kEcuFault,
  kEstopPause,
  kEstopRun,
  kEstopDisable,
};
const char* to_string(FaultType t);
std::optional<FaultType> fault_type_from_string(std::string_view name);

struct Fault {
  FaultType type = FaultType::kGpsDropout;
  double at_s = 0.0;
  double duration_s = std::numeric_limits<double>::infinity();  // e-stop events: 0
  double value = 0.0;  // gps_jump: metres north; can_delay: seconds; otherwise 0

  double end_s() const { return at_s + duration_s; }
  bool active_at(double t_s) const { return t_s >= at_s && t_s < end_s(); }
  bool is_estop() const {
    return type == FaultType::kEstopPause || type == FaultType::kEstopRun || type == FaultType::kEstopDisable;
  }
  /// The compact form of this fault ("gps_jump@20+2:10").
  std::string to_string() const;
};

/// What the camera delivers at an instant.
enum class CameraFault : std::uint8_t { kNone, kFrozen, kBlack, kDropped };

class FaultSchedule {
 public:
  FaultSchedule() = default;
  /// Faults in time order (an e-stop RUN and PAUSE at the same time keep the given order).
  explicit FaultSchedule(std::vector<Fault> faults);

  /// The compact form; `source` names it in errors ("--faults", a file:line).
  static FaultSchedule parse(std::string_view spec, const std::string& source = "--faults");
  /// A YAML list (of maps or compact strings); errors name `source` and the line.
  static FaultSchedule from_yaml(const YAML::Node& list, const std::string& source);

  const std::vector<Fault>& faults() const { return faults_; }
  bool empty() const { return faults_.empty(); }
  std::string to_string() const;

  // What is in force at t_s (the simulator's hooks).
  bool gps_dropped(double t_s) const;
  double gps_offset_north_m(double t_s) const;
  CameraFault camera_at(double t_s) const;
  drivers::CanImpairment can_at(double t_s) const;
  bool ecu_fault_at(double t_s) const;
  /// RUN, unless a PAUSE without a later RUN, or a DISABLE, came at or before t_s.
  drivers::EstopState estop_at(double t_s) const;
  /// Whether a fault that never ends (no duration, PAUSE without RUN, DISABLE) has begun by t_s.
  bool permanent_fault_by(double t_s) const;
  /// The time the input of faults()[i] returns (its end; a PAUSE: the next RUN); +inf when never.
  double input_returns_s(std::size_t i) const;
  /// Whether some input is impaired at t_s: a fault began at or before it and its input has not
  /// returned (input_returns_s). A RUN is no fault.
  bool fault_in_force(double t_s) const;

 private:
  std::vector<Fault> faults_;
};

}  // namespace sleipnir::sim
