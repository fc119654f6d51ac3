#pragma once
// Steering, throttle and brake over time: what the computer commanded (thin grey) against what
// the actuators did (thick blue), the actuator ECU's mode as the background colour, and events
// as labelled lines (red where a stop was due). `sleipnir can drill` draws its drill with it.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/drivers/atv_protocol.hpp"

namespace sleipnir::report {

struct ActuatorSample {
  double t_s = 0.0;
  double steering_cmd_rad = 0.0, throttle_cmd = 0.0, brake_cmd = 0.0;  // commanded
  double steering_rad = 0.0, throttle = 0.0, brake = 0.0;              // measured
  drivers::EcuMode mode = drivers::EcuMode::kStandby;
};

struct ActuatorEvent {
  double t_s = 0.0;
  std::string what;
  bool expects_stop = false;
};

struct ActuatorTrace {
  std::vector<ActuatorSample> samples;
  std::vector<ActuatorEvent> events;
  std::string title;
};

/// Renders the three panels as a BGR image (width_px wide).
cv::Mat plot_actuator_trace(const ActuatorTrace& trace, int width_px = 1400);

}  // namespace sleipnir::report
