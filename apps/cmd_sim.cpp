// `sleipnir sim`: closed-loop simulation. With no arguments, the site-visit course on the shipped
// configuration. Writes a report directory (summary.json, track.png, track.kml, track.csv).

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/navigation/route_export.hpp"
#include "sleipnir/navigation/route_section.hpp"
#include "sleipnir/sim/track_plot.hpp"
#include "stack_config.hpp"

namespace sleipnir::apps {

namespace {

struct SimArgs {
  std::string route = "routes/site_visit.rddf";
  std::string config;
  std::string out;
  double from_station_m = 0.0;
  double distance_m = -1.0;
  bool json = false;
  bool quiet = false;
};

std::string fresh_out_dir() {
  // Naming the report folder is the one place the program reads the wall clock.
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "sim-%Y%m%d-%H%M%S", &tm);
  std::string dir = buf;
  for (int k = 2; std::filesystem::exists(dir); ++k) dir = fmt::format("{}-{}", buf, k);
  return dir;
}

class ProgressBar {
 public:
  explicit ProgressBar(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}
  void operator()(double fraction, double t_s) {
    if (quiet_) return;
    const int pct = int(fraction * 100.0 + 0.5);
    if (tty_) {
      const int filled = pct * 40 / 100;
      std::fprintf(stderr, "\r[%s%s] %3d%%  t = %6.1f s", std::string(filled, '#').c_str(),
                   std::string(40 - filled, ' ').c_str(), pct, t_s);
      if (pct >= 100) std::fprintf(stderr, "\n");
    } else if (pct >= next_) {
      std::fprintf(stderr, "progress %3d%%  t = %.1f s\n", pct, t_s);
      next_ = pct / 10 * 10 + 10;
    }
    std::fflush(stderr);
  }

 private:
  bool quiet_, tty_;
  int next_ = 0;
};

void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  if (!out) throw core::InputError(p.string(), "", "cannot write file");
  out << text;
}

void run_sim(const SimArgs& a) {
  const auto route_path = core::resolve_project_file(a.route).string();
  navigation::Corridor full(navigation::load_rddf(route_path));
  const bool section = a.from_station_m > 0.0 || a.distance_m >= 0.0;
  navigation::Corridor corridor = section
      ? navigation::Corridor(navigation::route_section(full, a.from_station_m,
                                                       a.distance_m >= 0.0 ? a.distance_m : full.length_m()))
      : std::move(full);
  const auto cfg = StackConfig::from(load_config(a.config));
  const navigation::SpeedProfile profile(corridor, cfg.speed_profile);

  const std::filesystem::path out = a.out.empty() ? fresh_out_dir() : a.out;
  std::filesystem::create_directories(out);
  if (!a.quiet) {
    std::cerr << fmt::format("sim: {} ({} waypoints, {:.1f} m), report in {}/\n", corridor.route().source,
                             corridor.route().waypoints.size(), corridor.length_m(), out.string());
  }
  ProgressBar bar(a.quiet);
  const auto result = sim::run_route_trial(corridor, profile, cfg.follower, cfg.vehicle, cfg.trial,
                                           [&](double f, double t) { bar(f, t); });
  const auto& s = result.summary;

  nlohmann::json summary = s.to_json();
  summary["route"] = corridor.route().source;
  summary["route_length_m"] = corridor.length_m();
  summary["planned_time_s"] = profile.time_s();
  write_text(out / "summary.json", summary.dump(2) + "\n");

  sim::TrackPlotOptions plot;
  plot.title = fmt::format("{}: {}, {:.1f} m in {:.1f} s, max |offset| {:.2f} m, exits {}",
                           std::filesystem::path(corridor.route().source).filename().string(),
                           s.completed ? "completed" : "NOT completed", s.distance_m, s.time_s,
                           s.max_abs_lateral_offset_m, s.corridor_exits);
  cv::imwrite((out / "track.png").string(), sim::plot_track(corridor, result.track, plot));

  navigation::TrackLine line{"driven track", {}, "ff0000"};
  for (const auto& t : result.track) line.points_enu.emplace_back(t.east_m, t.north_m);
  write_text(out / "track.kml", navigation::to_kml(corridor, {line}));

  std::string csv = "t_s,east_m,north_m,yaw_rad,speed_mps,steering_angle_rad,station_m,lateral_offset_m,boundary_distance_m,inside\n";
  for (const auto& t : result.track) {
    csv += fmt::format("{:.3f},{:.3f},{:.3f},{:.4f},{:.3f},{:.4f},{:.2f},{:.3f},{:.3f},{}\n", t.t_s, t.east_m, t.north_m,
                       t.yaw_rad, t.speed_mps, t.steering_angle_rad, t.station_m, t.lateral_offset_m,
                       t.boundary_distance_m, int(t.inside));
  }
  write_text(out / "track.csv", csv);

  if (a.json) {
    std::cout << summary.dump() << "\n";
  } else {
    std::cout << fmt::format("{} in {:.1f} s: {:.1f} m at {:.2f} m/s mean; max |lateral offset| {:.2f} m; "
                             "min boundary distance {:.2f} m; corridor exits {}\n",
                             s.completed ? "completed" : "NOT completed (" + s.stop_reason + ")", s.time_s, s.distance_m,
                             s.mean_speed_mps, s.max_abs_lateral_offset_m, s.min_boundary_distance_m, s.corridor_exits)
              << fmt::format("report: {}/summary.json, track.png, track.kml, track.csv\n", out.string());
  }
  exit_code = s.completed && s.corridor_exits == 0 ? 0 : 3;
}

}  // namespace

void register_sim(CLI::App& app) {
  static SimArgs args;
  auto* sim = app.add_subcommand("sim", "Closed-loop simulation (default: the site-visit course)");
  sim->add_option("--route", args.route, "RDDF route to drive")->capture_default_str();
  sim->add_option("--from-station", args.from_station_m, "start this far along the route (m)")->check(CLI::NonNegativeNumber);
  sim->add_option("--distance", args.distance_m, "drive this far from the start station (m)")->check(CLI::PositiveNumber);
  sim->add_option("--out", args.out, "report directory (default: a fresh sim-DATE-TIME folder)");
  sim->add_option("--config", args.config, "configuration file (default config/sleipnir.yaml)");
  sim->add_flag("--json", args.json, "print the summary as one JSON object");
  sim->add_flag("--quiet", args.quiet, "no progress output");
  sim->callback([] { run_sim(args); });
}

}  // namespace sleipnir::apps
