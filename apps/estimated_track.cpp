#include "estimated_track.hpp"

#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "output_files.hpp"
#include "sleipnir/navigation/route_export.hpp"
#include "sleipnir/sim/track_plot.hpp"

namespace sleipnir::apps {

EstimatedTrackSummary write_estimated_track(const std::filesystem::path& out, const navigation::Corridor& corridor,
                                            const std::vector<sim::ReplayCycle>& cycles, const std::string& title,
                                            const std::string& line_name) {
  EstimatedTrackSummary s;
  std::vector<sim::TrackSample> track;
  std::string csv = "t_s,est_east_m,est_north_m,est_yaw_rad,est_speed_mps,station_m,steering_angle_rad,throttle,brake,mode,reason\n";
  bool was_inside = true;
  for (const auto& c : cycles) {
    if (!c.pose) continue;
    const auto q = corridor.query({c.pose->east_m, c.pose->north_m});
    if (!track.empty()) s.distance_m += std::hypot(c.pose->east_m - track.back().east_m, c.pose->north_m - track.back().north_m);
    if (was_inside && !q.inside) ++s.corridor_exits;
    was_inside = q.inside;
    track.push_back({c.command.t_s, c.pose->east_m, c.pose->north_m, c.pose->yaw_rad, c.pose->speed_mps,
                     c.command.steering_angle_rad, q.station_m, q.lateral_offset_m, q.boundary_distance_m, q.inside});
    csv += fmt::format("{:.6f},{:.3f},{:.3f},{:.4f},{:.3f},{:.2f},{:.5f},{:.4f},{:.4f},{},\"{}\"\n", c.command.t_s,
                       c.pose->east_m, c.pose->north_m, c.pose->yaw_rad, c.pose->speed_mps, q.station_m,
                       c.command.steering_angle_rad, c.command.throttle, c.command.brake, c.mode, csv_quoted(c.reason));
  }
  s.final_station_m = track.empty() ? 0.0 : track.back().station_m;
  write_text(out / "track.csv", csv);
  sim::TrackPlotOptions plot;
  plot.title = title;
  cv::imwrite((out / "track.png").string(), sim::plot_track(corridor, track, plot));
  navigation::TrackLine line{line_name, {}, "ff00ff"};
  for (const auto& t : track) line.points_enu.emplace_back(t.east_m, t.north_m);
  write_text(out / "track.kml", navigation::to_kml(corridor, {line}));
  return s;
}

}  // namespace sleipnir::apps
