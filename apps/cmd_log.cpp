// `sleipnir log mcap DIR -o run.mcap`: a log directory (sim --record, drive --record) as an MCAP
// file for Foxglove: the stack replayed on the log, its topics (telemetry/stack_publisher.hpp)
// stamped with the log's clock. The file appears under its name only once complete.
// `sleipnir log check DIR`: what a log holds and whether it ended cleanly. A log cut short (the run
// killed, a power cut, a copy cut off) is read up to its last checkpoint and the rest is named;
// exit status 0 when the log can be replayed (cut or not), 2 when it is malformed.

#include <chrono>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "log_setup.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/telemetry/log_export.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/record/log.hpp"

namespace sleipnir::apps {

namespace {

struct LogArgs {
  std::string dir, out, config;
  bool json = false;
};

void log_mcap(const LogArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto s = load_logged_stack(a.dir);
  const auto protocol = drivers::AtvProtocol::load(core::resolve_project_file(s.config.can.dbc).string());
  // The stack as the run had it; how its topics are written from --config when given.
  const auto telemetry = a.config.empty() ? s.config.telemetry : vehicle::vehicle_config(vehicle::load_config_file(a.config)).telemetry;
  const auto r = telemetry::export_log_mcap(s.log, *s.corridor, *s.profile, s.options, protocol.dbc(), a.out, telemetry);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double log_s = s.log.cycles.empty() ? 0.0 : s.log.cycles.back().command.t_s - s.log.cycles.front().command.t_s;
  nlohmann::json topics = nlohmann::json::object();
  for (const auto& [topic, n] : r.topics) topics[topic] = n;
  const nlohmann::json summary{{"log", a.dir},        {"mcap", a.out},          {"messages", r.messages},
                               {"bytes", r.bytes},    {"topics", topics},       {"log_time_s", log_s},
                               {"wall_time_s", wall_s}, {"replay_identical", r.replay.identical()}};
  if (a.json) {
    std::cout << summary.dump() << "\n";
    return;
  }
  std::cout << fmt::format("{}: {} messages on {} topics, {:.1f} MB, {:.1f} s of log in {:.1f} s\n", a.out, r.messages,
                           r.topics.size(), double(r.bytes) / 1e6, log_s, wall_s);
  for (const auto& [topic, n] : r.topics)
    if (n > 0) std::cout << fmt::format("  {:28s} {}\n", topic, n);
}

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
  static LogArgs args;
  auto* log = app.add_subcommand("log", "Logs (sim --record, drive --record) for other tools");
  log->require_subcommand(1);
  auto* mcap = log->add_subcommand("mcap", "Write a log as an MCAP file for Foxglove (the stack replayed on it)");
  mcap->add_option("dir", args.dir, "log directory")->required()->check(CLI::ExistingDirectory);
  mcap->add_option("-o,--out", args.out, "MCAP file to write (replaced only once complete)")->required();
  mcap->add_option("--config", args.config, "take the telemetry section (image format, grid rate, ...) from this file, not the log's");
  mcap->add_flag("--json", args.json, "print the summary as one JSON object");
  mcap->callback([] { log_mcap(args); });
  static LogCheckArgs check_args;
  auto* check = log->add_subcommand("check", "What a log holds, whether it ended cleanly, and what a cut left out");
  check->add_option("dir", check_args.dir, "log directory")->required();
  check->add_flag("--json", check_args.json, "print one JSON object");
  check->callback([] { run_log_check(check_args); });
}

}  // namespace sleipnir::apps
