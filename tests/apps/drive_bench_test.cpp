// The bench test of issue 8: `sleipnir drive` in real time against the emulated GPS receiver and
// actuator ECU (`sleipnir sim bench`) through pseudo-terminals, the GPS on its serial line and the
// CAN bus through an slcan adapter, the way a team tests on a bench before the vehicle. Two
// processes on the steady clock, as on the vehicle: a short course driven to its end, the run
// recorded and replayed; a GPS dropout and a CAN loss ridden out; a drive stopped by Ctrl-C;
// e-stop DISABLE; the camera going away.

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "foxglove_check.hpp"
#include "run_command.hpp"

extern char** environ;

namespace {

using sleipnir::testing::run_command;
namespace fs = std::filesystem;

const std::string kBin = SLEIPNIR_BINARY;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sleipnir-drive-bench-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// The first two waypoints of the shipped course: 35 m east at 10 mph.
fs::path short_route(const fs::path& dir) {
  std::ifstream in("routes/site_visit.rddf");
  std::string a, b;
  std::getline(in, a);
  std::getline(in, b);
  const fs::path p = dir / "short.rddf";
  std::ofstream(p) << a << "\n" << b << "\n";
  return p;
}

std::string read_all(const fs::path& p) {
  std::stringstream ss;
  ss << std::ifstream(p).rdbuf();
  return ss.str();
}

/// `sleipnir sim bench` in the background; its JSON summary is read when it ends.
class BenchProcess {
 public:
  /// The bench ends when the vehicle has stood 2 s at the end of the route, or after duration_s.
  /// Waits (up to a minute, for a loaded machine) for the bench to write drive.yaml.
  BenchProcess(const fs::path& dir, const fs::path& route, double duration_s, const std::string& extra = "")
      : config_(dir / "drive.yaml"), pid_file_(dir / "bench.pid") {
    // The shell's pid is the bench's once it execs: stop() signals it.
    const std::string cmd = "echo $$ >" + pid_file_.string() + "; exec " + kBin + " sim bench --route " + route.string() +
                            " --write-config " + config_.string() + " --duration " + std::to_string(duration_s) +
                            " --json " + extra + " 2>" + (dir / "bench.err").string();
    pipe_ = ::popen(cmd.c_str(), "r");
    for (int i = 0; i < 1200 && !fs::exists(config_); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  /// SIGINT: the bench stops now and writes its summary (finish() reads it).
  void stop() const {
    std::ifstream in(pid_file_);
    pid_t pid = -1;
    if (in >> pid && pid > 0) ::kill(pid, SIGINT);
  }
  ~BenchProcess() {
    if (pipe_) finish();
  }
  bool ready() const { return pipe_ && fs::exists(config_); }
  const fs::path& config() const { return config_; }
  /// Waits for the bench to end.
  nlohmann::json finish() {
    std::string out;
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, pipe_)) > 0) out.append(buf, n);
    ::pclose(pipe_);
    pipe_ = nullptr;
    return nlohmann::json::parse(out, nullptr, false);
  }

 private:
  fs::path config_, pid_file_;
  FILE* pipe_ = nullptr;
};

/// `sleipnir drive` as a child we can signal: stdout and stderr go to files in `dir`.
struct DriveProcess {
  pid_t pid = -1;
  DriveProcess(const fs::path& dir, const std::string& args) {
    const std::string cmd = "exec " + kBin + " drive " + args + " >" + (dir / "drive.out").string() + " 2>" +
                            (dir / "drive.err").string();
    const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
    if (::posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0) pid = -1;
  }
  int wait() {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

/// The JSON summary: the last line of the output that is an object (stderr's lines come before it).
nlohmann::json last_json(const std::string& output) {
  std::istringstream in(output);
  std::string line;
  nlohmann::json j;
  while (std::getline(in, line)) {
    if (!line.empty() && line.front() == '{') j = nlohmann::json::parse(line, nullptr, false);
  }
  return j;
}

bool logged(const nlohmann::json& summary, const std::string& cause) {
  for (const auto& e : summary["supervisor_log"])
    if (e["cause"] == cause) return true;
  return false;
}

TEST(DriveBench, DrivesAShortCourseToItsEndAndTheRecordingReplays) {
  const auto dir = temp_dir("course");
  const auto route = short_route(dir);
  BenchProcess bench(dir, route, 60.0);
  ASSERT_TRUE(bench.ready()) << read_all(dir / "bench.err");
  const auto r = run_command("timeout 90 " + kBin + " drive --config " + bench.config().string() + " --route " + route.string() +
                             " --json --out " + (dir / "out").string() + " --record " + (dir / "log").string());
  const auto b = bench.finish();
  ASSERT_EQ(r.exit_code, 0) << r.output << read_all(dir / "bench.err");
  const auto d = last_json(r.output);
  ASSERT_TRUE(d.is_object()) << r.output;
  EXPECT_TRUE(d["completed"].get<bool>()) << d.dump(2);
  EXPECT_EQ(d["end_reason"], "route complete");
  EXPECT_EQ(d["send_failures"], 0);
  EXPECT_LE(d["cycle_overruns"].get<int>(), d["cycles"].get<int>() / 20) << "the 20 Hz loop keeps its rate";
  EXPECT_GT(d["gps_fixes"].get<int>(), 50) << "10 Hz NCT fixes over the serial line";
  EXPECT_TRUE(logged(d, "none")) << "the supervisor let the vehicle run: " << d["supervisor_log"].dump();
  EXPECT_EQ(d["corridor_exits"], 0);

  // The emulated vehicle's truth: at the end, standing, never outside the corridor.
  ASSERT_TRUE(b.is_object()) << read_all(dir / "bench.err");
  EXPECT_TRUE(b["reached_end"].get<bool>()) << b.dump(2);
  EXPECT_EQ(b["corridor_exits"], 0);
  EXPECT_LT(b["max_abs_lateral_offset_m"].get<double>(), 0.5);
  EXPECT_GT(b["distance_m"].get<double>(), 30.0);
  EXPECT_EQ(b["can"]["frames_to_bus"], d["can_frames_sent"]) << "every frame drive sent crossed the slcan line";
  EXPECT_TRUE(fs::file_size(dir / "out/track.png") > 5000);

  // The log replays on the bench: a control cycle for each of the vehicle's, commands close to its.
  const auto rep = run_command(kBin + " replay " + (dir / "log").string() + " --json --out " + (dir / "replay").string() +
                               "");
  ASSERT_EQ(rep.exit_code, 0) << rep.output;
  const auto j = last_json(rep.output);
  EXPECT_EQ(j["clock"], "system");
  EXPECT_EQ(j["cycles"], d["cycles"]);
  EXPECT_GT(j["final_station_m"].get<double>(), 30.0);
  // Cycle by cycle (the replay's track.csv against the log's control.csv, by time): a live stack
  // read its clock a little later inside each cycle than the cycle's time, so commands agree to
  // within a thousandth, save where an event fell right at a deadline in one run and not the other.
  std::map<std::string, std::array<double, 3>> logged_cmd;
  {
    std::ifstream in(dir / "log/control.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string t, sa, sb, sc;
      std::getline(ss, t, ',');
      std::getline(ss, sa, ',');
      std::getline(ss, sb, ',');
      std::getline(ss, sc, ',');
      logged_cmd[t] = {std::stod(sa), std::stod(sb), std::stod(sc)};
    }
  }
  std::ifstream in(dir / "replay/track.csv");
  std::string line;
  std::getline(in, line);
  int compared = 0, close = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; f.size() < 9 && std::getline(ss, x, ',');) f.push_back(x);
    const auto it = logged_cmd.find(f[0]);
    ASSERT_NE(it, logged_cmd.end()) << "a replayed cycle at a time the log has: " << f[0];
    ++compared;
    const auto& [steer, throttle, brake] = it->second;
    if (std::abs(std::stod(f[6]) - steer) < 1e-3 && std::abs(std::stod(f[7]) - throttle) < 1e-3 &&
        std::abs(std::stod(f[8]) - brake) < 1e-3) {
      ++close;
    }
  }
  EXPECT_GT(compared, 200);
  EXPECT_GE(close, compared * 95 / 100) << close << " of " << compared << " cycles within 0.001: " << j.dump(2);
}

/// The station of the last status line `sleipnir drive` wrote to `err` ("drive 4.0 s | station
/// 12.3 / 98.0 m | ..."), -1 before the first.
double last_status_station_m(const fs::path& err) {
  std::ifstream in(err);
  double station = -1.0;
  for (std::string line; std::getline(in, line);) {
    const auto at = line.find("| station ");
    if (line.rfind("drive ", 0) == 0 && at != std::string::npos) station = std::atof(line.c_str() + at + 10);
  }
  return station;
}

/// The first entry of the supervisor's log with `cause` going to `to`, at or after t_s; -1 if none.
double first_entry(const nlohmann::json& summary, const std::string& cause, const std::string& to, double after_s = 0.0) {
  for (const auto& e : summary["supervisor_log"])
    if (e["cause"] == cause && e["to"] == to && e["t_s"].get<double>() >= after_s) return e["t_s"].get<double>();
  return -1.0;
}

TEST(DriveBench, CtrlCBringsTheVehicleToAControlledStop) {
  // Interrupted once drive's own status line says it is 12 m along (not after a fixed time: a
  // busy machine starts the processes later), then the bench is stopped once drive has ended.
  const auto dir = temp_dir("sigint");
  const fs::path route = "routes/site_visit.rddf";
  BenchProcess bench(dir, route, 120.0);
  ASSERT_TRUE(bench.ready()) << read_all(dir / "bench.err");
  DriveProcess drive(dir, "--config " + bench.config().string() + " --route " + route.string() + " --json");
  ASSERT_GT(drive.pid, 0);
  // Status lines come every second; a minute is for a machine that is very busy indeed.
  double station = -1.0;
  for (int i = 0; i < 1200 && (station = last_status_station_m(dir / "drive.err")) < 12.0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_GE(station, 12.0) << read_all(dir / "drive.err");
  ::kill(drive.pid, SIGINT);
  const int code = drive.wait();
  bench.stop();
  const auto d = nlohmann::json::parse(read_all(dir / "drive.out"), nullptr, false);
  EXPECT_EQ(code, 3) << read_all(dir / "drive.err");
  ASSERT_TRUE(d.is_object()) << read_all(dir / "drive.err");
  EXPECT_EQ(d["end_reason"], "interrupted (SIGINT)");
  EXPECT_FALSE(d["completed"].get<bool>());
  EXPECT_EQ(d["supervisor_state"], "stopped");
  // The controlled stop, on drive's clock: the operator's stop, then standing within the stop's
  // limit from the course's 10 mph (4.47 m/s at 2 m/s^2, plus the margin). On a busy machine the
  // vehicle may already be stopping for another cause (a stalled cycle lets the ECU's command
  // timeout brake), so the operator's entry may go to stopping or straight to stopped.
  double stopping = -1.0;
  for (const auto& e : d["supervisor_log"]) {
    if (e["cause"] == "operator_stop") {
      stopping = e["t_s"].get<double>();
      break;
    }
  }
  ASSERT_GT(stopping, 0.0) << d["supervisor_log"].dump();
  const double stopped = first_entry(d, "operator_stop", "stopped", stopping);
  ASSERT_GE(stopped, stopping) << d["supervisor_log"].dump();
  EXPECT_LE(stopped - stopping, 4.47 / 2.0 + 1.0) << d["supervisor_log"].dump();
  const auto b = bench.finish();
  ASSERT_TRUE(b.is_object()) << read_all(dir / "bench.err");
  EXPECT_FALSE(b["reached_end"].get<bool>());
  EXPECT_GT(b["distance_m"].get<double>(), 10.0) << "it was under way when interrupted";
  EXPECT_DOUBLE_EQ(b["final"]["speed_mps"].get<double>(), 0.0);
  std::string err = read_all(dir / "drive.err");
  EXPECT_NE(err.find("drive: interrupted (SIGINT): stopping"), std::string::npos) << err;
  EXPECT_NE(err.find("stopping: operator stop: interrupted (SIGINT)"), std::string::npos) << "the status line says why: " << err;
}


TEST(DriveBench, StopsForAGpsDropoutAndACanLossAndRecoversToFinish) {
  // Drills on the bench's clock (drive starts a few tenths of a second later): the receiver goes
  // quiet for 1.5 s, later the CAN line drops every frame for 0.5 s (the ECU latches a fault).
  const auto dir = temp_dir("drills");
  const auto route = short_route(dir);
  BenchProcess bench(dir, route, 60.0, "--faults gps_dropout@5+1.5,can_loss@13+0.5");
  ASSERT_TRUE(bench.ready()) << read_all(dir / "bench.err");
  const auto r = run_command("timeout 90 " + kBin + " drive --config " + bench.config().string() + " --route " + route.string() +
                             " --json");
  const auto b = bench.finish();
  const auto d = last_json(r.output);
  ASSERT_TRUE(d.is_object()) << r.output;
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(d["end_reason"], "route complete");
  // The drill's 5 s on drive's clock (both summaries give their clock's origin on
  // CLOCK_MONOTONIC; drive starts later, by how much depends on the machine's load), and the
  // first GPS stop from then on (a busy machine may have lost a fix before it).
  ASSERT_TRUE(b.is_object());
  const double dropout_s = 5.0 + b["start_monotonic_s"].get<double>() - d["clock_origin_monotonic_s"].get<double>();
  const double gps_stop = first_entry(d, "gps_timeout", "stopping", dropout_s);
  ASSERT_GT(gps_stop, dropout_s) << dropout_s << " " << d["supervisor_log"].dump();
  const double gps_resume = first_entry(d, "none", "running", gps_stop);
  EXPECT_GT(gps_resume, gps_stop) << "it resumed once the fixes came back: " << d["supervisor_log"].dump();
  const double can_stop = first_entry(d, "can_timeout", "stopping", gps_resume);
  ASSERT_GT(can_stop, gps_resume) << d["supervisor_log"].dump();
  EXPECT_GT(first_entry(d, "none", "running", can_stop), can_stop)
      << "the ECU's latched fault was reset over slcan and the vehicle went on: " << d["supervisor_log"].dump();
  ASSERT_TRUE(b.is_object());
  EXPECT_TRUE(b["reached_end"].get<bool>()) << b.dump(2);
  EXPECT_EQ(b["faults_injected"], 2);
}

TEST(DriveBench, EstopDisableEndsTheRunForGood) {
  const auto dir = temp_dir("disable");
  const auto route = short_route(dir);
  BenchProcess bench(dir, route, 14.0, "--faults estop_disable@6");
  ASSERT_TRUE(bench.ready()) << read_all(dir / "bench.err");
  const auto r = run_command("timeout 60 " + kBin + " drive --config " + bench.config().string() + " --route " + route.string() +
                             " --json");
  const auto b = bench.finish();
  EXPECT_EQ(r.exit_code, 3) << r.output;
  const auto d = last_json(r.output);
  ASSERT_TRUE(d.is_object()) << r.output;
  EXPECT_EQ(d["end_reason"], "stopped for good: e-stop DISABLE");
  EXPECT_EQ(d["supervisor_state"], "disabled");
  ASSERT_TRUE(b.is_object());
  EXPECT_FALSE(b["reached_end"].get<bool>());
  EXPECT_DOUBLE_EQ(b["final"]["speed_mps"].get<double>(), 0.0);
}

TEST(DriveBench, TheCameraGoingAwayStopsTheVehicle) {
  // A folder of 3 s of frames for a small mirror box: when it ends, the supervisor's camera
  // watchdog stops the vehicle; the run then ends by --duration.
  const auto dir = temp_dir("camera");
  const auto route = short_route(dir);
  fs::create_directories(dir / "frames");
  cv::RNG rng(7);
  for (int i = 0; i < 30; ++i) {
    cv::Mat f(256, 320, CV_8UC1);
    rng.fill(f, cv::RNG::UNIFORM, 40, 200);
    ASSERT_TRUE(cv::imwrite((dir / "frames" / cv::format("%03d.png", i)).string(), f));
  }
  std::ofstream(dir / "rig.yaml") << "%YAML:1.0\n---\nrig: mirror_box\nframe_width: 320\nframe_height: 256\n"
                                     "fx: 300.\nfy: 300.\ncx: 160.\ncy: 64.\nbaseline_m: 0.30\n";
  BenchProcess bench(dir, route, 12.0);
  ASSERT_TRUE(bench.ready()) << read_all(dir / "bench.err");
  std::string cfg = read_all(bench.config());
  cfg = cfg.substr(0, cfg.find("camera:"));
  cfg += "camera:\n  source: \"folder:" + (dir / "frames").string() + "\"\n  rate_hz: 10\nperception:\n  rig:\n    file: \"" +
         (dir / "rig.yaml").string() + "\"\ncontrol:\n  autopilot:\n    perception: \"dense\"\n";
  std::ofstream(dir / "camera.yaml") << cfg;
  const auto r = run_command("timeout 60 " + kBin + " drive --config " + (dir / "camera.yaml").string() + " --route " +
                             route.string() + " --duration 8 --json --record " + (dir / "log").string());
  bench.finish();
  const auto d = last_json(r.output);
  ASSERT_TRUE(d.is_object()) << r.output;
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_GE(d["frames_used"].get<int>() + d["frames_dropped"].get<int>(), 25) << "the folder played at 10 Hz";
  EXPECT_TRUE(logged(d, "camera_timeout")) << d["supervisor_log"].dump();
  EXPECT_NE(r.output.find("camera stopped: folder:"), std::string::npos) << r.output;
  EXPECT_EQ(d["supervisor_state"], "stopped");

  // The log holds each pair as perception matched it (the mirror box's transposed views), and replays.
  std::ifstream frames(dir / "log/frames.csv");
  std::string line;
  int logged_frames = -1;
  while (std::getline(frames, line)) ++logged_frames;
  EXPECT_EQ(logged_frames, d["frames_used"].get<int>() + d["frames_dropped"].get<int>());
  const cv::Mat first = cv::imread((dir / "log/frames/000000_left.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(first.size(), cv::Size(128, 320)) << "the upper view, transposed";
  const auto rep = run_command(kBin + " replay " + (dir / "log").string() + " --json --out " + (dir / "replay").string());
  ASSERT_EQ(rep.exit_code, 0) << rep.output;
  const auto j = last_json(rep.output);
  EXPECT_EQ(j["frames"].get<int>(), logged_frames);
  EXPECT_EQ(j["cycles"], d["cycles"]);
}

}  // namespace

TEST(DriveBench, AViewerThatNeverReadsCostsTheControlLoopNothing) {
  // `drive --view` with the camera in the loop (a folder of noise frames: large pictures) and a
  // Foxglove viewer that subscribes to every topic and then reads nothing: its messages are
  // dropped at the server, the 20 Hz loop keeps its rate (issue 17).
  const std::string peers = sleipnir::testing::foxglove_check_missing();
  if (!peers.empty()) GTEST_SKIP() << peers;
  const auto dir = temp_dir("stalled-view");
  const auto route = short_route(dir);
  fs::create_directories(dir / "frames");
  cv::RNG rng(11);
  for (int i = 0; i < 150; ++i) {
    cv::Mat f(256, 320, CV_8UC1);
    rng.fill(f, cv::RNG::UNIFORM, 40, 200);
    ASSERT_TRUE(cv::imwrite((dir / "frames" / cv::format("%03d.png", i)).string(), f));
  }
  std::ofstream(dir / "rig.yaml") << "%YAML:1.0\n---\nrig: mirror_box\nframe_width: 320\nframe_height: 256\n"
                                     "fx: 300.\nfy: 300.\ncx: 160.\ncy: 64.\nbaseline_m: 0.30\n";
  BenchProcess bench(dir, route, 25.0);
  ASSERT_TRUE(bench.ready()) << read_all(dir / "bench.err");
  std::string cfg = read_all(bench.config());
  cfg = cfg.substr(0, cfg.find("camera:"));
  cfg += "camera:\n  source: \"folder:" + (dir / "frames").string() + "\"\n  rate_hz: 10\nperception:\n  rig:\n    file: \"" +
         (dir / "rig.yaml").string() + "\"\ncontrol:\n  autopilot:\n    perception: \"dense\"\n"
         "telemetry:\n  view:\n    max_queued_kib: 256\n    send_buffer_kib: 32\n";
  std::ofstream(dir / "view.yaml") << cfg;
  const int port = 20000 + int(::getpid() % 20000);
  DriveProcess drive(dir, "--config " + (dir / "view.yaml").string() + " --route " + route.string() +
                              " --duration 12 --json --view 127.0.0.1:" + std::to_string(port));
  ASSERT_GT(drive.pid, 0);
  // The stalled viewer, as soon as drive listens.
  sleipnir::testing::NodeResult v;
  for (int attempt = 0; attempt < 100; ++attempt) {
    v = sleipnir::testing::run_foxglove_check("view_client.js", "ws://127.0.0.1:" + std::to_string(port) + " --stall 10 --timeout 30");
    if (v.json.is_object() && !v.json["server"].is_null()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const int rc = drive.wait();
  bench.finish();
  const auto d = last_json(read_all(dir / "drive.out"));
  ASSERT_TRUE(d.is_object()) << read_all(dir / "drive.err");
  EXPECT_EQ(rc, 3) << "ended by --duration";
  ASSERT_TRUE(v.json.is_object()) << v.output;
  EXPECT_GE(v.json["channels"].size(), 20u) << "the viewer subscribed to every topic";
  EXPECT_GE(d["view"]["viewers_connected"].get<int>(), 1) << d.dump(2);
  EXPECT_GT(d["view"]["messages_dropped"].get<int>(), 0) << "the viewer's messages were dropped: " << d["view"].dump();
  EXPECT_GT(d["frames_used"].get<int>(), 50);
  // The loop kept its rate: the same allowance as every real-time test on this machine.
  EXPECT_LE(d["cycle_overruns"].get<int>(), d["cycles"].get<int>() / 20) << d.dump(2);
  std::printf("  stalled viewer: %d of %d cycles late, %d view messages dropped, %d images dropped\n", d["cycle_overruns"].get<int>(),
              d["cycles"].get<int>(), d["view"]["messages_dropped"].get<int>(), d["images_dropped"].get<int>());
}
