// `sleipnir replay DIR`: the stack on a recorded log (`sleipnir sim --record DIR`, or a vehicle's):
// the recorded GPS bytes, CAN frames and camera images at their recorded times, a control cycle at
// each recorded cycle's time. Writes what a live run writes (summary.json, track.png, track.kml,
// track.csv) from the replayed stack's own estimates, and compares its commands with the log's:
// a simulation's recording must replay to the very same CAN frames.

#include <filesystem>
#include <fstream>
#include <iostream>

#include <fmt/format.h>

#include "commands.hpp"
#include "log_setup.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/record/log.hpp"
#include "sleipnir/record/replay.hpp"
#include "sleipnir/report/estimated_track.hpp"
#include "telemetry_outputs.hpp"

namespace sleipnir::apps {

namespace {

namespace fs = std::filesystem;

struct ReplayArgs {
  std::string dir;
  std::string out;
  std::string mcap, view;
  double view_wait_s = 0.0;
  bool json = false;
};

void run_replay(const ReplayArgs& a) {
  const fs::path dir = a.dir;
  const auto stack = load_logged_stack(dir);
  const auto& log = stack.log;
  const auto& corridor = *stack.corridor;
  const auto protocol = drivers::AtvProtocol::load(core::resolve_project_file(stack.config.can.dbc).string());
  TelemetryOutputs outputs(a.mcap, a.view, stack.config.telemetry, corridor, protocol.dbc(), false);
  outputs.wait_for_viewer(a.view_wait_s);
  // A log cut short (killed, a power cut) replays as far as its last checkpoint: say what was left out.
  for (const auto& line : log.cut) std::cerr << "replay: " << dir.string() << ": " << line << "\n";

  const auto r = record::replay_log(log, corridor, *stack.profile, stack.options, outputs.observer());

  const fs::path out = a.out.empty() ? dir / "replay" : fs::path(a.out);
  fs::create_directories(out);
  const std::string title = fmt::format("replay of {}: {} cycles, {} frames, commands {}", dir.filename().string(),
                                        r.cycles.size(), r.frames, r.identical() ? "identical to the log" : "DIFFER from the log");
  const auto track = report::write_estimated_track(out, corridor, r.cycles, title, "replayed estimate");
  const bool recorded = !log.cycles.empty();
  nlohmann::json summary{
      {"log", dir.string()},
      {"route", corridor.route().source},
      {"route_length_m", corridor.length_m()},
      {"cycles", r.cycles.size()},
      {"frames", r.frames},
      {"gps_bytes", log.gps_bytes.size()},
      {"can_frames_received", log.can_rx.size()},
      {"can_frames_sent", r.sent.size()},
      {"can_frames_sent_in_log", log.can_tx.size()},
      {"sent_mismatches", r.sent_mismatches},
      {"command_mismatches", r.command_mismatches},
      {"identical", r.identical()},
      {"first_mismatch_t_s", r.first_mismatch_cycle >= 0 ? nlohmann::json(r.cycles[std::size_t(r.first_mismatch_cycle)].command.t_s)
                                                          : nlohmann::json(nullptr)},
      {"clock", log.manifest.clock},
      {"clean_end", log.clean_end},
      {"complete_to_s", log.complete_to_s},
      {"cut", log.cut},
      {"max_steering_difference_rad", r.max_steering_difference_rad},
      {"max_throttle_difference", r.max_throttle_difference},
      {"max_brake_difference", r.max_brake_difference},
      {"distance_m", track.distance_m},
      {"time_s", r.cycles.empty() ? 0.0 : r.cycles.back().command.t_s},
      {"final_station_m", track.final_station_m},
  };
  summary.update(outputs.finish());
  core::write_text(out / "summary.json", summary.dump(2) + "\n");

  if (a.json) {
    std::cout << summary.dump() << "\n";
  } else {
    std::cout << fmt::format("replayed {} cycles, {} frames, {} GPS bytes, {} CAN frames in; sent {} frames: {}\n",
                             r.cycles.size(), r.frames, log.gps_bytes.size(), log.can_rx.size(), r.sent.size(),
                             r.identical() ? "identical to the log"
                                           : fmt::format("{} frames and {} commands differ from the log (at most {:.2g} rad "
                                                         "steering, {:.2g} throttle, {:.2g} brake)",
                                                         r.sent_mismatches, r.command_mismatches, r.max_steering_difference_rad,
                                                         r.max_throttle_difference, r.max_brake_difference))
              << fmt::format("report: {}/summary.json, track.png, track.kml, track.csv\n", out.string());
  }
  // A simulation's log must replay exactly; a vehicle's (clock "system") replays to within the
  // differences reported, its stack having read the clock a little later inside each cycle.
  if (recorded && !r.identical() && log.manifest.clock == "simulation") exit_code = 3;
}

}  // namespace

void register_replay(CLI::App& app) {
  static ReplayArgs args;
  auto* cmd = app.add_subcommand("replay", "Run the stack on a recorded log and compare its commands with the log's");
  cmd->add_option("dir", args.dir, "log directory (sleipnir sim --record DIR)")->required();
  cmd->add_option("--out", args.out, "report directory (default DIR/replay)");
  cmd->add_option("--mcap", args.mcap, "also write the replay's topics as an MCAP file (as `sleipnir log mcap`)");
  cmd->add_option("--view", args.view, "serve the replay live to Foxglove on HOST:PORT (e.g. 127.0.0.1:8765)");
  cmd->add_option("--view-wait", args.view_wait_s, "with --view: wait up to this many seconds for a viewer to subscribe before starting")
      ->check(CLI::Range(0.0, 3600.0));
  cmd->add_flag("--json", args.json, "print the summary as one JSON object");
  cmd->callback([] { run_replay(args); });
}

}  // namespace sleipnir::apps
