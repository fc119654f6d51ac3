#pragma once
// The picture of a trial's faults over time: the vehicle's true speed, each fault's window (or
// instant) with its name, the first stop command (a triangle), the moment it stood (a dot) and
// its deadline (a tick), above a strip of the safety supervisor's states.

#include <opencv2/core.hpp>

#include "sleipnir/sim/site_visit.hpp"

namespace sleipnir::sim {

/// Renders the plot as a BGR image (width_px wide).
cv::Mat plot_fault_response(const SiteVisitResult& result, int width_px = 1400);

}  // namespace sleipnir::sim
