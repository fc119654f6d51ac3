#include "sleipnir/record/log.hpp"
#include "sleipnir/record/replay.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/eval/site_visit.hpp"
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

// A short site-visit trial with the camera in the loop, logged.
Recorded record_trial(const std::string& name, const SiteVisitOptions& o) {
  const navigation::Corridor c(navigation::load_rddf((sleipnir::testing::project_root() / "routes/site_visit.rddf").string()));
  const navigation::SpeedProfile profile(c, {});
  Recorded r;
  r.dir = fs::temp_directory_path() / ("sleipnir-log-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(r.dir);
  LogWriter log(r.dir, navigation::format_rddf(c.route()), 57600);
  const auto cans = place_cans(c, o.obstacles, 3);
  r.live = run_site_visit(c, profile, cans, o, 3, {}, &log);
  LogManifest m;
  m.seed = 3;
  const sim::StereoRenderer camera(trial_camera(o, 3));
  m.rig = {camera.geometry(), o.camera.mount, camera.mirror_box()};
  m.camera_layout = o.camera.layout;
  m.versions = build_versions();
  log.finish(m);
  return r;
}

SiteVisitOptions short_trial() {
  SiteVisitOptions o;
  o.camera_scale = 0.25;
  o.camera_rate_hz = 5.0;
  o.time_limit_s = 8.0;
  return o;
}

ReplayResult replay(const Log& log, const control::AutopilotOptions& options) {
  const navigation::Corridor c(navigation::load_rddf((log.dir / "route.rddf").string()));
  const navigation::SpeedProfile profile(c, {});
  return replay_log(log, c, profile, options);
}

TEST(TrialLog, ReplayOfARecordedTrialSendsTheSameFrames) {
  const auto o = short_trial();
  const auto rec = record_trial("same", o);
  const auto log = Log::read(rec.dir);
  EXPECT_EQ(log.cycles.size(), rec.live.track.size());
  EXPECT_EQ(log.frames.size(), std::size_t(rec.live.summary.frames));
  EXPECT_GT(log.gps_bytes.size(), 1000u);
  EXPECT_GT(log.can_rx.size(), 100u);
  EXPECT_GT(log.can_tx.size(), 100u);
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

TEST(TrialLog, MalformedFilesNameTheFileAndLine) {
  const auto rec = record_trial("bad", short_trial());
  {
    std::ofstream f(rec.dir / "frames.csv", std::ios::app);
    f << "1.5x,000999.png,\n";
  }
  try {
    Log::read(rec.dir);
    ADD_FAILURE() << "accepted a bad time";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frames.csv:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'1.5x' is not a number"), std::string::npos) << e.what();
  }
  fs::remove(rec.dir / "manifest.json");
  EXPECT_THROW(Log::read(rec.dir), core::InputError);
  // A log does not overwrite another.
  std::ofstream(rec.dir / "manifest.json") << "{}";
  EXPECT_THROW(LogWriter(rec.dir, "", 57600), core::InputError);
  try {
    Log::read(rec.dir);
    ADD_FAILURE() << "accepted an empty manifest";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.json:format"), std::string::npos) << e.what();
  }
  fs::remove_all(rec.dir);
}

}  // namespace
}  // namespace sleipnir::record
