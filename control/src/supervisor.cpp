#include "sleipnir/control/supervisor.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace sleipnir::control {

const core::ParamTable<SupervisorOptions>& SupervisorOptions::params() {
  using O = SupervisorOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(gps_deadline_s), "s", 0.05, 10.0, "no GPS fix with a position for longer: controlled stop")
          .add(SLEIPNIR_PARAM(camera_deadline_s), "s", 0.05, 10.0,
               "no good camera frame for longer: controlled stop (when perception uses a camera)")
          .add(SLEIPNIR_PARAM(camera_degraded_s), "s", 0.05, 10.0, "no good camera frame for longer: degraded (slow)")
          .add(SLEIPNIR_PARAM(can_deadline_s), "s", 0.02, 5.0, "no ActuatorFeedback from the ECU for longer: controlled stop")
          .add(SLEIPNIR_PARAM(estop_deadline_s), "s", 0.05, 10.0, "no e-stop receiver report for longer: controlled stop")
          .add(SLEIPNIR_PARAM(watch_camera), "watch the camera when the autopilot's perception uses one")
          .add(SLEIPNIR_PARAM(gps_max_hdop), "", 0.5, 50.0, "a higher HDOP is poor GPS quality: degraded")
          .add(SLEIPNIR_PARAM(gps_min_satellites), "", 0, 64, "fewer satellites used is poor GPS quality: degraded")
          .add(SLEIPNIR_PARAM(gps_jump_rejections), "fixes", 1, 100,
               "fixes in a row that localization rejected (or a restart at a fix) that make a GPS position jump; "
               "fewer are an outlier")
          .add(SLEIPNIR_PARAM(gps_jump_hold_s), "s", 0.0, 60.0, "a GPS position jump stops the vehicle this long")
          .add(SLEIPNIR_PARAM(degraded_speed_mps), "m/s", 0.2, 10.0, "speed cap while degraded")
          .add(SLEIPNIR_PARAM(stop_decel_mps2), "m/s^2", 0.2, 8.0, "deceleration limit of the controlled stop's speed ramp")
          .add(SLEIPNIR_PARAM(stopped_speed_mps), "m/s", 0.01, 1.0, "at or below this speed the vehicle stands")
          .add(SLEIPNIR_PARAM(stop_brake), "fraction", 0.0, 1.0, "brake held while stopped or disabled")
          .add(SLEIPNIR_PARAM(recover_s), "s", 0.0, 60.0, "no stop condition for this long before driving resumes")
          .add(SLEIPNIR_PARAM(stop_margin_s), "s", 0.0, 10.0,
               "allowance for actuator lag in the deadline of a controlled stop (speed / decel + margin)")
          .add(SLEIPNIR_PARAM(black_mean_max), "grey levels", 0.0, 255.0,
               "a camera frame whose mean grey level is at most this is black");
  return t;
}

const char* to_string(SupervisorState s) {
  switch (s) {
    case SupervisorState::kRunning: return "running";
    case SupervisorState::kDegraded: return "degraded";
    case SupervisorState::kStopping: return "stopping";
    case SupervisorState::kStopped: return "stopped";
    case SupervisorState::kDisabled: return "disabled";
  }
  return "?";
}

const char* to_string(SupervisorCause c) {
  switch (c) {
    case SupervisorCause::kNone: return "none";
    case SupervisorCause::kEstopDisable: return "estop_disable";
    case SupervisorCause::kEstopPause: return "estop_pause";
    case SupervisorCause::kEstopTimeout: return "estop_timeout";
    case SupervisorCause::kEcuDisabled: return "ecu_disabled";
    case SupervisorCause::kEcuFault: return "ecu_fault";
    case SupervisorCause::kDriverOverride: return "driver_override";
    case SupervisorCause::kCanBusOff: return "can_bus_off";
    case SupervisorCause::kCanTimeout: return "can_timeout";
    case SupervisorCause::kGpsTimeout: return "gps_timeout";
    case SupervisorCause::kGpsJump: return "gps_jump";
    case SupervisorCause::kCameraTimeout: return "camera_timeout";
    case SupervisorCause::kOperatorStop: return "operator_stop";
    case SupervisorCause::kCameraStale: return "camera_stale";
    case SupervisorCause::kGpsQuality: return "gps_quality";
    case SupervisorCause::kLocalizationDegraded: return "localization_degraded";
  }
  return "?";
}

const char* to_string(FrameHealth h) {
  switch (h) {
    case FrameHealth::kGood: return "good";
    case FrameHealth::kFrozen: return "frozen";
    case FrameHealth::kBlack: return "black";
  }
  return "?";
}

double stop_duration_limit_s(const SupervisorOptions& o, double speed_mps) {
  return std::max(speed_mps, 0.0) / o.stop_decel_mps2 + o.stop_margin_s;
}

Supervisor::Supervisor(SupervisorOptions options, bool camera_present)
    : o_(options), watch_camera_(options.watch_camera && camera_present) {
  SupervisorOptions::params().validate(o_, "SupervisorOptions");
  if (o_.camera_degraded_s > o_.camera_deadline_s) {
    throw core::InputError("SupervisorOptions", "",
                           fmt::format("'camera_degraded_s' = {} s must not exceed 'camera_deadline_s' = {} s",
                                       o_.camera_degraded_s, o_.camera_deadline_s));
  }
  decision_.speed_cap_mps = 0.0;
}

void Supervisor::on_gps(double t_s, const GpsReport& r) {
  if (r.rejected || r.restarted) {
    // A lone outlier is localization's to reject; a run of them, or a restart, is the position jumping.
    ++rejections_in_a_row_;
    if (r.restarted || rejections_in_a_row_ >= o_.gps_jump_rejections) last_jump_s_ = t_s;
    if (r.rejected) return;
  } else if (r.has_position) {
    rejections_in_a_row_ = 0;
  }
  if (!r.has_position) return;  // a no-fix epoch refreshes nothing: the watchdog ages
  last_fix_s_ = t_s;
  gps_poor_ = (r.hdop > 0.0 && r.hdop > o_.gps_max_hdop) || (r.satellites >= 0 && r.satellites < o_.gps_min_satellites);
}

void Supervisor::on_camera_frame(double t_s, FrameHealth health) {
  last_frame_health_ = health;
  if (health == FrameHealth::kGood) last_good_frame_s_ = t_s;
}

void Supervisor::on_can_feedback(double t_s, const drivers::ActuatorFeedback& feedback) {
  last_feedback_s_ = t_s;
  feedback_ = feedback;
}

void Supervisor::on_estop(double t_s, drivers::EstopState state) {
  last_estop_s_ = t_s;
  estop_ = state;
  if (state == drivers::EstopState::kDisable) disable_seen_ = true;
}

namespace {
// "Older than the deadline", with a nanosecond's allowance for sums of simulation steps.
bool past(double age_s, double deadline_s) { return age_s > deadline_s + 1e-9; }
bool ecu_faulted(const drivers::ActuatorFeedback& f) { return f.mode == drivers::EcuMode::kFault || f.faults.any(); }
}  // namespace

Supervisor::Condition Supervisor::stop_condition(double now_s, bool ignore_ecu_fault) const {
  using C = SupervisorCause;
  if (operator_stop_) return {C::kOperatorStop, 0.0};
  if (estop_ != drivers::EstopState::kRun && std::isfinite(last_estop_s_)) return {C::kEstopPause, 0.0};
  if (past(now_s - last_estop_s_, o_.estop_deadline_s)) return {C::kEstopTimeout, now_s - last_estop_s_};
  if (can_bus_off_) return {C::kCanBusOff, 0.0};
  if (past(now_s - last_feedback_s_, o_.can_deadline_s)) return {C::kCanTimeout, now_s - last_feedback_s_};
  if (feedback_.driver_override) return {C::kDriverOverride, 0.0};
  if (!ignore_ecu_fault && ecu_faulted(feedback_)) return {C::kEcuFault, 0.0};
  if (past(now_s - last_fix_s_, o_.gps_deadline_s)) return {C::kGpsTimeout, now_s - last_fix_s_};
  if (now_s - last_jump_s_ < o_.gps_jump_hold_s) return {C::kGpsJump, now_s - last_jump_s_};
  if (watch_camera_ && past(now_s - last_good_frame_s_, o_.camera_deadline_s)) {
    return {C::kCameraTimeout, now_s - last_good_frame_s_};
  }
  return {};
}

Supervisor::Condition Supervisor::degraded_condition(double now_s) const {
  using C = SupervisorCause;
  if (watch_camera_ && past(now_s - last_good_frame_s_, o_.camera_degraded_s)) return {C::kCameraStale, now_s - last_good_frame_s_};
  if (gps_poor_) return {C::kGpsQuality, 0.0};
  if (localization_degraded_) return {C::kLocalizationDegraded, 0.0};
  return {};
}

std::string Supervisor::describe(const Condition& c) const {
  using C = SupervisorCause;
  auto missing = [&](const char* what, double deadline) {
    return std::isfinite(c.age_s) ? fmt::format("no {} for {:.2f} s (deadline {:.2f} s)", what, c.age_s, deadline)
                                  : fmt::format("no {} yet", what);
  };
  switch (c.cause) {
    case C::kNone: return "every input fresh";
    case C::kEstopDisable: return "e-stop DISABLE";
    case C::kEstopPause: return "e-stop PAUSE";
    case C::kEstopTimeout: return missing("e-stop report", o_.estop_deadline_s);
    case C::kEcuDisabled: return "the actuator ECU reports DISABLED";
    case C::kEcuFault: {
      const auto& f = feedback_.faults;
      std::string bits;
      auto add = [&](bool on, const char* name) {
        if (on) bits += (bits.empty() ? "" : ", ") + std::string(name);
      };
      add(f.command_timeout, "command timeout");
      add(f.heartbeat_timeout, "heartbeat timeout");
      add(f.counter, "rolling counter");
      add(f.checksum, "checksum");
      add(f.estop_timeout, "e-stop timeout");
      add(f.command_range, "command range");
      return "actuator ECU fault" + (bits.empty() ? std::string(" (mode fault)") : ": " + bits);
    }
    case C::kDriverOverride: return "driver override at the controls";
    case C::kOperatorStop: return "operator stop: " + operator_reason_;
    case C::kCanBusOff: return "CAN controller bus-off (" + can_bus_ + ")";
    case C::kCanTimeout: return missing("ActuatorFeedback on CAN", o_.can_deadline_s);
    case C::kGpsTimeout: return missing("GPS fix", o_.gps_deadline_s);
    case C::kGpsJump: return fmt::format("GPS position jump {:.2f} s ago (hold {:.2f} s)", c.age_s, o_.gps_jump_hold_s);
    case C::kCameraTimeout:
      return missing(fmt::format("good camera frame (last {})", to_string(last_frame_health_)).c_str(), o_.camera_deadline_s);
    case C::kCameraStale:
      return missing(fmt::format("good camera frame (last {})", to_string(last_frame_health_)).c_str(), o_.camera_degraded_s);
    case C::kGpsQuality: return fmt::format("poor GPS quality (HDOP above {} or fewer than {} satellites)", o_.gps_max_hdop,
                                            o_.gps_min_satellites);
    case C::kLocalizationDegraded: return "localization degraded: " + localization_reason_;
  }
  return "?";
}

void Supervisor::enter(SupervisorState next, const Condition& c, double now_s, double speed_mps) {
  if (next == SupervisorState::kStopping && state_ != SupervisorState::kStopping) {
    stop_entry_s_ = now_s;
    stop_entry_speed_mps_ = std::max(speed_mps, 0.0);
    if (state_ == SupervisorState::kDegraded) stop_entry_speed_mps_ = std::min(stop_entry_speed_mps_, o_.degraded_speed_mps);
  }
  if (next == state_ && c.cause == logged_cause_) return;
  std::string reason = describe(c);
  if (c.cause == SupervisorCause::kNone && next == SupervisorState::kStopped) reason = "standing";
  log_.push_back({now_s, state_, next, c.cause, std::move(reason)});
  state_ = next;
  logged_cause_ = c.cause;
}

SupervisorDecision Supervisor::update(double now_s, double speed_mps) {
  using S = SupervisorState;
  const bool stands = speed_mps <= o_.stopped_speed_mps;

  if (disable_seen_ || feedback_.mode == drivers::EcuMode::kDisabled) {
    enter(S::kDisabled, {disable_seen_ ? SupervisorCause::kEstopDisable : SupervisorCause::kEcuDisabled, 0.0}, now_s,
          speed_mps);
  } else {
    const Condition stop = stop_condition(now_s, false);
    if (stop.cause != SupervisorCause::kNone) {
      clear_since_s_ = std::numeric_limits<double>::quiet_NaN();
    } else if (std::isnan(clear_since_s_)) {
      clear_since_s_ = now_s;
    }
    const bool recovered = stop.cause == SupervisorCause::kNone && now_s - clear_since_s_ >= o_.recover_s - 1e-9;
    const Condition degraded = degraded_condition(now_s);
    const S driving = degraded.cause != SupervisorCause::kNone ? S::kDegraded : S::kRunning;

    switch (state_) {
      case S::kRunning:
      case S::kDegraded:
        if (stop.cause != SupervisorCause::kNone) {
          enter(stands ? S::kStopped : S::kStopping, stop, now_s, speed_mps);
        } else {
          enter(driving, degraded, now_s, speed_mps);
        }
        break;
      case S::kStopping:
        if (recovered) {
          enter(driving, degraded, now_s, speed_mps);
        } else if (stands) {
          enter(S::kStopped, stop.cause != SupervisorCause::kNone ? stop : Condition{}, now_s, speed_mps);
        } else if (stop.cause != SupervisorCause::kNone) {
          enter(S::kStopping, stop, now_s, speed_mps);  // logs a change of cause
        }
        break;
      case S::kStopped:
        if (recovered) {
          enter(driving, degraded, now_s, speed_mps);
        } else if (stop.cause != SupervisorCause::kNone) {
          enter(S::kStopped, stop, now_s, speed_mps);
        }
        break;
      case S::kDisabled: break;
    }
  }

  SupervisorDecision d;
  d.state = state_;
  d.cause = logged_cause_;
  switch (state_) {
    case S::kRunning:
      d.speed_cap_mps = std::numeric_limits<double>::infinity();
      d.hold_brake = false;
      break;
    case S::kDegraded:
      d.speed_cap_mps = o_.degraded_speed_mps;
      d.hold_brake = false;
      break;
    case S::kStopping:
      d.speed_cap_mps = std::max(0.0, stop_entry_speed_mps_ - o_.stop_decel_mps2 * (now_s - stop_entry_s_));
      d.hold_brake = false;
      break;
    case S::kStopped:
    case S::kDisabled:
      d.speed_cap_mps = 0.0;
      d.hold_brake = true;
      break;
  }
  if ((state_ == S::kStopping || state_ == S::kStopped) && !std::isnan(clear_since_s_)) {
    d.resume_in_s = std::max(0.0, o_.recover_s - (now_s - clear_since_s_));
  }
  d.request_fault_reset = state_ == S::kStopped && ecu_faulted(feedback_) && stands &&
                          stop_condition(now_s, true).cause == SupervisorCause::kNone;
  decision_ = d;
  return d;
}

nlohmann::json to_json(const std::vector<SupervisorEvent>& log) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& e : log) {
    out.push_back({{"t_s", e.t_s}, {"from", to_string(e.from)}, {"to", to_string(e.to)}, {"cause", to_string(e.cause)},
                   {"reason", e.reason}});
  }
  return out;
}

}  // namespace sleipnir::control
