// `sleipnir drive --config config/vehicle.yaml [--route FILE]`: the stack on the vehicle, in real
// time on the steady clock. This file parses the flags and opens the devices: the GPS receiver on
// its serial port (gps.serial), the ATV's CAN bus (can.bus: socketcan:IFACE or
// slcan:DEVICE@BITRATE), the camera (camera.source, rectified by the rig file perception.rig).
// The loop itself, its camera thread and the rules that end a run are vehicle::DriveLoop and
// vehicle::CameraWorker (vehicle/drive_loop.hpp).
//
// Ctrl-C or SIGTERM asks for a controlled stop (exit 3 once the vehicle stands); a second Ctrl-C
// exits at once, and the ECU's command timeout then brakes. Exit 0 when the route was completed.

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "commands.hpp"
#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/drivers/camera.hpp"
#include "sleipnir/drivers/serial_port.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/navigation/route_export.hpp"
#include "sleipnir/perception/rig_input.hpp"
#include "sleipnir/record/log.hpp"
#include "sleipnir/report/estimated_track.hpp"
#include "sleipnir/vehicle/camera_worker.hpp"
#include "sleipnir/vehicle/drive_loop.hpp"
#include "sleipnir/vehicle/vehicle_config.hpp"
#include "telemetry_outputs.hpp"

namespace sleipnir::apps {

namespace {

namespace fs = std::filesystem;

std::atomic<int> g_signals{0};
std::atomic<int> g_last_signal{0};
extern "C" void on_signal(int sig) {
  g_last_signal.store(sig);
  g_signals.fetch_add(1);
}

struct DriveArgs {
  std::string config = "config/vehicle.yaml";
  std::string route;   // "": drive.route
  std::string out;     // report folder ("": none)
  std::string record;  // log folder ("": none)
  std::string mcap;    // MCAP file ("": none)
  std::string view;    // live view address ("": none)
  double duration_s = 0.0;
  double wait_config_s = 0.0;  // how long to wait for --config to appear (a bench about to write it)
  bool json = false;
};

// A bench started in the same breath writes drive's configuration atomically (a rename) once its
// devices are open: wait for the file a bounded time, then read it as usual (a file that never came
// is refused by the loader, naming it).
void wait_for_config(const std::string& path, double wait_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (!std::filesystem::exists(path) && std::chrono::steady_clock::now() < deadline && g_signals.load() == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

// Ctrl-C once asks for a controlled stop, twice ends at once.
void operator_input(vehicle::DriveLoop& loop) {
  const int signals = g_signals.load();
  if (signals >= 2) {
    loop.abort("interrupted twice: exit without waiting for the stop");
  } else if (signals == 1) {
    loop.request_stop(g_last_signal.load() == SIGTERM ? "terminated (SIGTERM)" : "interrupted (SIGINT)");
  }
}

void run_drive(const DriveArgs& a) {
  if (a.wait_config_s > 0.0) wait_for_config(a.config, a.wait_config_s);
  const auto file = vehicle::load_config_file(a.config);
  const auto cfg = vehicle::vehicle_config(file);
  const auto options = cfg.autopilot();
  const bool use_camera = options.perception != control::Perception::kNone;
  if (use_camera && cfg.camera.source == "none") {
    throw core::InputError(file.source(), "camera.source",
                           fmt::format("control.autopilot.perception is '{}' but there is no camera (source none)",
                                       control::to_string(options.perception)));
  }

  const std::string route_path = core::resolve_project_file(a.route.empty() ? cfg.drive.route : a.route).string();
  // The route file's text as read: a log keeps it byte for byte.
  const std::string route_text = navigation::read_rddf_text(route_path, cfg.limits.max_route_waypoints);
  const navigation::Corridor corridor(navigation::parse_rddf(route_text, route_path, cfg.limits.max_route_waypoints));
  const navigation::SpeedProfile profile(corridor, cfg.navigation.speed_profile);
  const auto protocol = drivers::AtvProtocol::load(core::resolve_project_file(cfg.can.dbc).string());

  core::SteadyClock clock;
  std::optional<perception::RigInput> rig;
  control::CameraRig camera_rig;
  if (use_camera) {
    rig = perception::RigInput::load(cfg.perception.rig);
    camera_rig = {rig->geometry(), rig->mount(), rig->transposed()};
  }
  drivers::SerialPortStream gps_port(cfg.gps.serial);
  auto can = drivers::open_can_bus(cfg.can.bus, clock, cfg.can.slcan_status_period_s);
  std::unique_ptr<drivers::CameraSource> camera = use_camera ? drivers::open_camera(cfg.camera, clock) : nullptr;

  std::unique_ptr<record::LogWriter> log;
  if (!a.record.empty()) {  // the manifest first: a log cut by a crash or a power cut is readable
    auto m = record::LogManifest::for_run("system", vehicle::config_text(a.config), camera_rig,
                                          "pair");  // the rectified pairs perception matched
    m.route_source = route_path;
    m.gps_baud = cfg.gps.serial.baud;
    log = std::make_unique<record::LogWriter>(a.record, std::move(m), route_text, cfg.record);
  }
  TelemetryOutputs outputs(a.mcap, a.view, cfg.telemetry, corridor, protocol.dbc(), true);
  vehicle::FrameMailbox mailbox;
  vehicle::DriveLoop loop(corridor, profile, protocol, *can, gps_port, clock, camera_rig, options, cfg.drive,
                          camera ? &mailbox : nullptr, log.get(), outputs.observer());
  loop.on_message([](const std::string& line) { std::cerr << line << "\n"; });
  loop.keep_cycles(!a.out.empty());  // only the report draws them
  if (a.duration_s > 0.0) loop.stop_at(a.duration_s);
  std::cerr << fmt::format("drive: {} ({:.1f} m), GPS {} at {} baud, CAN {}, camera {}, perception {}{}\n", route_path,
                           corridor.length_m(), cfg.gps.serial.device, cfg.gps.serial.baud, can->name(),
                           camera ? camera->name() : "none", control::to_string(options.perception),
                           log ? ", recording to " + a.record : std::string());

  std::optional<vehicle::CameraWorker> camera_thread;
  if (camera) {
    camera_thread.emplace(*camera, *rig,
                          control::StereoFrontEnd(camera_rig, options.perception, options.stereo,
                                                  options.supervisor.black_mean_max),
                          mailbox, log.get());
  }
  g_signals.store(0);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  vehicle::run_in_real_time(loop, cfg.drive.control_rate_hz, operator_input);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (camera_thread) camera_thread->stop();

  auto summary = loop.summary();
  summary.update(outputs.finish());
  summary["clock_origin_monotonic_s"] = clock.origin_monotonic_s();  // puts time_s and the log beside the bench's
  summary["route"] = route_path;
  summary["camera"] = camera ? camera->name() : "none";
  if (log) {
    log->finish();
    summary["log"] = a.record;
  }
  const double t_end = summary["time_s"].get<double>();
  if (!a.out.empty()) {
    const fs::path out = a.out;
    fs::create_directories(out);
    const auto track = report::write_estimated_track(
        out, corridor, loop.cycles(),
        fmt::format("drive: {} ({}), {:.0f} s", fs::path(route_path).filename().string(), loop.end_reason(), t_end),
        "estimated track");
    summary["distance_m"] = track.distance_m;
    summary["corridor_exits"] = track.corridor_exits;
    core::write_text(out / "summary.json", summary.dump(2) + "\n");
  }
  if (a.json) {
    std::cout << summary.dump() << "\n";
  } else {
    const auto& st = loop.autopilot().status();
    std::cout << fmt::format("drive: {} after {:.1f} s at station {:.1f} of {:.1f} m; {} cycles ({} late), {} GPS fixes, {} frames\n",
                             loop.end_reason(), t_end, st.follower.station_m, corridor.length_m(), loop.cycle_count(),
                             loop.late_cycles(), st.gps_fixes, loop.frames_used());
  }
  if (!loop.completed()) exit_code = 3;
}

}  // namespace

void register_drive(CLI::App& app) {
  static DriveArgs args;
  auto* c = app.add_subcommand("drive", "drive the vehicle: serial GPS, CAN bus, camera, the stack and its supervisor");
  c->add_option("--config", args.config, "vehicle configuration (config/sleipnir.yaml's sections; drive, camera, perception.rig)")
      ->capture_default_str();
  c->add_option("--route", args.route, "RDDF route to drive (default: the configuration's drive.route)");
  c->add_option("--out", args.out, "write summary.json, track.csv, track.png and track.kml here");
  c->add_option("--record", args.record, "log the run here (GPS bytes, CAN frames, camera frames, manifest) for replay");
  c->add_option("--mcap", args.mcap, "also write the run's topics as an MCAP file for Foxglove");
  c->add_option("--view", args.view, "serve the run live to Foxglove on HOST:PORT, e.g. 127.0.0.1:8765 (loopback: this machine only)");
  c->add_option("--duration", args.duration_s, "stop (controlled) after this many seconds; 0 = until the route is done")
      ->check(number_in(0.0));
  c->add_option("--wait-config", args.wait_config_s,
                "wait up to this many seconds for --config to appear (a bench started beside drive writes it)")
      ->check(number_in(0.0));
  c->add_flag("--json", args.json, "print the summary as JSON on stdout");
  c->callback([] { run_drive(args); });
}

}  // namespace sleipnir::apps
