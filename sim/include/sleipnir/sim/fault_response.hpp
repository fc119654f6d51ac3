#pragma once
// How the stack answered each injected fault in a trial: the time from the fault to the first
// stop command (the supervisor stopping: its speed target ramping to zero, or the brake held),
// the time and distance until the vehicle stood, whether that was within the deadline, and
// whether it drove on once the input returned (never after an e-stop DISABLE).
//
// The deadlines: a fault is detected within its input's deadline (SupervisorOptions: camera,
// CAN; GPS plus one epoch, the epoch in flight at the fault; a GPS jump is seen in the first fix
// off the track, or the GPS watchdog fires when fixes are lost too) or, for what the stack is
// told outright (an e-stop state, the ECU's fault), within that message's period; plus one
// control cycle. The vehicle must then stand
// within control::stop_duration_limit_s of its speed at the fault.

#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "sleipnir/control/supervisor.hpp"
#include "sleipnir/sim/faults.hpp"

namespace sleipnir::sim {

/// The periods of the inputs in the trial, for the detection deadlines.
struct FaultTiming {
  double control_period_s = 0.05;
  double gps_period_s = 0.1;
  double estop_period_s = 0.1;
  double ecu_feedback_period_s = 0.02;
  double gps_jump_margin_m = 3.0;  // localization accepts shorter jumps as fix noise (no stop expected)
  bool camera_watched = false;     // camera faults matter only when perception uses the camera
  double resume_speed_mps = 0.5;   // driving again: supervisor running or degraded and at least this fast
};

struct FaultResponse {
  Fault fault;
  bool injected = false;              // the trial reached the fault's time
  bool stop_expected = false;         // the fault outlasts its input's deadline
  bool recovery_expected = false;     // the input returns (not after DISABLE, nor a fault without end)
  double speed_at_fault_mps = 0.0;
  double detection_deadline_s = 0.0;  // the stop command must come within this of the fault
  double stop_deadline_s = 0.0;       // ... and the vehicle must stand within this
  std::optional<double> stop_command_after_s;
  std::optional<double> stopped_after_s;
  double distance_after_fault_m = 0.0;  // until the vehicle stood (or the trial ended)
  std::optional<double> recovered_after_s;  // from the input's return to driving again

  bool stopped_in_time() const;
  bool recovered() const { return recovered_after_s.has_value(); }
  /// Stopped in time where a stop was due, and recovered exactly when recovery was expected.
  bool ok() const;
  nlohmann::json to_json() const;
};

/// Watches a trial at the control rate and measures each fault's response.
class FaultResponseMonitor {
 public:
  FaultResponseMonitor(const FaultSchedule& schedule, const control::SupervisorOptions& supervisor, FaultTiming timing);

  /// One control cycle: the true speed, the distance driven since the start, the supervisor's decision.
  void observe(double t_s, double speed_mps, double distance_m, const control::SupervisorDecision& decision);
  const std::vector<FaultResponse>& responses() const { return responses_; }

 private:
  struct Track {
    double distance_at_fault_m = 0.0;
    double returns_s = 0.0;
    std::optional<double> stop_command_s, stopped_s;
    bool distance_done = false;
  };
  control::SupervisorOptions supervisor_;
  FaultTiming timing_;
  std::vector<FaultResponse> responses_;
  std::vector<Track> tracks_;
};

}  // namespace sleipnir::sim
