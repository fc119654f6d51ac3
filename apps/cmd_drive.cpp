// `sleipnir drive --config config/vehicle.yaml [--route FILE]`: the stack on the vehicle, in real
// time on the steady clock. The GPS receiver on its serial port (gps.serial), the ATV's CAN bus
// (can.bus: socketcan:IFACE or slcan:DEVICE@BITRATE), the camera (camera.source, rectified by the
// rig file perception.rig), control::Autopilot with its safety supervisor. Stereo matching runs
// on a camera thread (a dense frame takes longer than a control cycle); the control loop keeps
// its rate and takes the newest matched frame each cycle.
//
// The run ends when the route is done and the vehicle stands (exit 0); on Ctrl-C, SIGTERM or
// --duration the supervisor brings the vehicle to a controlled stop and the program exits once it
// stands (exit 3); a second Ctrl-C exits at once, and the ECU's command timeout then brakes. After
// e-stop DISABLE the run is over once the vehicle has stood stood_for_good_s (exit 3).
// A status line a person can read goes to stderr every drive.status_period_s.

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "commands.hpp"
#include "drive_options.hpp"
#include "estimated_track.hpp"
#include "output_files.hpp"
#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/control/stereo_front_end.hpp"
#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/drivers/camera.hpp"
#include "sleipnir/drivers/can_options.hpp"
#include "sleipnir/drivers/serial_port.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/navigation/route_export.hpp"
#include "sleipnir/perception/rig_input.hpp"
#include "sleipnir/sim/trial_log.hpp"
#include "stack_config.hpp"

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
  double duration_s = 0.0;
  bool json = false;
};

/// The camera thread's hand-over: the newest matched frame (an older one not yet taken is dropped).
struct FrameMailbox {
  std::mutex mutex;
  std::optional<control::FrameResult> result;
  std::uint64_t captured = 0, dropped = 0, errors = 0;
  std::string ended;       // why the camera stopped ("" while it runs)
  std::string last_error;  // the last frame that failed
};

/// The camera thread: capture, rectify, match; the log gets each pair as perception saw it.
void camera_loop(drivers::CameraSource& camera, const perception::RigInput& rig, control::StereoFrontEnd& front_end,
                 FrameMailbox& box, const std::atomic<bool>& stop, sim::TrialLogWriter* log) {
  drivers::CapturedFrame f;
  while (!stop.load()) {
    const auto st = camera.grab(f, 0.2);
    if (st == drivers::CameraStatus::kTimeout) continue;
    if (st == drivers::CameraStatus::kEnd) {
      std::lock_guard lock(box.mutex);
      box.ended = camera.name() + ": no more frames";
      return;
    }
    if (st == drivers::CameraStatus::kError) {  // counted; the supervisor's camera watchdog decides
      {
        std::lock_guard lock(box.mutex);
        ++box.errors;
        box.last_error = camera.last_error();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    control::FrameResult r;
    try {
      cv::Mat reference, other;
      rig.rectify(f.image, f.second, reference, other, f.name);
      r = front_end.process(reference, other, f.t_s);
      if (log) log->camera_frame(f.t_s, reference, other);
    } catch (const core::InputError& e) {  // a capture the rig cannot use: the camera is as good as gone
      std::lock_guard lock(box.mutex);
      box.ended = e.what();
      return;
    }
    std::lock_guard lock(box.mutex);
    if (box.result) ++box.dropped;
    box.result = std::move(r);
    ++box.captured;
  }
}

std::string status_line(double t_s, const control::Autopilot& ap, const control::ActuatorCommand& cmd,
                        double route_length_m, double camera_fps, bool camera) {
  const auto& st = ap.status();
  const auto& sup = st.supervisor;
  std::string line = fmt::format("drive {:6.1f} s | station {:6.1f} / {:.1f} m | {:4.2f} m/s | steer {:+.3f} rad thr {:.2f} brk {:.2f} | gps {} fixes",
                                 t_s, st.follower.station_m, route_length_m, st.wheel_speed_mps, cmd.steering_angle_rad,
                                 cmd.throttle, cmd.brake, st.gps_fixes);
  if (camera) line += fmt::format(" | cam {:.1f} fps", camera_fps);
  line += fmt::format(" | e-stop {} | {}", drivers::to_string(st.estop), control::to_string(sup.state));
  if (!std::isnan(sup.resume_in_s)) {
    line += fmt::format(": every input fresh, resuming in {:.1f} s", sup.resume_in_s);
  } else if (sup.state != control::SupervisorState::kRunning && !st.supervisor_reason.empty()) {
    line += ": " + st.supervisor_reason;
  }
  return line;
}

void run_drive(const DriveArgs& a) {
  const auto file = load_config(a.config);
  const auto cfg = StackConfig::from(file);
  const auto drive = file.section<DriveOptions>("drive");
  const auto serial = file.section<drivers::SerialPortOptions>("gps.serial");
  const auto can_options = file.section<drivers::CanOptions>("can");
  const auto camera_options = file.section<drivers::CameraOptions>("camera");
  const auto rig_options = file.section<perception::RigOptions>("perception.rig");
  const auto& options = cfg.site_visit.autopilot;
  const bool use_camera = options.perception != "none";
  if (use_camera && camera_options.source == "none") {
    throw core::InputError(file.source(), "camera.source",
                           "control.autopilot.perception is '" + options.perception + "' but there is no camera (source none)");
  }

  const std::string route_path = core::resolve_project_file(a.route.empty() ? drive.route : a.route).string();
  const navigation::Corridor corridor(navigation::load_rddf(route_path));
  const navigation::SpeedProfile profile(corridor, cfg.speed_profile);
  const auto protocol = drivers::AtvProtocol::load(core::resolve_project_file(can_options.dbc).string());

  core::SteadyClock clock;
  std::optional<perception::RigInput> rig;
  control::CameraRig camera_rig;
  if (use_camera) {
    rig = perception::RigInput::load(rig_options);
    camera_rig = {rig->geometry(), rig->mount(), rig->transposed()};
  }
  drivers::SerialPortStream gps_port(serial);
  auto can = drivers::open_can_bus(can_options.bus, clock);
  std::unique_ptr<drivers::CameraSource> camera = use_camera ? drivers::open_camera(camera_options, clock) : nullptr;

  std::unique_ptr<sim::TrialLogWriter> log;
  if (!a.record.empty()) log = std::make_unique<sim::TrialLogWriter>(a.record, navigation::format_rddf(corridor.route()), serial.baud);
  drivers::ByteStream& gps = log ? log->tap_gps(gps_port, clock) : gps_port;
  drivers::CanBus& bus = log ? log->tap_can(*can, clock) : *can;
  control::Autopilot autopilot(corridor, profile, protocol, bus, gps, clock, camera_rig, options);

  std::cerr << fmt::format("drive: {} ({:.1f} m), GPS {} at {} baud, CAN {}, camera {}, perception {}{}\n",
                           route_path, corridor.length_m(), serial.device, serial.baud, can->name(),
                           camera ? camera->name() : "none", options.perception,
                           log ? ", recording to " + a.record : std::string());

  // The camera thread.
  FrameMailbox mailbox;
  std::atomic<bool> stop_camera{false};
  std::optional<control::StereoFrontEnd> front_end;
  std::thread camera_thread;
  if (camera) {
    front_end.emplace(camera_rig, options.perception, options.dense, options.sparse, options.supervisor.black_mean_max);
    camera_thread = std::thread(camera_loop, std::ref(*camera), std::cref(*rig), std::ref(*front_end), std::ref(mailbox),
                                std::cref(stop_camera), log.get());
  }

  g_signals.store(0);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const auto period = std::chrono::duration<double>(1.0 / drive.control_rate_hz);
  auto next = std::chrono::steady_clock::now();
  std::vector<sim::ReplayCycle> cycles;
  std::string end_reason, camera_ended;
  bool completed = false, camera_end_reported = false;
  double stop_requested_s = -1.0, standing_since_s = -1.0, next_status_s = 0.0, last_frame_count_s = 0.0;
  std::uint64_t overruns = 0, frames_used = 0, frames_at_last_status = 0;
  double camera_fps = 0.0;
  control::ActuatorCommand cmd;
  for (;;) {
    std::this_thread::sleep_until(next);
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    if (std::chrono::steady_clock::now() > next) {  // a cycle late: do not try to catch up
      ++overruns;
      next = std::chrono::steady_clock::now();
    }
    const double t = clock.now_s();

    if (camera) {
      std::optional<control::FrameResult> frame;
      {
        std::lock_guard lock(mailbox.mutex);
        frame.swap(mailbox.result);
        if (!mailbox.ended.empty() && camera_ended.empty()) camera_ended = mailbox.ended;
      }
      if (frame) {
        autopilot.on_frame(*frame);
        ++frames_used;
      }
      if (!camera_ended.empty() && !camera_end_reported) {
        std::cerr << "drive: camera stopped: " << camera_ended << "\n";
        camera_end_reported = true;
      }
    }

    // Ending: a signal or the duration asks the supervisor for a controlled stop.
    const int signals = g_signals.load();
    if (signals >= 2) {
      end_reason = "interrupted twice: exit without waiting for the stop";
      break;
    }
    if (stop_requested_s < 0.0 && (signals == 1 || (a.duration_s > 0.0 && t >= a.duration_s))) {
      const std::string why = signals == 1 ? (g_last_signal.load() == SIGTERM ? "terminated (SIGTERM)" : "interrupted (SIGINT)")
                                           : fmt::format("--duration {} s reached", a.duration_s);
      autopilot.request_stop(why);
      stop_requested_s = t;
      end_reason = why;
      std::cerr << "drive: " << why << ": stopping\n";
    }

    cmd = autopilot.step();
    const auto& st = autopilot.status();
    sim::ReplayCycle c;
    c.command = cmd;
    c.pose = st.pose;
    c.mode = !st.pose ? "no pose" : !st.heading_known ? "crawl" : st.decision ? navigation::to_string(st.decision->mode) : "route";
    if (st.decision) c.reason = st.decision->reason;
    if (log) log->control_cycle(cmd, c.mode);
    cycles.push_back(std::move(c));

    if (drive.status_period_s > 0.0 && t >= next_status_s) {
      if (t > last_frame_count_s) camera_fps = double(frames_used - frames_at_last_status) / (t - last_frame_count_s);
      frames_at_last_status = frames_used;
      last_frame_count_s = t;
      std::cerr << status_line(t, autopilot, cmd, corridor.length_m(), camera_fps, camera != nullptr) << "\n";
      next_status_s = t + drive.status_period_s;
    }

    const bool standing = st.wheel_speed_mps <= drive.standing_speed_mps && st.feedback.has_value();
    standing_since_s = standing ? (standing_since_s < 0.0 ? t : standing_since_s) : -1.0;
    if (st.follower.finished && standing) {
      completed = true;
      end_reason = "route complete";
      break;
    }
    if (stop_requested_s >= 0.0 && ((standing && st.supervisor.state == control::SupervisorState::kStopped) ||
                                    t - stop_requested_s >= drive.stop_timeout_s)) {
      if (!standing) end_reason += fmt::format("; still moving {:.0f} s after the stop request", drive.stop_timeout_s);
      break;
    }
    if (st.supervisor.state == control::SupervisorState::kDisabled && standing && t - standing_since_s >= drive.stood_for_good_s) {
      end_reason = "stopped for good: " + st.supervisor_reason;
      break;
    }
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  stop_camera.store(true);
  if (camera_thread.joinable()) camera_thread.join();

  const double t_end = clock.now_s();
  const auto& st = autopilot.status();
  nlohmann::json sup_log = nlohmann::json::array();
  for (const auto& e : autopilot.supervisor().log()) {
    sup_log.push_back({{"t_s", e.t_s}, {"from", control::to_string(e.from)}, {"to", control::to_string(e.to)},
                       {"cause", control::to_string(e.cause)}, {"reason", e.reason}});
  }
  const auto health = can->health();
  nlohmann::json summary{
      {"route", route_path},
      {"route_length_m", corridor.length_m()},
      {"completed", completed},
      {"end_reason", end_reason},
      {"time_s", t_end},
      {"final_station_m", st.follower.station_m},
      {"cycles", cycles.size()},
      {"cycle_overruns", overruns},
      {"gps_fixes", st.gps_fixes},
      {"can_bus", can->name()},
      {"can_frames_sent", health.tx_frames},
      {"can_frames_received", health.rx_frames},
      {"control_cycles_sent", st.control_cycles_sent},
      {"send_failures", st.send_failures},
      {"camera", camera ? camera->name() : "none"},
      {"frames_used", frames_used},
      {"frames_dropped", mailbox.dropped},
      {"camera_errors", mailbox.errors},
      {"camera_last_error", mailbox.last_error},
      {"camera_stopped", camera_ended},
      {"supervisor_state", control::to_string(st.supervisor.state)},
      {"supervisor_log", sup_log},
  };
  if (log) {
    sim::TrialLogManifest m;
    m.clock = "system";
    m.config_yaml = config_text(a.config);
    m.rig = camera_rig;
    m.camera_layout = "pair";  // the rectified pairs perception matched (rig.transposed for the mirror box's)
    m.versions = sim::build_versions();
    log->finish(m);
    summary["log"] = a.record;
  }
  if (!a.out.empty()) {
    const fs::path out = a.out;
    fs::create_directories(out);
    const auto track = write_estimated_track(
        out, corridor, cycles,
        fmt::format("drive: {} ({}), {:.0f} s", fs::path(route_path).filename().string(), end_reason, t_end), "estimated track");
    summary["distance_m"] = track.distance_m;
    summary["corridor_exits"] = track.corridor_exits;
    write_text(out / "summary.json", summary.dump(2) + "\n");
  }
  if (a.json) {
    std::cout << summary.dump() << "\n";
  } else {
    std::cout << fmt::format("drive: {} after {:.1f} s at station {:.1f} of {:.1f} m; {} cycles ({} late), {} GPS fixes, {} frames\n",
                             end_reason, t_end, st.follower.station_m, corridor.length_m(), cycles.size(), overruns,
                             st.gps_fixes, frames_used);
  }
  if (!completed) exit_code = 3;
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
  c->add_option("--duration", args.duration_s, "stop (controlled) after this many seconds; 0 = until the route is done")
      ->check(CLI::NonNegativeNumber);
  c->add_flag("--json", args.json, "print the summary as JSON on stdout");
  c->callback([] { run_drive(args); });
}

}  // namespace sleipnir::apps
