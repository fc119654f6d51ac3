#pragma once
// The safety supervisor: a watchdog on every input of the stack (GPS fixes, camera frames, the
// actuator ECU's CAN feedback, the e-stop receiver), each with its deadline, and the states that
// follow from them:
//
//   running   ─ every input fresh and good
//   degraded  ─ driving slowly: the camera's last good frame is getting old, GPS quality is poor
//               (HDOP, satellites) or localization dead-reckons between fixes
//   stopping  ─ a controlled stop: the speed target ramps down from the speed at entry at the
//               stop deceleration limit; entered when an input misses its deadline, the GPS
//               position jumps, the ECU reports a fault or a driver override, the CAN controller
//               is bus-off, or the e-stop says PAUSE
//   stopped   ─ standing with the brake held; the computer keeps commanding (heartbeat, brake)
//   disabled  ─ e-stop DISABLE (or the ECU disabled): stopped for good
// An operator's stop (request_stop: `sleipnir drive` on Ctrl-C) is a controlled stop that never
// resumes.
//
// From stopping or stopped the supervisor resumes once no stop condition has held for
// `recover_s` (an e-stop RUN after PAUSE, the GPS or camera back, the ECU's fault reset). When the
// only thing left is a latched ECU fault and the vehicle stands, it asks for the ECU's fault
// reset. Every state change is logged with its time and reason. Pure logic: inputs are stamped
// with the clock the caller reads; nothing here reads a clock or does I/O.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/atv_protocol.hpp"

namespace sleipnir::control {

struct SupervisorOptions {
  // watchdog deadlines: an input older than this stops the vehicle
  double gps_deadline_s = 0.5;
  double camera_deadline_s = 0.6;
  double camera_degraded_s = 0.25;
  double can_deadline_s = 0.2;
  double estop_deadline_s = 0.5;
  bool watch_camera = true;
  // GPS quality: worse is degraded
  double gps_max_hdop = 4.0;
  int gps_min_satellites = 5;
  // this many fixes in a row that localization rejected, or a restart, is a position jump; 1 is the
  // safe choice: localization's gate widens with the time since its last accepted fix, so a jump
  // may be rejected once and then accepted
  int gps_jump_rejections = 1;
  double gps_jump_hold_s = 1.0;
  // responses
  double degraded_speed_mps = 1.5;
  double stop_decel_mps2 = 2.0;
  double stopped_speed_mps = 0.1;
  double stop_brake = 0.4;
  double recover_s = 1.0;
  double stop_margin_s = 1.0;
  // camera frame checks (frame_health.hpp)
  double black_mean_max = 10.0;

  static const core::ParamTable<SupervisorOptions>& params();
};

enum class SupervisorState : std::uint8_t { kRunning, kDegraded, kStopping, kStopped, kDisabled };
const char* to_string(SupervisorState s);

/// Why the supervisor is not running (the most severe cause when several hold).
enum class SupervisorCause : std::uint8_t {
  kNone,
  kEstopDisable,
  kEstopPause,
  kEstopTimeout,
  kEcuDisabled,
  kEcuFault,
  kDriverOverride,
  kCanBusOff,
  kCanTimeout,
  kGpsTimeout,
  kGpsJump,
  kCameraTimeout,
  kOperatorStop,
  // degraded only
  kCameraStale,
  kGpsQuality,
  kLocalizationDegraded,
};
const char* to_string(SupervisorCause c);

/// A camera frame's health as the autopilot judged it (frame_health.hpp).
enum class FrameHealth : std::uint8_t { kGood, kFrozen, kBlack };
const char* to_string(FrameHealth h);

/// What one GPS epoch told the supervisor.
struct GpsReport {
  bool has_position = false;    // a 2D/3D fix
  bool rejected = false;        // localization rejected it (it implied an impossible speed)
  bool restarted = false;       // localization restarted at it after rejections in a row
  double hdop = 0.0;            // 0: not reported
  int satellites = -1;          // -1: not reported
};

/// The supervisor's decision for one control cycle.
struct SupervisorDecision {
  SupervisorState state = SupervisorState::kStopped;
  SupervisorCause cause = SupervisorCause::kNone;
  double speed_cap_mps = 0.0;       // the guidance speed may not exceed this (+inf while running)
  bool hold_brake = true;           // stopped/disabled: throttle closed, at least stop_brake applied
  bool request_fault_reset = false; // ask the ECU to clear its latched faults (heartbeat FaultReset)
  /// Stopping or stopped with no stop condition left: seconds until it resumes (NaN otherwise).
  double resume_in_s = std::numeric_limits<double>::quiet_NaN();
  bool stop_commanded() const { return state == SupervisorState::kStopping || state == SupervisorState::kStopped ||
                                       state == SupervisorState::kDisabled; }
};

/// One state change, for the log.
struct SupervisorEvent {
  double t_s = 0.0;
  SupervisorState from = SupervisorState::kStopped, to = SupervisorState::kStopped;
  SupervisorCause cause = SupervisorCause::kNone;
  std::string reason;  // e.g. "no GPS fix for 0.55 s (deadline 0.50 s)"
};

/// The log as JSON: one object (t_s, from, to, cause, reason) per state change.
nlohmann::json to_json(const std::vector<SupervisorEvent>& log);

/// The longest a controlled stop from `speed_mps` may take once its cause is detected: the ramp at
/// the deceleration limit plus the actuators' allowance.
double stop_duration_limit_s(const SupervisorOptions& o, double speed_mps);

class Supervisor {
 public:
  /// Throws core::InputError for options out of range. `camera_present`: the autopilot's
  /// perception uses a camera (its watchdog runs only then, and only with watch_camera).
  explicit Supervisor(SupervisorOptions options = {}, bool camera_present = false);

  void on_gps(double t_s, const GpsReport& report);
  void on_camera_frame(double t_s, FrameHealth health);
  void on_can_feedback(double t_s, const drivers::ActuatorFeedback& feedback);
  void on_estop(double t_s, drivers::EstopState state);
  /// The CAN bus's own view: the controller went bus-off (an error frame with CAN_ERR_BUSOFF) and
  /// has not restarted. Nothing it sends reaches the ECU, so the vehicle stops at once rather than
  /// after the feedback's deadline; `bus` names it in the reason.
  void on_can_bus(bool bus_off, const std::string& bus) {
    can_bus_off_ = bus_off;
    if (bus_off && bus != can_bus_) can_bus_ = bus;
  }
  /// Localization's own view: degraded (dead-reckoning between late fixes, heading not yet
  /// observed) slows the vehicle; `reason` is localization's.
  void on_localization(bool degraded, const std::string& reason) {
    localization_degraded_ = degraded;
    if (degraded && reason != localization_reason_) localization_reason_ = reason;
  }

  /// The operator ends the run: a controlled stop, then stopped for good. `reason` goes in the log.
  void request_stop(const std::string& reason) {
    operator_stop_ = true;
    operator_reason_ = reason;
  }

  /// The decision at now_s with the vehicle's measured speed; logs a state change.
  SupervisorDecision update(double now_s, double speed_mps);

  SupervisorState state() const { return state_; }
  const SupervisorDecision& decision() const { return decision_; }
  /// The last state change's reason ("" before the first).
  const std::string& reason() const { return log_.empty() ? empty_ : log_.back().reason; }
  const std::vector<SupervisorEvent>& log() const { return log_; }
  const SupervisorOptions& options() const { return o_; }
  bool camera_watched() const { return watch_camera_; }

 private:
  struct Condition {
    SupervisorCause cause = SupervisorCause::kNone;
    double age_s = 0.0;  // how long the input has been missing, where that is the cause
  };
  Condition stop_condition(double now_s, bool ignore_ecu_fault) const;
  Condition degraded_condition(double now_s) const;
  std::string describe(const Condition& c) const;
  void enter(SupervisorState next, const Condition& c, double now_s, double speed_mps);

  SupervisorOptions o_;
  bool watch_camera_;
  static inline const std::string empty_;

  // the inputs
  double last_fix_s_ = -std::numeric_limits<double>::infinity();
  double last_jump_s_ = -std::numeric_limits<double>::infinity();
  int rejections_in_a_row_ = 0;
  bool gps_poor_ = false;
  double last_good_frame_s_ = -std::numeric_limits<double>::infinity();
  FrameHealth last_frame_health_ = FrameHealth::kGood;
  double last_feedback_s_ = -std::numeric_limits<double>::infinity();
  drivers::ActuatorFeedback feedback_;
  double last_estop_s_ = -std::numeric_limits<double>::infinity();
  drivers::EstopState estop_ = drivers::EstopState::kPause;
  bool can_bus_off_ = false;
  std::string can_bus_;
  bool disable_seen_ = false;
  bool localization_degraded_ = false;
  std::string localization_reason_;
  bool operator_stop_ = false;
  std::string operator_reason_;

  // the state
  SupervisorState state_ = SupervisorState::kStopped;
  SupervisorDecision decision_;
  double clear_since_s_ = std::numeric_limits<double>::quiet_NaN();  // no stop condition since (NaN: one holds)
  double stop_entry_s_ = 0.0, stop_entry_speed_mps_ = 0.0;
  SupervisorCause logged_cause_ = SupervisorCause::kNone;
  std::vector<SupervisorEvent> log_;
};

}  // namespace sleipnir::control
