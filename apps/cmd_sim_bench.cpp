// `sleipnir sim bench`: the emulated vehicle on a bench, in real time, for `sleipnir drive`.
// Opens two pseudo-terminals, the GPS receiver's serial line and a USB-CAN adapter speaking slcan
// with the actuator ECU and the e-stop receiver behind it (sim/bench.hpp), prints their paths
// and, with --write-config, the configuration that points drive at them. Runs on the steady
// clock until SIGINT/SIGTERM, --duration, or the vehicle has stood at the end of the route for
// 2 s; then prints the summary (JSON with --json) and, with --out, writes summary.json and the
// truth's track.csv there. Exit 0 when it ran; the summary's reached_end says whether the course
// was completed.

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include <fmt/format.h>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/eval/sim_config.hpp"
#include "sleipnir/sim/bench.hpp"

namespace sleipnir::apps {

namespace {

struct BenchArgs {
  std::string route = "routes/site_visit.rddf";
  std::string config;
  std::string write_config;
  std::string faults;  // "": the configuration's sim.faults
  std::string out;
  double duration_s = 0.0;  // 0: until the end of the route, or a signal
  bool json = false;
};

volatile std::sig_atomic_t stop_requested = 0;
extern "C" void request_stop(int) { stop_requested = 1; }

std::string track_csv(const sim::Bench& bench) {
  std::string csv = "t_s,east_m,north_m,yaw_rad,speed_mps,steering_angle_rad,station_m,lateral_offset_m,boundary_distance_m,inside\n";
  for (const auto& t : bench.track()) {
    csv += fmt::format("{:.3f},{:.3f},{:.3f},{:.4f},{:.3f},{:.4f},{:.2f},{:.3f},{:.3f},{}\n", t.t_s, t.east_m, t.north_m,
                       t.yaw_rad, t.speed_mps, t.steering_angle_rad, t.station_m, t.lateral_offset_m,
                       t.boundary_distance_m, int(t.inside));
  }
  return csv;
}

void run_bench(const BenchArgs& a) {
  const navigation::Corridor corridor(navigation::load_rddf(core::resolve_project_file(a.route).string()));
  auto o = eval::sim_config(vehicle::load_config_file(a.config)).bench();
  if (!a.faults.empty()) o.faults = sim::FaultSchedule::parse(a.faults, "--faults");

  core::SteadyClock clock;
  sim::Bench bench(corridor, clock, o);
  bench.keep_track(!a.out.empty());  // only track.csv needs it
  std::ostream& info = a.json ? std::cerr : std::cout;
  info << "gps: " << bench.gps_device() << "\ncan: " << bench.can_spec() << std::endl;
  // The handlers before drive.yaml: whoever waits for that file may signal the bench at once.
  stop_requested = 0;
  const auto old_int = std::signal(SIGINT, request_stop);
  const auto old_term = std::signal(SIGTERM, request_stop);
  if (!a.write_config.empty()) core::write_text_atomically(a.write_config, bench.drive_config_yaml());
  std::string stop_reason = "signal";
  double next_status_s = 1.0;
  for (;;) {
    bench.step();
    if (stop_requested) break;
    if (a.duration_s > 0.0 && bench.time_s() >= a.duration_s) {
      stop_reason = "duration";
      break;
    }
    if (bench.standing_at_end_s() >= 2.0) {
      stop_reason = "reached the end";
      break;
    }
    if (bench.time_s() >= next_status_s) {
      next_status_s += 1.0;
      std::fprintf(stderr, "bench t %6.1f s  station %7.1f / %.1f m  speed %4.2f m/s  ECU %s\n", bench.time_s(),
                   bench.corridor_query().station_m, corridor.length_m(), bench.state().speed_mps,
                   drivers::to_string(bench.ecu_mode()));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // the stack under test shares the cores
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);

  auto summary = bench.summary();
  summary["stop_reason"] = stop_reason;
  // The bench's time 0 on CLOCK_MONOTONIC: its fault times beside drive's supervisor log.
  summary["start_monotonic_s"] = clock.origin_monotonic_s() + bench.start_s();
  if (!a.out.empty()) {
    const std::filesystem::path out(a.out);
    std::filesystem::create_directories(out);
    core::write_text(out / "summary.json", summary.dump(2) + "\n");
    core::write_text(out / "track.csv", track_csv(bench));
  }
  if (a.json) {
    std::cout << summary.dump() << std::endl;
  } else {
    std::cout << fmt::format("bench: {} after {:.1f} s, {:.1f} m driven, station {:.1f} / {:.1f} m, {}, max |offset| {:.2f} m, "
                             "exits {}, ECU {}\n",
                             stop_reason, bench.time_s(), bench.distance_m(), bench.corridor_query().station_m,
                             corridor.length_m(), bench.at_end() ? "course completed" : "course not completed",
                             summary["max_abs_lateral_offset_m"].get<double>(), summary["corridor_exits"].get<int>(),
                             drivers::to_string(bench.ecu_mode()));
  }
  exit_code = 0;
}

}  // namespace

void register_sim_bench(CLI::App& sim) {
  static BenchArgs args;
  auto* cmd = sim.add_subcommand("bench", "The emulated receiver and ECU on pseudo-terminals, in real time, for `sleipnir drive`");
  cmd->add_option("--route", args.route, "RDDF route the vehicle starts on (its first waypoint) and should complete")
      ->capture_default_str();
  cmd->add_option("--config", args.config,
                  "configuration file: sim.bench, sim.vehicle, sim.gps_emulator, sim.actuator_ecu, sim.faults "
                  "(default config/sleipnir.yaml)")
      ->check(input_file());
  cmd->add_option("--write-config", args.write_config, "write drive's configuration (the two devices) to this file");
  cmd->add_option("--duration", args.duration_s, "stop after this many seconds (default: at the end of the route)")
      ->check(positive_number());
  cmd->add_option("--faults", args.faults,
                  "drills, TYPE@AT[+DURATION][:VALUE],... from the bench's start, e.g. estop_pause@20,estop_run@25 "
                  "(sim/faults.hpp; replaces sim.faults)");
  cmd->add_option("--out", args.out, "write summary.json and track.csv (the truth) into this folder");
  cmd->add_flag("--json", args.json, "print the summary as one JSON object (device paths go to stderr)");
  cmd->callback([] { run_bench(args); });
}

}  // namespace sleipnir::apps
