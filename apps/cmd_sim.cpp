// `sleipnir sim`: the site-visit trial in closed-loop simulation, the whole stack in the loop.
// With no arguments: one trial on the shipped course (routes/site_visit.rddf) with two trash cans
// at seeded random positions, on the shipped configuration. `--trials N --seed S` runs a campaign
// across the cores and writes report.html. Writes a report directory and prints a summary.

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/eval/campaign.hpp"
#include "sleipnir/eval/sim_config.hpp"
#include "sleipnir/eval/trial_report.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/navigation/route_section.hpp"
#include "sleipnir/record/log.hpp"
#include "sleipnir/report/campaign_html.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"

namespace sleipnir::apps {

namespace {

struct SimArgs {
  std::string route = "routes/site_visit.rddf";
  std::string config;
  std::string out;
  double from_station_m = 0.0;
  double distance_m = -1.0;
  int trials = 1;
  int seed = 1;
  int cans = -1;           // -1: the configuration's
  std::string perception;  // "": the configuration's
  std::string faults;      // "": the configuration's sim.faults
  int jobs = 0;            // 0: one per core
  std::string record;      // log directory ("": no log)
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
  void show(double fraction, const std::string& what) {
    if (quiet_) return;
    std::lock_guard lock(mutex_);
    const int pct = std::clamp(int(fraction * 100.0 + 0.5), 0, 100);
    if (tty_) {
      const int filled = pct * 40 / 100;
      std::fprintf(stderr, "\r[%s%s] %3d%%  %s   ", std::string(filled, '#').c_str(), std::string(40 - filled, ' ').c_str(),
                   pct, what.c_str());
      if (pct >= 100) std::fprintf(stderr, "\n");
    } else if (pct >= next_) {
      std::fprintf(stderr, "progress %3d%%  %s\n", pct, what.c_str());
      next_ = pct / 10 * 10 + 10;
    }
    std::fflush(stderr);
  }

 private:
  bool quiet_, tty_;
  int next_ = 0;
  std::mutex mutex_;
};

void run_sim(const SimArgs& a) {
  if (!a.record.empty() && a.trials != 1) {
    throw core::InputError("--record", "", "logs one trial; run it with --trials 1 and the trial's --seed");
  }
  const auto cfg = eval::sim_config(vehicle::load_config_file(a.config));
  const auto route_path = core::resolve_project_file(a.route).string();
  // The route file's text as read: a log keeps it byte for byte, and the section beside it.
  const std::string route_text = navigation::read_rddf_text(route_path, cfg.vehicle.limits.max_route_waypoints);
  navigation::Corridor full(navigation::parse_rddf(route_text, route_path, cfg.vehicle.limits.max_route_waypoints));
  const bool section = a.from_station_m > 0.0 || a.distance_m >= 0.0;
  const double section_distance_m = a.distance_m >= 0.0 ? a.distance_m : full.length_m();
  navigation::Corridor corridor = section
      ? navigation::Corridor(navigation::route_section(full, a.from_station_m, section_distance_m))
      : std::move(full);
  auto options = cfg.site_visit();
  if (a.cans >= 0) options.obstacles.cans = a.cans;
  if (!a.perception.empty()) options.autopilot.perception = control::parse_perception(a.perception, "--perception");
  if (!a.faults.empty()) options.faults = sim::FaultSchedule::parse(a.faults, "--faults");
  const navigation::SpeedProfile profile(corridor, cfg.vehicle.navigation.speed_profile);
  const bool transposed = options.camera.layout == "mirror_box";

  const std::filesystem::path out = a.out.empty() ? fresh_out_dir() : a.out;
  std::filesystem::create_directories(out);
  if (!a.quiet) {
    std::cerr << fmt::format("sim: {} ({} waypoints, {:.1f} m), {} trial(s), {} can(s), perception {}, report in {}/\n",
                             corridor.route().source, corridor.route().waypoints.size(), corridor.length_m(), a.trials,
                             options.obstacles.cans, control::to_string(options.autopilot.perception), out.string());
  }
  ProgressBar bar(a.quiet);

  if (a.trials == 1) {
    const auto seed = std::uint32_t(a.seed);
    const auto cans = eval::place_cans(corridor, options.obstacles, seed);
    std::unique_ptr<record::LogWriter> log;
    if (!a.record.empty()) {  // the manifest first: a log killed at any moment is readable
      const sim::StereoRenderer camera(eval::trial_camera(options, seed));
      auto m = record::LogManifest::for_run("simulation", vehicle::config_text(a.config),
                                            {camera.geometry(), options.camera.mount, camera.mirror_box()},
                                            options.camera.layout);
      m.seed = seed;
      if (!a.perception.empty()) m.overrides["perception"] = a.perception;
      m.route_source = route_path;
      if (section) {
        m.route_from_station_m = a.from_station_m;
        m.route_distance_m = section_distance_m;
      }
      log = std::make_unique<record::LogWriter>(a.record, std::move(m), route_text, cfg.vehicle.record);
    }
    const auto r = eval::run_site_visit(corridor, profile, cans, options, seed, [&](double f, double t) {
      bar.show(f, fmt::format("t = {:.1f} s", t));
    }, log.get());
    if (log) log->finish();
    eval::write_trial_report(out, corridor, profile, r, transposed);
    const auto& s = r.summary;
    if (a.json) {
      std::cout << nlohmann::json::parse(std::ifstream(out / "summary.json")).dump() << "\n";
    } else {
      std::cout << fmt::format("{} in {:.1f} s: {:.1f} m at {:.2f} m/s mean; max |lateral offset| {:.2f} m; "
                               "min boundary distance {:.2f} m; corridor exits {}; collisions {}; min clearance {:.2f} m\n",
                               s.succeeded() ? "succeeded" : "FAILED (" + s.route.stop_reason + ")", s.route.time_s,
                               s.route.distance_m, s.route.mean_speed_mps, s.route.max_abs_lateral_offset_m,
                               s.route.min_boundary_distance_m, s.route.corridor_exits, s.collisions, s.min_clearance_m)
                << fmt::format("report: {}/summary.json, track.png, track.kml, track.csv\n", out.string());
    }
    exit_code = s.succeeded() ? 0 : 3;
    return;
  }

  // A campaign: trials seed, seed+1, ... across the cores; each writes its pictures when done.
  eval::CampaignOptions campaign;
  campaign.first_seed = std::uint32_t(a.seed);
  campaign.trials = a.trials;
  campaign.jobs = a.jobs;
  campaign.pictures = out;
  campaign.transposed_camera = transposed;
  const auto summaries = eval::run_campaign(corridor, profile, options, campaign, [&](int done, int trials) {
    bar.show(double(done) / trials, fmt::format("{}/{} trials", done, trials));
  });

  auto summary = eval::campaign_summary(summaries);
  summary["route"] = corridor.route().source;
  summary["first_seed"] = a.seed;
  core::write_text(out / "summary.json", summary.dump(2) + "\n");
  report::write_campaign_html(out, summary);
  if (a.json) {
    nlohmann::json brief = summary;
    brief.erase("per_trial");
    std::cout << brief.dump() << "\n";
  } else {
    std::cout << fmt::format("{} of {} trials succeeded; collisions {}; corridor exits {}; min clearance {}; mean speed {:.2f} m/s\n",
                             summary["succeeded"].get<int>(), a.trials, summary["collisions"].get<int>(),
                             summary["corridor_exits"].get<int>(),
                             summary["min_clearance_m"].is_number()
                                 ? fmt::format("{:.2f} m", summary["min_clearance_m"].get<double>())
                                 : std::string("-"),
                             summary["mean_speed_mps"].get<double>())
              << fmt::format("report: {}/report.html, summary.json\n", out.string());
  }
  exit_code = summary["succeeded"].get<int>() == a.trials ? 0 : 3;
}

}  // namespace

void register_sim(CLI::App& app) {
  static SimArgs args;
  auto* sim = app.add_subcommand("sim", "Closed-loop site-visit simulation with the whole stack in the loop");
  sim->add_option("--route", args.route, "RDDF route to drive")->capture_default_str();
  sim->add_option("--from-station", args.from_station_m, "start this far along the route (m)")->check(number_in(0.0));
  sim->add_option("--distance", args.distance_m, "drive this far from the start station (m)")->check(positive_number());
  sim->add_option("--out", args.out, "report directory (default: a fresh sim-DATE-TIME folder)");
  sim->add_option("--config", args.config, "configuration file (default config/sleipnir.yaml)");
  sim->add_option("--trials", args.trials, "number of trials (seeds seed, seed+1, ...)")->check(CLI::Range(1, 100000));
  sim->add_option("--seed", args.seed, "seed of the first trial (can positions, noise)")->capture_default_str();
  sim->add_option("--cans", args.cans, "trash cans per trial (default: the configuration's)")->check(CLI::Range(0, 20));
  std::vector<std::string> perception_words;
  for (const auto& [word, value] : control::perception_words()) perception_words.push_back(word);
  sim->add_option("--perception", args.perception, "stereo matcher in the loop: dense, sparse or none")
      ->check(CLI::IsMember(perception_words));
  sim->add_option("--faults", args.faults,
                  "injected faults, TYPE@AT[+DURATION][:VALUE],... e.g. gps_dropout@20+5,estop_pause@50,estop_run@55 "
                  "(sim/faults.hpp; replaces the configuration's sim.faults)");
  sim->add_option("--jobs", args.jobs, "trials run in parallel (default: one per core)")->check(CLI::Range(1, 256));
  sim->add_option("--record", args.record, "log the trial to this directory for `sleipnir replay` (one trial)");
  sim->add_flag("--json", args.json, "print the summary as one JSON object");
  sim->add_flag("--quiet", args.quiet, "no progress output");
  sim->require_subcommand(0, 1);
  sim->callback([sim] {
    if (sim->get_subcommands().empty()) run_sim(args);
  });
  register_sim_table2(*sim);
  register_sim_bench(*sim);
}

std::vector<core::ParamInfo> sim_parameters() { return eval::SimConfig::params().describe(eval::SimConfig{}); }

}  // namespace sleipnir::apps
