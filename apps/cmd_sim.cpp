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
#include "telemetry_outputs.hpp"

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
  std::string mcap;        // MCAP file ("": none)
  std::string view;        // live view address ("": none)
  double view_wait_s = 0.0;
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
  if ((!a.mcap.empty() || !a.view.empty()) && a.trials != 1) {
    throw core::InputError(a.mcap.empty() ? "--view" : "--mcap", "", "shows one trial; run it with --trials 1 and the trial's --seed");
  }
  const auto route_path = core::resolve_project_file(a.route).string();
  navigation::Corridor full(navigation::load_rddf(route_path));
  const bool section = a.from_station_m > 0.0 || a.distance_m >= 0.0;
  // A section's cut ends are interpolated; it is driven as its RDDF text holds it (the precision of
  // the log's route.rddf), so that a recorded section replays to the very same commands.
  const auto cut = [&] {
    auto r = navigation::route_section(full, a.from_station_m, a.distance_m >= 0.0 ? a.distance_m : full.length_m());
    auto parsed = navigation::parse_rddf(navigation::format_rddf(r), r.source);
    parsed.source = r.source;
    return parsed;
  };
  navigation::Corridor corridor = section ? navigation::Corridor(cut()) : std::move(full);
  const auto cfg = eval::sim_config(vehicle::load_config_file(a.config));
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
    if (!a.record.empty()) {
      log = std::make_unique<record::LogWriter>(a.record, navigation::format_rddf(corridor.route()), 57600);
    }
    const auto protocol = drivers::AtvProtocol::load();
    TelemetryOutputs outputs(a.mcap, a.view, cfg.vehicle.telemetry, corridor, protocol.dbc(), false);
    outputs.wait_for_viewer(a.view_wait_s);
    const auto r = eval::run_site_visit(corridor, profile, cans, options, seed, [&](double f, double t) {
      bar.show(f, fmt::format("t = {:.1f} s", t));
    }, log.get(), outputs.observer());
    const auto telemetry = outputs.finish();
    if (log) {
      const sim::StereoRenderer camera(eval::trial_camera(options, seed));
      auto m = record::LogManifest::for_run("simulation", vehicle::config_text(a.config),
                                            {camera.geometry(), options.camera.mount, camera.mirror_box()},
                                            options.camera.layout);
      m.seed = seed;
      if (!a.perception.empty()) m.overrides["perception"] = a.perception;
      log->finish(m);
    }
    eval::write_trial_report(out, corridor, profile, r, transposed);
    auto summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));
    if (!telemetry.empty()) {
      summary.update(telemetry);
      core::write_text(out / "summary.json", summary.dump(2) + "\n");
    }
    const auto& s = r.summary;
    if (a.json) {
      std::cout << summary.dump() << "\n";
    } else {
      std::cout << fmt::format("{} in {:.1f} s: {:.1f} m at {:.2f} m/s mean; max |lateral offset| {:.2f} m; "
                               "min boundary distance {:.2f} m; corridor exits {}; collisions {}; min clearance {:.2f} m\n",
                               s.succeeded() ? "succeeded" : "FAILED (" + s.route.stop_reason + ")", s.route.time_s,
                               s.route.distance_m, s.route.mean_speed_mps, s.route.max_abs_lateral_offset_m,
                               s.route.min_boundary_distance_m, s.route.corridor_exits, s.collisions, s.min_clearance_m)
                << fmt::format("report: {}/summary.json, track.png, track.kml, track.csv\n", out.string());
      if (telemetry.contains("mcap")) {
        std::cout << fmt::format("mcap: {} ({} messages, {:.1f} MB)\n", a.mcap, telemetry["mcap"]["messages"].get<std::uint64_t>(),
                                 telemetry["mcap"]["bytes"].get<double>() / 1e6);
      }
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
  sim->add_option("--from-station", args.from_station_m, "start this far along the route (m)")->check(CLI::NonNegativeNumber);
  sim->add_option("--distance", args.distance_m, "drive this far from the start station (m)")->check(CLI::PositiveNumber);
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
  sim->add_option("--mcap", args.mcap, "also write the trial's topics (and the true pose) as an MCAP file for Foxglove (one trial)");
  sim->add_option("--view", args.view, "serve the trial live to Foxglove on HOST:PORT, e.g. 127.0.0.1:8765 (one trial)");
  sim->add_option("--view-wait", args.view_wait_s, "with --view: wait up to this many seconds for a viewer to subscribe before starting")
      ->check(CLI::Range(0.0, 3600.0));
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
