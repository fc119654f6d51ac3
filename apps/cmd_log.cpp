// `sleipnir log mcap DIR -o run.mcap`: a log directory (sim --record, drive --record) as an MCAP
// file for Foxglove: the stack replayed on the log, its topics (telemetry/stack_publisher.hpp)
// stamped with the log's clock. The file appears under its name only once complete.

#include <chrono>
#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "log_setup.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/telemetry/log_export.hpp"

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
}

}  // namespace sleipnir::apps
