#pragma once
// The picture of a run's faults over time: the vehicle's speed, each fault's window (or instant)
// with its name, the first stop command (a triangle), the moment it stood (a dot) and the stop
// deadline (a tick), above a strip of the safety supervisor's states. A trial's injected faults
// (eval/trial_report.hpp) and a vehicle's own run both draw it from plain data.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/control/supervisor.hpp"

namespace sleipnir::report {

/// What a fault's window is drawn in: the input it hit.
enum class FaultInput : std::uint8_t { kGps, kCamera, kCan, kEstop };

struct TimelineFault {
  std::string name;              // "gps_dropout@20+5"
  FaultInput input = FaultInput::kGps;
  double at_s = 0.0;
  std::optional<double> end_s;   // empty: an instant (an e-stop message); infinity: no end
  double speed_at_fault_mps = 0.0;
  std::optional<double> stop_deadline_s;       // after at_s, when a stop was due
  std::optional<double> stop_command_after_s;  // after at_s
  std::optional<double> stopped_after_s;       // after at_s
};

struct FaultTimeline {
  double end_s = 0.0;                                  // the run's length
  std::vector<std::pair<double, double>> speed_mps;    // (t_s, speed) samples
  std::vector<TimelineFault> faults;
  std::vector<control::SupervisorEvent> supervisor_log;  // every state change
  std::string caption;
};

/// Renders the plot as a BGR image (width_px wide).
cv::Mat plot_fault_timeline(const FaultTimeline& timeline, int width_px = 1400);

}  // namespace sleipnir::report
