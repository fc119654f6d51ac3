// `sleipnir log check DIR`: what a log holds and whether it ended cleanly. A log cut short (the run
// killed, a power cut, a copy cut off) is read up to its last checkpoint and the rest is named;
// exit status 0 when the log can be replayed (cut or not), 2 when it is malformed.

#include <filesystem>
#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/record/log.hpp"

namespace sleipnir::apps {

namespace {

namespace fs = std::filesystem;

struct LogCheckArgs {
  std::string dir;
  bool json = false;
};

void run_log_check(const LogCheckArgs& a) {
  const fs::path dir = a.dir;
  const auto log = record::Log::read(dir);
  // Every frame the log keeps is there (each was written whole before its line).
  for (const auto& f : log.frames) {
    for (const auto& name : {f.left, f.right}) {
      if (name.empty()) continue;
      const fs::path p = dir / "frames" / name;
      std::error_code ec;
      if (!fs::is_regular_file(p, ec) || fs::file_size(p, ec) == 0) {
        throw core::InputError(p.string(), "", fmt::format("missing, though frames.csv lists it at t = {:.6f} s", f.t_s));
      }
    }
  }
  const auto c = log.counts();
  const auto& m = log.manifest;
  const double t0 = log.cycles.empty() ? 0.0 : log.cycles.front().command.t_s;
  const double t1 = log.cycles.empty() ? 0.0 : log.cycles.back().command.t_s;
  if (a.json) {
    nlohmann::json j{{"log", dir.string()},
                     {"clock", m.clock},
                     {"seed", m.seed},
                     {"route", m.route_source},
                     {"clean_end", log.clean_end},
                     {"complete_to_s", log.complete_to_s},
                     {"cut", log.cut},
                     {"cycles", c.cycles},
                     {"first_cycle_t_s", t0},
                     {"last_cycle_t_s", t1},
                     {"frames", c.frames},
                     {"gps_bytes", c.gps_bytes},
                     {"gps_reads", c.gps_reads},
                     {"can_frames_received", c.can_rx},
                     {"can_frames_sent", c.can_tx}};
    if (m.route_from_station_m) j["route_section"] = {{"from_station_m", *m.route_from_station_m}, {"distance_m", *m.route_distance_m}};
    std::cout << j.dump() << "\n";
    return;
  }
  std::cout << fmt::format("{}: clock {}, seed {}, route {}{}\n", dir.string(), m.clock, m.seed, m.route_source,
                           m.route_from_station_m ? fmt::format(" from {} m over {} m", *m.route_from_station_m, *m.route_distance_m)
                                                  : std::string())
            << fmt::format("  cycles  {} ({:.3f} to {:.3f} s)\n", c.cycles, t0, t1)
            << fmt::format("  frames  {}\n", c.frames)
            << fmt::format("  gps     {} bytes in {} reads\n", c.gps_bytes, c.gps_reads)
            << fmt::format("  can     {} frames received, {} sent\n", c.can_rx, c.can_tx)
            << fmt::format("  end     {}\n", log.clean_end ? "clean" : fmt::format("cut: whole up to t = {:.6f} s", log.complete_to_s));
  for (const auto& line : log.cut) std::cout << "  cut     " << line << "\n";
}

}  // namespace

void register_log(CLI::App& app) {
  auto* log = app.add_subcommand("log", "Logs a run wrote (sim --record, drive --record)");
  log->require_subcommand(1);
  static LogCheckArgs args;
  auto* check = log->add_subcommand("check", "What a log holds, whether it ended cleanly, and what a cut left out");
  check->add_option("dir", args.dir, "log directory")->required();
  check->add_flag("--json", args.json, "print one JSON object");
  check->callback([] { run_log_check(args); });
}

}  // namespace sleipnir::apps
