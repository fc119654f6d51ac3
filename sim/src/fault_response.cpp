#include "sleipnir/sim/fault_response.hpp"

#include <cmath>

namespace sleipnir::sim {

namespace {
nlohmann::json optional_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }
}  // namespace

bool FaultResponse::stopped_in_time() const {
  // A microsecond's allowance for the rounding of sums of simulation steps.
  return stop_command_after_s && *stop_command_after_s <= detection_deadline_s + 1e-6 && stopped_after_s &&
         *stopped_after_s <= stop_deadline_s + 1e-6;
}

bool FaultResponse::ok() const {
  if (!injected) return true;
  return (!stop_expected || stopped_in_time()) && recovered() == recovery_expected;
}

nlohmann::json FaultResponse::to_json() const {
  nlohmann::json j;
  j["type"] = to_string(fault.type);
  j["spec"] = fault.to_string();
  j["at_s"] = fault.at_s;
  j["duration_s"] = std::isfinite(fault.duration_s) ? nlohmann::json(fault.duration_s) : nlohmann::json(nullptr);
  if (fault.type == FaultType::kGpsJump || fault.type == FaultType::kCanDelay) j["value"] = fault.value;
  j["injected"] = injected;
  j["speed_at_fault_mps"] = speed_at_fault_mps;
  j["stop_expected"] = stop_expected;
  j["stop_command_after_s"] = optional_json(stop_command_after_s);
  j["detection_deadline_s"] = detection_deadline_s;
  j["stopped_after_s"] = optional_json(stopped_after_s);
  j["stop_deadline_s"] = stop_deadline_s;
  j["stopped_in_time"] = stopped_in_time();
  j["distance_after_fault_m"] = distance_after_fault_m;
  j["recovery_expected"] = recovery_expected;
  j["recovered"] = recovered();
  j["recovered_after_s"] = optional_json(recovered_after_s);
  j["ok"] = ok();
  return j;
}

FaultResponseMonitor::FaultResponseMonitor(const FaultSchedule& schedule, const control::SupervisorOptions& supervisor,
                                           FaultTiming timing)
    : supervisor_(supervisor), timing_(timing) {
  const auto& faults = schedule.faults();
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const Fault& f = faults[i];
    FaultResponse r;
    r.fault = f;
    Track tr;
    tr.returns_s = schedule.input_returns_s(i);
    const double cycle = timing_.control_period_s;
    double input_deadline = 0.0;
    switch (f.type) {
      case FaultType::kGpsDropout:
      case FaultType::kGpsNoFix:
        // The watchdog runs from the last fix received; the epoch in flight at the fault (an NMEA
        // epoch completes only when the next one begins) can arrive one period after it.
        input_deadline = supervisor_.gps_deadline_s + timing_.gps_period_s;
        r.stop_expected = f.duration_s > input_deadline + cycle;
        break;
      case FaultType::kGpsJump:
        // The first fix off the track is a jump; if epochs are lost meanwhile, the GPS watchdog
        // stops the vehicle anyway: the guarantee is the GPS deadline.
        input_deadline = supervisor_.gps_deadline_s + timing_.gps_period_s;
        r.stop_expected = std::abs(f.value) > timing_.gps_jump_margin_m && f.duration_s >= timing_.gps_period_s;
        break;
      case FaultType::kCameraFrozen:
      case FaultType::kCameraBlack:
      case FaultType::kCameraDropped:
        input_deadline = supervisor_.camera_deadline_s;
        r.stop_expected = timing_.camera_watched && f.duration_s > input_deadline + cycle;
        break;
      case FaultType::kCanLoss:
        input_deadline = supervisor_.can_deadline_s;
        r.stop_expected = f.duration_s > input_deadline + cycle;
        break;
      case FaultType::kCanDelay:
        input_deadline = supervisor_.can_deadline_s;  // the feedback's gap when the delay begins
        r.stop_expected = f.value > input_deadline + cycle;
        break;
      case FaultType::kEcuFault:
        input_deadline = timing_.ecu_feedback_period_s;
        r.stop_expected = true;
        break;
      case FaultType::kEstopPause:
      case FaultType::kEstopDisable:
        input_deadline = timing_.estop_period_s;
        r.stop_expected = true;
        break;
      case FaultType::kEstopRun:
        r.stop_expected = false;
        break;
    }
    r.detection_deadline_s = input_deadline + cycle;
    bool disabled_first = false;
    for (const auto& g : faults) disabled_first = disabled_first || (g.type == FaultType::kEstopDisable && g.at_s <= tr.returns_s);
    r.recovery_expected = std::isfinite(tr.returns_s) && !disabled_first;
    responses_.push_back(r);
    tracks_.push_back(tr);
  }
}

void FaultResponseMonitor::observe(double t_s, double speed_mps, double distance_m, const control::SupervisorDecision& d) {
  const bool driving = (d.state == control::SupervisorState::kRunning || d.state == control::SupervisorState::kDegraded) &&
                       speed_mps >= timing_.resume_speed_mps;
  for (std::size_t i = 0; i < responses_.size(); ++i) {
    auto& r = responses_[i];
    auto& tr = tracks_[i];
    if (t_s + 1e-9 < r.fault.at_s) continue;
    if (!r.injected) {
      r.injected = true;
      r.speed_at_fault_mps = speed_mps;
      tr.distance_at_fault_m = distance_m;
      r.stop_deadline_s = r.detection_deadline_s + control::stop_duration_limit_s(supervisor_, speed_mps);
      tr.distance_done = r.fault.type == FaultType::kEstopRun;  // RUN asks for no stop
    }
    if (!tr.distance_done) r.distance_after_fault_m = distance_m - tr.distance_at_fault_m;
    if (r.fault.type != FaultType::kEstopRun && !tr.stop_command_s && d.stop_commanded()) {
      tr.stop_command_s = t_s;
      r.stop_command_after_s = t_s - r.fault.at_s;
    }
    if (tr.stop_command_s && !tr.stopped_s && speed_mps <= supervisor_.stopped_speed_mps) {
      tr.stopped_s = t_s;
      r.stopped_after_s = t_s - r.fault.at_s;
      tr.distance_done = true;
    }
    // Driving again after the input returned (and after the stop, where there was one).
    const bool stop_pending = tr.stop_command_s && !tr.stopped_s;
    if (!r.recovered_after_s && driving && !stop_pending) {
      const double from = std::isfinite(tr.returns_s) ? tr.returns_s : r.fault.at_s;
      if (t_s + 1e-9 >= from && (r.recovery_expected || tr.stopped_s)) r.recovered_after_s = t_s - from;
    }
  }
}

}  // namespace sleipnir::sim
