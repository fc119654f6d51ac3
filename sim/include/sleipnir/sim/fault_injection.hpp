#pragma once
// The simulator's hooks that put a FaultSchedule into a trial's parts (the trial runner calls
// them; each is one line there): the receiver's no-fix spells, what the camera delivers, and the
// periods the response deadlines are measured with. The e-stop state, the GPS jump and dropout,
// the CAN impairment and the ECU fault are read straight from the schedule (faults.hpp).

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/sim/actuator_ecu.hpp"
#include "sleipnir/sim/fault_response.hpp"
#include "sleipnir/sim/faults.hpp"
#include "sleipnir/sim/gps_emulator.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"

namespace sleipnir::sim {

/// Schedules the receiver's no-fix spells (gps_no_fix faults).
void schedule_receiver_faults(const FaultSchedule& schedule, GpsEmulator& receiver);

/// Applies the camera's fault to a freshly rendered `frame`: frozen repeats `held` (the last frame
/// delivered), black darkens both views, dropped delivers nothing. Returns whether a frame is
/// delivered; `held` becomes the frame delivered.
bool apply_camera_fault(CameraFault fault, StereoFrame& frame, StereoFrame& held);

/// The input periods of a site-visit trial, for the response deadlines.
FaultTiming fault_timing(double control_rate_hz, const GpsEmulatorOptions& gps, const ActuatorEcuOptions& ecu,
                         const control::AutopilotOptions& autopilot);

}  // namespace sleipnir::sim
