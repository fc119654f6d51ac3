// `sleipnir sim`: the site-visit trial in closed-loop simulation, the whole stack in the loop.
// With no arguments: one trial on the shipped course (routes/site_visit.rddf) with two trash cans
// at seeded random positions, on the shipped configuration. `--trials N --seed S` runs a campaign
// (eval/campaign.hpp) across the cores, `--shard K/M` its share of one, resuming where a killed
// run stopped; SIGINT/SIGTERM end it with a partial report. Writes a report directory and prints
// a summary. `sim merge` (cmd_sim_merge.cpp) merges shards.

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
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
#include "sleipnir/eval/campaign_report.hpp"
#include "sleipnir/eval/sim_config.hpp"
#include "sleipnir/eval/trial_report.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/navigation/route_section.hpp"
#include "sleipnir/record/log.hpp"
#include "sleipnir/sim/gps_emulator.hpp"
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
  std::int64_t trials = 1;
  std::int64_t seed = 1;
  std::string shard;       // "K/M" ("": the whole campaign)
  int cans = -1;           // -1: the configuration's
  std::string perception;  // "": the configuration's
  std::string faults;      // "": the configuration's sim.faults
  std::string gps;         // receiver class ("": the configuration's sim.gps_emulator)
  std::string course;      // course preset ("": the configuration's sim.site_visit.course)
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
  void end_line() {
    if (!quiet_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool quiet_, tty_;
  int next_ = 0;
  std::mutex mutex_;
};

std::string duration_text(double s) {
  if (s < 0.0) return "time left unknown";
  if (s < 90.0) return fmt::format("{:.0f} s left", s);
  if (s < 5400.0) return fmt::format("{:.0f} min left", s / 60.0);
  return fmt::format("{:.0f} h {:02.0f} min left", std::floor(s / 3600.0), std::fmod(s, 3600.0) / 60.0);
}

// SIGINT/SIGTERM end a campaign: no trial starts, running ones end, the report is written (partial).
// A second signal ends the program at once (the handler gives the signal back its default).
std::atomic<bool> g_stop_campaign{false};
extern "C" void on_campaign_signal(int sig) {
  g_stop_campaign.store(true);
  std::signal(sig, SIG_DFL);
}

std::string program_path() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("sleipnir") : p.string();
}

void run_sim(const SimArgs& a) {
  const auto seeds = eval::SeedRange::checked(a.seed, a.trials, "--seed");
  const auto shard = a.shard.empty() ? eval::Shard{} : eval::Shard::parse(a.shard, "--shard");
  const bool is_campaign = a.trials != 1 || !a.shard.empty();
  if (!a.record.empty() && is_campaign) {
    throw core::InputError("--record", "", "logs one trial; run it with --trials 1 and the trial's --seed");
  }
  if (!a.shard.empty() && a.out.empty()) {
    throw core::InputError("--shard", "", "a shard needs --out DIR: the campaign's folder, which the shards and the merge share");
  }
  if ((!a.mcap.empty() || !a.view.empty()) && is_campaign) {
    throw core::InputError(a.mcap.empty() ? "--view" : "--mcap", "", "shows one trial; run it with --trials 1 and the trial's --seed");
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
  if (!a.gps.empty()) options.gps = sim::gps_receiver_preset(a.gps, options.gps, "--gps");
  if (!a.course.empty()) eval::apply_course_preset(a.course, options, "--course");
  eval::check_course(options);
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

  if (!is_campaign) {
    const auto seed = seeds.first;
    const auto scene = eval::site_visit_scene(corridor, options, seed);  // the cans and the course's draws
    auto trial = options;
    trial.world = scene.world;
    std::unique_ptr<record::LogWriter> log;
    if (!a.record.empty()) {  // the manifest first: a log killed at any moment is readable
      const sim::StereoRenderer camera(eval::trial_camera(options, seed));
      auto m = record::LogManifest::for_run("simulation", vehicle::config_text(a.config),
                                            {camera.geometry(), options.camera.mount, camera.mirror_box()},
                                            options.camera.layout);
      m.seed = seed;
      if (!a.perception.empty()) m.overrides["perception"] = a.perception;
      if (!a.course.empty()) m.overrides["course"] = a.course;
      m.route_source = route_path;
      if (section) {
        m.route_from_station_m = a.from_station_m;
        m.route_distance_m = section_distance_m;
      }
      log = std::make_unique<record::LogWriter>(a.record, std::move(m), route_text, cfg.vehicle.record);
    }
    const auto protocol = drivers::AtvProtocol::load();
    TelemetryOutputs outputs(a.mcap, a.view, cfg.vehicle.telemetry, corridor, protocol.dbc(), false);
    outputs.wait_for_viewer(a.view_wait_s);
    const auto r = eval::run_site_visit(corridor, profile, scene.obstacles, trial, seed, [&](double f, double t) {
      bar.show(f, fmt::format("t = {:.1f} s", t));
    }, log.get(), outputs.observer());
    const auto telemetry = outputs.finish();
    if (log) log->finish();
    const auto written = eval::write_trial_report(out, corridor, profile, r, transposed);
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
                << fmt::format("report: {}/ ({}; open track.png first)\n", out.string(), fmt::join(written, ", "));
      if (telemetry.contains("mcap")) {
        std::cout << fmt::format("mcap: {} ({} messages, {:.1f} MB)\n", a.mcap, telemetry["mcap"]["messages"].get<std::uint64_t>(),
                                 telemetry["mcap"]["bytes"].get<double>() / 1e6);
      }
    }
    exit_code = s.succeeded() ? 0 : 3;
    return;
  }

  // A campaign: its share of seeds seed, seed+1, ... across the cores, each trial's file written
  // when it is done (a rerun resumes); one shard's campaign ends with the report.
  eval::CampaignManifest manifest;
  manifest.seeds = seeds;
  manifest.program = program_path();
  auto& id = manifest.identity;
  id.config_text = vehicle::config_text(a.config);
  id.config_path = std::filesystem::absolute(a.config.empty() ? core::resolve_project_file("config/sleipnir.yaml")
                                                                : std::filesystem::path(a.config))
                      .lexically_normal()
                      .string();
  if (id.config_text.empty()) id.config_path.clear();
  id.route = std::filesystem::absolute(route_path).lexically_normal().string();
  id.route_hash = eval::text_hash(navigation::format_rddf(corridor.route()));
  id.from_station_m = a.from_station_m;
  id.distance_m = a.distance_m;
  if (a.cans >= 0) id.overrides["cans"] = a.cans;
  if (!a.perception.empty()) id.overrides["perception"] = a.perception;
  if (!a.faults.empty()) id.overrides["faults"] = a.faults;
  if (!a.gps.empty()) id.overrides["gps"] = a.gps;
  if (!a.course.empty()) id.overrides["course"] = a.course;
  id.versions = record::build_versions();

  eval::CampaignOptions campaign;
  campaign.shard = shard;
  campaign.jobs = a.jobs;
  campaign.dir = out;
  campaign.transposed_camera = transposed;
  eval::open_campaign_dir(out, manifest);

  g_stop_campaign = false;
  std::signal(SIGINT, on_campaign_signal);
  std::signal(SIGTERM, on_campaign_signal);
  const core::SteadyClock clock;
  const auto run = eval::run_campaign(corridor, profile, options, manifest, campaign, clock, &g_stop_campaign,
                                      [&](const eval::CampaignProgress& p) {
    bar.show(p.trials > 0 ? double(p.done) / p.trials : 1.0,
             fmt::format("{}/{} trials, {} failed, {:.0f} trials/h, {}", p.done, p.trials, p.failed, p.rate_per_h,
                         duration_text(p.eta_s)));
  });
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  const auto& p = run.progress;
  if (run.interrupted) bar.end_line();
  if (!a.quiet) {
    std::cerr << fmt::format("{}: {} of {} trials done ({} found done, {} run now), {} failed; CPU {:.1f} s\n",
                             run.interrupted ? "interrupted" : "finished", p.done, p.trials, p.resumed, p.done - p.resumed,
                             p.failed, run.process_cpu_s);
  }

  if (shard.count > 1) {  // one shard of several: the merge writes the report
    const auto line = fmt::format("shard {}: {} of {} trials done, {} failed{}; once every shard is done: "
                                  "sleipnir sim merge {} --out REPORT\n",
                                  shard.to_string(), p.done, p.trials, p.failed,
                                  run.interrupted ? " (interrupted: run the same command again to finish)" : "",
                                  out.string());
    if (a.json) {
      std::cout << p.to_json().dump() << "\n";
    } else {
      std::cout << line;
    }
    exit_code = run.interrupted ? 3 : 0;
    return;
  }

  eval::CampaignReportOptions report_options;
  report_options.interrupted = run.interrupted;
  const auto summary = eval::write_campaign_report(out, eval::read_campaign({out}), report_options);
  if (a.json) {
    std::cout << eval::campaign_brief(summary).dump() << "\n";
  } else {
    std::cout << (run.interrupted ? "PARTIAL (interrupted): " : "") << eval::campaign_line(summary) << "\n"
              << fmt::format("report: {}/report.html, summary.json{}\n", out.string(),
                             run.interrupted ? "; run the same command again to finish the campaign" : "");
  }
  exit_code = !run.interrupted && summary["succeeded"].get<int>() == summary["trials"].get<int>() ? 0 : 3;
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
  sim->add_option("--trials", args.trials, "number of trials (seeds seed, seed+1, ...)")->check(CLI::Range(1, 1000000));
  sim->add_option("--seed", args.seed, "seed of the first trial (can positions, noise), 0 .. 4294967295")->capture_default_str();
  sim->add_option("--shard", args.shard,
                  "run shard K of M of the campaign (trials i with i mod M = K, K from 0: a Slurm array's "
                  "SLURM_ARRAY_TASK_ID); needs --out, which the shards may share; `sim merge` makes the report");
  sim->add_option("--cans", args.cans, "trash cans per trial (default: the configuration's)")->check(CLI::Range(0, 20));
  std::vector<std::string> perception_words;
  for (const auto& [word, value] : control::perception_words()) perception_words.push_back(word);
  sim->add_option("--perception", args.perception, "stereo matcher in the loop: dense, sparse or none")
      ->check(CLI::IsMember(perception_words));
  sim->add_option("--faults", args.faults,
                  "injected faults, TYPE@AT[+DURATION][:VALUE],... e.g. gps_dropout@20+5,estop_pause@50,estop_run@55 "
                  "(sim/faults.hpp; replaces the configuration's sim.faults)");
  sim->add_option("--gps", args.gps,
                  "receiver class: starfire (0.1 to 0.3 m, the configuration's default), plain (1 to 3 m) or ideal "
                  "(the truth); replaces sim.gps_emulator's noise, multipath and lost epochs")
      ->check(CLI::IsMember(sim::gps_receiver_presets()));
  sim->add_option("--course", args.course,
                  "course: paper (the paper's two cans on flat ground, the configuration's default), hard (rocks, "
                  "posts, a gate, flat rocks to drive over, shadows across the route, rolling terrain, the sun, ground "
                  "and cans' albedo drawn per trial) or vegetation (the paper's course with two bands of tall grass "
                  "across the route to drive through and two bushes to steer around); replaces sim.site_visit.course (eval/course.hpp)")
      ->check(CLI::IsMember(eval::course_presets()));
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
  register_sim_merge(*sim);
}

std::vector<core::ParamInfo> sim_parameters() { return eval::SimConfig::params().describe(eval::SimConfig{}); }

}  // namespace sleipnir::apps
