#include "sleipnir/sim/fault_injection.hpp"

namespace sleipnir::sim {

void schedule_receiver_faults(const FaultSchedule& schedule, GpsEmulator& receiver) {
  for (const auto& f : schedule.faults()) {
    if (f.type == FaultType::kGpsNoFix) receiver.force_no_fix(f.at_s, f.end_s());
  }
}

bool apply_camera_fault(CameraFault fault, StereoFrame& frame, StereoFrame& held) {
  switch (fault) {
    case CameraFault::kDropped: return false;
    case CameraFault::kFrozen:
      if (!held.left.empty()) {
        frame.left = held.left;  // the very same pixels again
        frame.right = held.right;
        frame.frame = held.frame;
      }
      break;
    case CameraFault::kBlack:
      frame.left = cv::Mat::zeros(frame.left.size(), frame.left.type());
      frame.right = cv::Mat::zeros(frame.right.size(), frame.right.type());
      if (!frame.frame.empty()) frame.frame = cv::Mat::zeros(frame.frame.size(), frame.frame.type());
      break;
    case CameraFault::kNone: break;
  }
  held.left = frame.left;
  held.right = frame.right;
  held.frame = frame.frame;
  return true;
}

FaultTiming fault_timing(double control_rate_hz, const GpsEmulatorOptions& gps, const ActuatorEcuOptions& ecu,
                         const control::AutopilotOptions& autopilot) {
  FaultTiming t;
  t.control_period_s = 1.0 / control_rate_hz;
  t.gps_period_s = 1.0 / gps.rate_hz;
  t.estop_period_s = 0.1;  // the e-stop receiver reports at 10 Hz (config/atv.dbc)
  t.ecu_feedback_period_s = ecu.feedback_period_s;
  t.gps_jump_margin_m = autopilot.localization.jump_margin_m;
  t.camera_watched = autopilot.perception != control::Perception::kNone && autopilot.supervisor.watch_camera;
  return t;
}

}  // namespace sleipnir::sim
