#include "sleipnir/record/log.hpp"
#include "sleipnir/record/replay.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"
#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/eval/site_visit.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/navigation/route_section.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"
#include "test_data.hpp"

namespace sleipnir::record {
namespace {

using namespace sleipnir::eval;

namespace fs = std::filesystem;

struct Recorded {
  fs::path dir;
  SiteVisitResult live;
};

std::string site_visit_text() {
  return core::read_text_file(sleipnir::testing::project_root() / "routes/site_visit.rddf");
}

// A short site-visit trial with the camera in the loop, logged; `section` drives a part of the course.
Recorded record_trial(const std::string& name, const SiteVisitOptions& o, std::optional<std::pair<double, double>> section = {},
                      LogOptions log_options = {}, control::StackObserver* observer = nullptr) {
  const std::string text = site_visit_text();
  const auto full = navigation::parse_rddf(text, "site_visit.rddf");
  const navigation::Corridor c(section ? navigation::route_section(navigation::Corridor(full), section->first, section->second) : full);
  const navigation::SpeedProfile profile(c, {});
  Recorded r;
  r.dir = fs::temp_directory_path() / ("sleipnir-log-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(r.dir);
  LogManifest m;
  m.seed = 3;
  const sim::StereoRenderer camera(trial_camera(o, 3));
  m.rig = {camera.geometry(), o.camera.mount, camera.mirror_box()};
  m.camera_layout = o.camera.layout;
  m.versions = build_versions();
  if (section) {
    m.route_from_station_m = section->first;
    m.route_distance_m = section->second;
  }
  m.overrides["perception"] = control::to_string(o.autopilot.perception);
  LogWriter log(r.dir, m, text, log_options);
  const auto cans = place_cans(c, o.obstacles, 3);
  r.live = run_site_visit(c, profile, cans, o, 3, {}, &log, observer);
  log.finish();
  return r;
}

SiteVisitOptions short_trial() {
  SiteVisitOptions o;
  o.camera_scale = 0.25;
  o.raw_frame.enabled = false;  // the ideal views: no chessboard is found at 320 x 256 (the raw frame's log test runs at 0.5)
  o.camera_rate_hz = 5.0;
  o.time_limit_s = 8.0;
  return o;
}

ReplayResult replay(const Log& log, const control::AutopilotOptions& options, control::StackObserver* observer = nullptr) {
  const navigation::Corridor c(log_route(log));
  const navigation::SpeedProfile profile(c, {});
  return replay_log(log, c, profile, options, observer);
}

// Each frame's disparity image as the stack matched it.
struct DisparityTrace final : control::StackObserver {
  std::vector<cv::Mat> disparities;
  void on_camera_frame(double, const cv::Mat&, const cv::Mat&, const control::Autopilot& stack) override {
    disparities.push_back(stack.last_disparity().disparity.clone());
  }
};

bool same_bits(const cv::Mat& a, const cv::Mat& b) {  // NaN (unknown) included
  return a.size() == b.size() && a.type() == b.type() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

TEST(TrialLog, ReplayOfARecordedTrialSendsTheSameFrames) {
  const auto o = short_trial();
  const auto rec = record_trial("same", o);
  const auto log = Log::read(rec.dir);
  EXPECT_TRUE(log.clean_end);
  EXPECT_TRUE(log.cut.empty());
  EXPECT_EQ(log.cycles.size(), rec.live.track.size());
  EXPECT_EQ(log.frames.size(), std::size_t(rec.live.summary.frames));
  EXPECT_GT(log.gps_bytes.size(), 1000u);
  EXPECT_GT(log.can_rx.size(), 100u);
  EXPECT_GT(log.can_tx.size(), 100u);
  // The manifest's end says what the streams hold.
  ASSERT_TRUE(log.manifest.end_counts);
  EXPECT_EQ(*log.manifest.end_counts, log.counts());
  const auto r = replay(log, o.autopilot);
  EXPECT_TRUE(r.identical()) << r.sent_mismatches << " frames, " << r.command_mismatches << " commands differ";
  EXPECT_EQ(r.sent.size(), log.can_tx.size());
  EXPECT_EQ(r.frames, log.frames.size());
  // The stack drove (it is not a replay of standing still).
  ASSERT_TRUE(r.cycles.back().pose);
  EXPECT_GT(std::hypot(r.cycles.back().pose->east_m, r.cycles.back().pose->north_m), 10.0);

  // Another stack on the same log commands differently, and the comparison says so.
  auto other = o.autopilot;
  other.perception = control::Perception::kNone;
  const auto d = replay(log, other);
  EXPECT_FALSE(d.identical());
  EXPECT_GT(d.command_mismatches, 0u);
  fs::remove_all(rec.dir);
}

TEST(TrialLog, TheManifestIsWrittenFirstAndStreamsOnTheFlushPeriod) {
  const fs::path dir = fs::temp_directory_path() / ("sleipnir-log-first-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  LogOptions options;
  options.flush_period_s = 0.5;
  LogWriter log(dir, LogManifest::for_run("simulation", "", {}, "pair"), site_visit_text(), options);
  // Before any record: the manifest and the route are whole, and the log reads (empty).
  log.drain();
  auto early = Log::read(dir);
  EXPECT_FALSE(early.clean_end);
  EXPECT_TRUE(early.cycles.empty());
  EXPECT_EQ(core::read_text_file(dir / "route.rddf"), site_visit_text());
  control::ActuatorCommand cmd;
  for (int k = 0; k < 30; ++k) {  // 20 Hz for 1.5 s: written out at 0, 0.5 and 1.0 s
    cmd.t_s = k * 0.05;
    log.control_cycle(cmd, "vfh");
  }
  log.drain();
  const auto mid = Log::read(dir);
  EXPECT_EQ(mid.cycles.size(), 21u);  // t = 0 .. 1.0 s
  EXPECT_DOUBLE_EQ(mid.complete_to_s, 1.0);
  EXPECT_FALSE(mid.clean_end);
  ASSERT_FALSE(mid.cut.empty());
  EXPECT_NE(mid.cut[0].find("did not end cleanly"), std::string::npos) << mid.cut[0];
  log.finish();
  const auto end = Log::read(dir);
  EXPECT_TRUE(end.clean_end);
  EXPECT_EQ(end.cycles.size(), 30u);
  ASSERT_TRUE(end.manifest.end_t_s);
  EXPECT_DOUBLE_EQ(*end.manifest.end_t_s, 29 * 0.05);
  fs::remove_all(dir);
}

// A crash leaves each file cut at some byte. Whatever the cut, the log reads up to a checkpoint
// (a cycle's end), says what it left out, and replays exactly as far as it goes.
TEST(TrialLog, ALogCutAtAnyByteReadsToItsLastCheckpointAndReplaysExactly) {
  auto o = short_trial();
  o.time_limit_s = 5.0;
  LogOptions lo;
  lo.flush_period_s = 0.2;
  lo.sync = false;
  const auto rec = record_trial("cut", o, {}, lo);
  const auto whole = Log::read(rec.dir);
  std::mt19937 rng(20);
  const char* streams[] = {"gps.log", "gps_index.csv", "can_rx.log", "can_tx.log", "frames.csv", "control.csv", "checkpoints.csv"};
  for (int trial = 0; trial < 24; ++trial) {
    const fs::path cut_dir = rec.dir.string() + "-cut";
    fs::remove_all(cut_dir);
    fs::copy(rec.dir, cut_dir, fs::copy_options::recursive);
    // Every stream cut at a byte of its own (harsher than a crash, which cuts at most the last write).
    for (const char* name : streams) {
      const auto size = fs::file_size(cut_dir / name);
      std::uniform_int_distribution<std::uintmax_t> at(0, size);
      fs::resize_file(cut_dir / name, trial == 0 ? size - std::min<std::uintmax_t>(size, 1) : at(rng));
    }
    SCOPED_TRACE("cut " + std::to_string(trial));
    const auto log = Log::read(cut_dir);
    EXPECT_FALSE(log.clean_end);
    EXPECT_FALSE(log.cut.empty());
    EXPECT_LE(log.cycles.size(), whole.cycles.size());
    // The records kept are the log's own, from its start.
    for (std::size_t i = 0; i < log.cycles.size(); ++i) ASSERT_EQ(log.cycles[i].command.t_s, whole.cycles[i].command.t_s);
    if (!log.cycles.empty()) {
      EXPECT_LE(log.cycles.back().command.t_s, log.complete_to_s);
    }
    if (trial % 4 == 0) {  // replaying is the expensive part
      const auto r = replay(log, o.autopilot);
      EXPECT_TRUE(r.identical()) << r.sent_mismatches << " frames, " << r.command_mismatches << " commands differ after a cut at "
                                 << log.complete_to_s << " s";
      EXPECT_EQ(r.cycles.size(), log.cycles.size());
    }
    fs::remove_all(cut_dir);
  }
  fs::remove_all(rec.dir);
}

// A section of a route (`sim --from-station --distance`) is logged as the route file and the
// station range, so the replay drives the very same corridor.
TEST(TrialLog, ARouteSectionIsLoggedExactlyAndReplaysIdentically) {
  auto o = short_trial();
  o.autopilot.perception = control::Perception::kNone;
  o.obstacles.cans = 0;  // 20 m holds no two cans 30 m apart
  o.time_limit_s = 6.0;
  const auto rec = record_trial("section", o, std::pair{37.25, 20.0});
  const auto log = Log::read(rec.dir);
  const navigation::Corridor full(navigation::parse_rddf(site_visit_text(), "site_visit.rddf"));
  const auto live = navigation::route_section(full, 37.25, 20.0);
  const auto logged = log_route(log);
  ASSERT_EQ(logged.waypoints.size(), live.waypoints.size());
  for (std::size_t i = 0; i < live.waypoints.size(); ++i) {
    EXPECT_EQ(logged.waypoints[i].latitude_deg, live.waypoints[i].latitude_deg);  // bit for bit
    EXPECT_EQ(logged.waypoints[i].longitude_deg, live.waypoints[i].longitude_deg);
    EXPECT_EQ(logged.waypoints[i].lateral_boundary_offset_m, live.waypoints[i].lateral_boundary_offset_m);
    EXPECT_EQ(logged.waypoints[i].speed_limit_mps, live.waypoints[i].speed_limit_mps);
  }
  const auto r = replay(log, o.autopilot);
  EXPECT_TRUE(r.identical()) << r.sent_mismatches << " frames, " << r.command_mismatches << " commands differ";
  fs::remove_all(rec.dir);
}

// A trial on the raw mirror-box frame logs the rig it was rectified through, and the replay
// rectifies each raw frame through it: the very disparities the live stack matched. The ideal
// split of the same frames (what a log without its rig gives) is not what the stack saw.
TEST(TrialLog, ARawFrameTrialReplaysThroughItsLoggedRig) {
  auto o = short_trial();
  o.camera_scale = 0.5;  // the trial's chessboards are found at the shipped trial resolution
  o.time_limit_s = 3.0;
  o.raw_frame.enabled = true;
  DisparityTrace live;
  const auto rec = record_trial("raw", o, {}, {}, &live);
  auto log = Log::read(rec.dir);
  ASSERT_EQ(log.manifest.rig_file, "rig.yaml");
  EXPECT_TRUE(fs::is_regular_file(rec.dir / "rig.yaml"));
  ASSERT_GT(live.disparities.size(), 5u);

  DisparityTrace through_rig;
  const auto r = replay(log, o.autopilot, &through_rig);
  EXPECT_TRUE(r.identical()) << r.sent_mismatches << " frames, " << r.command_mismatches << " commands differ";
  ASSERT_EQ(through_rig.disparities.size(), live.disparities.size());
  for (std::size_t i = 0; i < live.disparities.size(); ++i)
    EXPECT_TRUE(same_bits(through_rig.disparities[i], live.disparities[i])) << "frame " << i;

  log.manifest.rig_file.clear();
  DisparityTrace split;
  replay(log, o.autopilot, &split);
  ASSERT_EQ(split.disparities.size(), live.disparities.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < live.disparities.size(); ++i) differ += !same_bits(split.disparities[i], live.disparities[i]);
  EXPECT_GT(differ, live.disparities.size() / 2) << "the ideal split matched as the calibrated rig did";
  fs::remove_all(rec.dir);
}

TEST(TrialLog, MalformedFilesNameTheFileAndLine) {
  auto o = short_trial();
  o.time_limit_s = 3.0;
  const auto rec = record_trial("bad", o);
  {  // the first frame's time, within the log's checkpoints
    std::string text = core::read_text_file(rec.dir / "frames.csv");
    const auto row = text.find('\n') + 1;
    text.replace(row, text.find(',', row) - row, "1.5x");
    core::write_text(rec.dir / "frames.csv", text);
  }
  try {
    Log::read(rec.dir);
    ADD_FAILURE() << "accepted a bad time";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frames.csv:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'1.5x' is not a number"), std::string::npos) << e.what();
  }
  fs::remove(rec.dir / "manifest.json");
  try {
    Log::read(rec.dir);
    ADD_FAILURE() << "read a folder without a manifest";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.json: missing: not a log directory"), std::string::npos) << e.what();
  }
  // A log does not overwrite another.
  std::ofstream(rec.dir / "manifest.json") << "{}";
  EXPECT_THROW(LogWriter(rec.dir, LogManifest{}, ""), core::InputError);
  try {
    Log::read(rec.dir);
    ADD_FAILURE() << "accepted an empty manifest";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.json:format"), std::string::npos) << e.what();
  }
  fs::remove_all(rec.dir);
}

// A write that fails (a full disk) stops the log, not the run, and finish() names the file.
TEST(TrialLog, AFailedWriteStopsTheLogAndFinishSaysWhy) {
  const fs::path dir = fs::temp_directory_path() / ("sleipnir-log-full-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // can_tx.log has no header: the first frame sent is its first write, onto a full disk.
  fs::create_symlink("/dev/full", dir / "can_tx.log");
  LogOptions options;
  options.flush_period_s = 0.0;
  LogWriter log(dir, LogManifest::for_run("simulation", "", {}, "pair"), "", options);
  core::SimClock clock;
  drivers::MemoryCanNetwork bus(clock);
  auto node = bus.attach("computer");
  auto& tapped = log.tap_can(*node, clock);
  drivers::CanFrame f;
  f.id = 0x100;
  f.dlc = 1;
  EXPECT_EQ(tapped.send(f), drivers::CanStatus::kOk);
  control::ActuatorCommand cmd;
  log.control_cycle(cmd, "vfh");  // no throw: the run goes on
  log.drain();
  EXPECT_NE(log.error().find("can_tx.log"), std::string::npos) << log.error();
  log.control_cycle(cmd, "vfh");
  try {
    log.finish();
    ADD_FAILURE() << "finish() did not report the failed write";
  } catch (const core::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
  // A log folder that cannot be made at all is an IoError at the start.
  EXPECT_THROW(LogWriter("/proc/sleipnir-no-such-log", LogManifest{}, ""), core::IoError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sleipnir::record
