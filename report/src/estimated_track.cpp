#include "sleipnir/report/estimated_track.hpp"

#include <cmath>

#include <fmt/format.h>

#include "sleipnir/core/files.hpp"
#include "sleipnir/navigation/route_export.hpp"
#include "sleipnir/report/track_plot.hpp"

namespace sleipnir::report {

EstimatedTrackSummary write_estimated_track(const std::filesystem::path& out, const navigation::Corridor& corridor,
                                            const std::vector<control::CycleRecord>& cycles, const std::string& title,
                                            const std::string& line_name) {
  EstimatedTrackSummary s;
  std::vector<TrackPoint> track;
  navigation::TrackLine line{line_name, {}, "ff00ff"};
  std::string csv = "t_s,est_east_m,est_north_m,est_yaw_rad,est_speed_mps,station_m,steering_angle_rad,throttle,brake,mode,reason\n";
  bool was_inside = true;
  for (const auto& c : cycles) {
    if (!c.pose) continue;
    const auto q = corridor.query({c.pose->east_m, c.pose->north_m});
    if (!track.empty()) s.distance_m += std::hypot(c.pose->east_m - track.back().east_m, c.pose->north_m - track.back().north_m);
    if (was_inside && !q.inside) ++s.corridor_exits;
    was_inside = q.inside;
    s.final_station_m = q.station_m;
    track.push_back({.east_m = c.pose->east_m, .north_m = c.pose->north_m, .speed_mps = c.pose->speed_mps, .inside = q.inside});
    line.points_enu.emplace_back(c.pose->east_m, c.pose->north_m);
    csv += fmt::format("{:.6f},{:.3f},{:.3f},{:.4f},{:.3f},{:.2f},{:.5f},{:.4f},{:.4f},{},\"{}\"\n", c.command.t_s,
                       c.pose->east_m, c.pose->north_m, c.pose->yaw_rad, c.pose->speed_mps, q.station_m,
                       c.command.steering_angle_rad, c.command.throttle, c.command.brake, c.mode, core::csv_quoted(c.reason));
  }
  core::write_text(out / "track.csv", csv);
  TrackPlotOptions plot;
  plot.title = title;
  write_png((out / "track.png").string(), plot_track(corridor, track, plot));
  core::write_text(out / "track.kml", navigation::to_kml(corridor, {line}));
  return s;
}

}  // namespace sleipnir::report
