#include "sleipnir/eval/trial_report.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "sleipnir/core/files.hpp"
#include "sleipnir/navigation/route_export.hpp"
#include "sleipnir/report/depth_plot.hpp"
#include "sleipnir/report/polar_histogram_plot.hpp"

namespace sleipnir::eval {

std::vector<report::TrackPoint> truth_track(const SiteVisitResult& r) {
  std::vector<report::TrackPoint> track;
  for (const auto& s : r.track) {
    track.push_back({.east_m = s.truth.east_m, .north_m = s.truth.north_m, .speed_mps = s.truth.speed_mps, .inside = s.truth.inside});
  }
  return track;
}

namespace {
report::FaultInput fault_input(sim::FaultType t) {
  switch (t) {
    case sim::FaultType::kGpsDropout:
    case sim::FaultType::kGpsNoFix:
    case sim::FaultType::kGpsJump: return report::FaultInput::kGps;
    case sim::FaultType::kCameraFrozen:
    case sim::FaultType::kCameraBlack:
    case sim::FaultType::kCameraDropped: return report::FaultInput::kCamera;
    case sim::FaultType::kCanLoss:
    case sim::FaultType::kCanDelay:
    case sim::FaultType::kEcuFault: return report::FaultInput::kCan;
    default: return report::FaultInput::kEstop;
  }
}

report::TrackPlotOptions trial_plot_options(const SiteVisitSummary& s, const std::string& title) {
  report::TrackPlotOptions plot;
  plot.title = title;
  for (const auto& o : s.obstacles) {
    if (o.kind == sim::ObstacleKind::kGrass) {  // its rectangle (length along yaw)
      const Eigen::Vector2d along(std::cos(o.yaw_rad), std::sin(o.yaw_rad)), across(-along.y(), along.x());
      const Eigen::Vector2d c(o.east_m, o.north_m), a = 0.5 * o.length_m * along, b = 0.5 * o.width_m * across;
      plot.obstacles.push_back({c, o.radius_m, fmt::format("grass {:.1f} m", o.height_m), {c - a - b, c + a - b, c + a + b, c - a + b}});
      continue;
    }
    plot.obstacles.push_back({{o.east_m, o.north_m}, o.radius_m, o.traversable ? "flat rock" : to_string(o.kind)});
  }
  return plot;
}
}  // namespace

report::FaultTimeline fault_timeline(const SiteVisitResult& r) {
  const auto& s = r.summary;
  report::FaultTimeline t;
  t.end_s = s.route.time_s;
  for (const auto& p : r.track) t.speed_mps.emplace_back(p.truth.t_s, p.truth.speed_mps);
  int ok = 0;
  for (const auto& f : s.faults) {
    ok += f.ok();
    report::TimelineFault tf;
    tf.name = f.fault.to_string();
    tf.input = fault_input(f.fault.type);
    tf.at_s = f.fault.at_s;
    if (!f.fault.is_estop()) tf.end_s = f.fault.end_s();
    if (f.injected) {  // the trial reached it: how the stack answered
      tf.speed_at_fault_mps = f.speed_at_fault_mps;
      if (f.stop_expected) tf.stop_deadline_s = f.stop_deadline_s;
      tf.stop_command_after_s = f.stop_command_after_s;
      tf.stopped_after_s = f.stopped_after_s;
    }
    t.faults.push_back(tf);
  }
  t.supervisor_log = s.supervisor_log;
  t.caption = fmt::format("seed {}: {} fault(s), {} answered as required; {} collision(s); {}", s.seed, s.faults.size(), ok,
                          s.collisions, s.route.stop_reason);
  return t;
}

std::vector<std::string> write_trial_pictures(const std::filesystem::path& dir, const navigation::Corridor& corridor,
                                              const SiteVisitResult& r, bool transposed_camera) {
  std::vector<std::string> written;
  const auto png = [&](const std::string& name, const cv::Mat& picture) {
    report::write_png((dir / name).string(), picture);
    written.push_back(name);
  };
  const auto& s = r.summary;
  const auto seed = s.seed;
  const auto plot = trial_plot_options(
      s, fmt::format("seed {}: {}, {} collision(s), min clearance {:.2f} m, exits {}", seed,
                     s.succeeded() ? "succeeded" : "FAILED", s.collisions, s.min_clearance_m, s.route.corridor_exits));
  png(fmt::format("track_{}.png", seed), report::plot_track(corridor, truth_track(r), plot));
  if (!s.faults.empty()) png(fmt::format("faults_{}.png", seed), report::plot_fault_timeline(fault_timeline(r)));
  if (r.closest.t_s >= 0.0 && !r.closest.disparity.disparity.empty()) {
    png(fmt::format("depth_{}.png", seed), report::depth_picture(r.closest.left, r.closest.disparity, transposed_camera));
    const auto& d = r.closest.decision;
    png(fmt::format("polar_{}.png", seed),
        report::polar_histogram_picture(r.closest.histogram, d ? d->vfh.masked : std::vector<unsigned char>{},
                                        r.closest.pose.yaw_rad, d ? d->heading_rad : 0.0, d.has_value(),
                                        d ? d->target_heading_rad : r.closest.pose.yaw_rad));
  }
  return written;
}

std::vector<std::string> write_trial_report(const std::filesystem::path& out, const navigation::Corridor& corridor,
                                            const navigation::SpeedProfile& profile, const SiteVisitResult& r,
                                            bool transposed) {
  const auto& s = r.summary;
  nlohmann::json summary = s.to_json();
  summary["route"] = corridor.route().source;
  summary["route_length_m"] = corridor.length_m();
  summary["planned_time_s"] = profile.time_s();
  core::write_text(out / "summary.json", summary.dump(2) + "\n");

  const auto plot = trial_plot_options(
      s, fmt::format("{}: {}, {:.1f} m in {:.1f} s, collisions {}, min clearance {:.2f} m, exits {}",
                     std::filesystem::path(corridor.route().source).filename().string(),
                     s.succeeded() ? "succeeded" : "FAILED", s.route.distance_m, s.route.time_s, s.collisions,
                     s.min_clearance_m, s.route.corridor_exits));
  report::write_png((out / "track.png").string(), report::plot_track(corridor, truth_track(r), plot));
  std::vector<std::string> written{"track.png", "summary.json"};
  for (auto& name : write_trial_pictures(out, corridor, r, transposed)) written.push_back(std::move(name));

  navigation::TrackLine line{"driven track", {}, "ff0000"};
  for (const auto& t : r.track) line.points_enu.emplace_back(t.truth.east_m, t.truth.north_m);
  core::write_text(out / "track.kml", navigation::to_kml(corridor, {line}));
  written.emplace_back("track.kml");

  std::string csv =
      "t_s,east_m,north_m,yaw_rad,speed_mps,steering_angle_rad,station_m,lateral_offset_m,boundary_distance_m,inside,"
      "est_east_m,est_north_m,est_yaw_rad,clearance_m,mode,reason\n";
  for (const auto& p : r.track) {
    const auto& t = p.truth;
    csv += fmt::format("{:.3f},{:.3f},{:.3f},{:.4f},{:.3f},{:.4f},{:.2f},{:.3f},{:.3f},{},{:.3f},{:.3f},{:.4f},{:.3f},{},\"{}\"\n",
                       t.t_s, t.east_m, t.north_m, t.yaw_rad, t.speed_mps, t.steering_angle_rad, t.station_m,
                       t.lateral_offset_m, t.boundary_distance_m, int(t.inside), p.est_east_m, p.est_north_m,
                       p.est_yaw_rad, std::isfinite(p.clearance_m) ? p.clearance_m : -1.0, p.mode, core::csv_quoted(p.reason));
  }
  core::write_text(out / "track.csv", csv);
  written.emplace_back("track.csv");
  return written;
}

}  // namespace sleipnir::eval
