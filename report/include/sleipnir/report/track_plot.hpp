#pragma once
// The picture of a drive: the driven track on metre axes, north up, over the route corridor and
// its centreline when there is one. A track is coloured by speed (with a colour bar), or point by
// point (a GPS capture's fixes by their mode). Obstacles are drawn to scale with a ring and label.
// Every command that draws a track (sim, replay, drive, gps decode) draws it here.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sleipnir/navigation/corridor.hpp"

namespace sleipnir::report {

/// One point of a track in the corridor's ENU frame (or any local ENU plane without one).
struct TrackPoint {
  double east_m = 0.0, north_m = 0.0;
  double speed_mps = 0.0;            // colours the line unless `colour` is set
  bool inside = true;                // inside the corridor: leaving it is marked with a red cross
  std::optional<cv::Scalar> colour{};  // a dot of this colour (BGR) instead of the speed colouring
  bool joined = true;                // a line from the previous point
};

struct PlotCircle {
  Eigen::Vector2d centre_enu_m;
  double radius_m;
  std::string label;
  // An area rather than a solid (a band of grass): drawn as this outline, tinted, the track
  // still visible through it; the circle is then not drawn.
  std::vector<Eigen::Vector2d> outline_enu_m{};
};

struct TrackPlotOptions {
  int max_size_px = 1200;  // longer side of the plotting area
  std::string title;
  std::string subtitle;    // a second, smaller line (a legend)
  std::vector<PlotCircle> obstacles;
  /// Only this station range of the corridor (and the track inside its bounds) is drawn; <0: all.
  double from_station_m = -1.0, to_station_m = -1.0;
};

/// Renders the plot as a BGR image; `corridor` may be null (a track alone).
cv::Mat plot_track(const navigation::Corridor* corridor, const std::vector<TrackPoint>& track,
                   const TrackPlotOptions& options = {});
inline cv::Mat plot_track(const navigation::Corridor& corridor, const std::vector<TrackPoint>& track,
                          const TrackPlotOptions& options = {}) {
  return plot_track(&corridor, track, options);
}

/// A tick step of 1, 2 or 5 times a power of ten giving about `target_ticks` ticks over `span`.
double nice_tick_step(double span, int target_ticks = 8);

/// Writes `image` as a PNG (or the format of the path's extension) at `path`; throws
/// core::IoError naming the file when any byte of it cannot be written.
void write_png(const std::string& path, const cv::Mat& image);

}  // namespace sleipnir::report
