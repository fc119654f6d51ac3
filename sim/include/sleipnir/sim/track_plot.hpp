#pragma once
// The picture of a drive: the corridor, its centerline and the driven track (coloured by speed)
// on metre axes, north up. Obstacles, when given, are drawn to scale.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/sim/route_trial.hpp"

namespace sleipnir::sim {

struct PlotCircle {
  Eigen::Vector2d centre_enu_m;
  double radius_m;
  std::string label;
};

struct TrackPlotOptions {
  int max_size_px = 1200;  // longer side of the plotting area
  std::string title;
  std::vector<PlotCircle> obstacles;
  /// Only this station range of the corridor (and the track inside its bounds) is drawn; <0: all.
  double from_station_m = -1.0, to_station_m = -1.0;
};

/// Renders the plot as a BGR image.
cv::Mat plot_track(const navigation::Corridor& corridor, const std::vector<TrackSample>& track,
                   const TrackPlotOptions& options = {});

/// A tick step of 1, 2 or 5 times a power of ten giving about `target_ticks` ticks over `span`.
double nice_tick_step(double span, int target_ticks = 8);

}  // namespace sleipnir::sim
