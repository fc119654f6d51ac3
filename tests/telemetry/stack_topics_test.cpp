// A recorded trial as MCAP, read back by @mcap/core (tools/foxglove-check): written live during
// the trial (with the true pose) and exported afterwards from its log (the stack replayed), every
// topic there with the count the log and the trial say, the log's times, each Foxglove-typed
// message valid against Foxglove's schema, and the two files agreeing topic by topic.

#include <unistd.h>

#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "foxglove_check.hpp"
#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/eval/site_visit.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/record/log.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"
#include "sleipnir/telemetry/log_export.hpp"
#include "sleipnir/telemetry/mcap_writer.hpp"
#include "sleipnir/telemetry/stack_publisher.hpp"

namespace sleipnir::telemetry {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ns(double t_s) { return std::to_string(to_nanoseconds(t_s)); }

std::vector<std::string> times(const json& topic) {
  std::vector<std::string> out;
  for (const auto& t : topic["log_times_ns"]) out.push_back(t.get<std::string>());
  return out;
}

TEST(StackTopics, ATrialWrittenLiveAndItsLogExportedHoldEveryTopicWithTheRightCount) {
  if (const auto why = testing::foxglove_check_missing(); !why.empty()) GTEST_SKIP() << why;
  const fs::path dir = fs::temp_directory_path() / fmt::format("sleipnir-stack-topics-{}", ::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const navigation::Corridor corridor(navigation::load_rddf((testing::project_root() / "routes/site_visit.rddf").string()));
  const navigation::SpeedProfile profile(corridor, {});
  eval::SiteVisitOptions o;
  o.camera_scale = 0.25;
  o.raw_frame.enabled = false;  // the ideal views: no chessboard is found at 320 x 256
  o.camera_rate_hz = 5.0;
  o.time_limit_s = 10.0;
  o.faults = sim::FaultSchedule::parse("estop_pause@6,estop_run@7", "test");  // supervisor state changes
  const auto protocol = drivers::AtvProtocol::load();
  TelemetryOptions t;
  t.grid_period_s = 1.0;

  // The trial, logged and published live.
  eval::SiteVisitResult live;
  {
    auto m = record::LogManifest::for_run("simulation", "", {}, o.camera.layout);
    const sim::StereoRenderer camera(eval::trial_camera(o, 5));
    m.rig = {camera.geometry(), o.camera.mount, camera.mirror_box()};
    m.seed = 5;
    record::LogWriter log(dir / "log", std::move(m), navigation::format_rddf(corridor.route()));
    McapWriter mcap(dir / "live.mcap", t.mcap);
    {
      StackPublisher publisher(corridor, protocol.dbc(), {&mcap}, t, false);
      live = eval::run_site_visit(corridor, profile, eval::place_cans(corridor, o.obstacles, 5), o, 5, {}, &log, &publisher);
    }
    mcap.close();
    log.finish();
  }
  // Its log, exported.
  const auto log = record::Log::read(dir / "log");
  const auto exported = export_log_mcap(log, corridor, profile, o.autopilot, protocol.dbc(), dir / "replay.mcap", t);
  EXPECT_TRUE(exported.replay.identical());

  const auto a = testing::run_foxglove_check("read_mcap.js", (dir / "live.mcap").string());
  const auto b = testing::run_foxglove_check("read_mcap.js", (dir / "replay.mcap").string());
  ASSERT_TRUE(a.json.is_object()) << a.output;
  ASSERT_TRUE(b.json.is_object()) << b.output;
  EXPECT_TRUE(a.json["errors"].empty()) << a.json["errors"].dump(1);
  EXPECT_TRUE(b.json["errors"].empty()) << b.json["errors"].dump(1);
  const auto& live_topics = a.json["topics"];
  const auto& topics = b.json["topics"];

  // What the log holds, message for message and time for time.
  ASSERT_GT(log.frames.size(), 10u);
  ASSERT_EQ(topics["/camera/image"]["count"].get<std::size_t>(), log.frames.size());
  for (std::size_t i = 0; i < log.frames.size(); ++i) ASSERT_EQ(times(topics["/camera/image"])[i], ns(log.frames[i].t_s));
  ASSERT_EQ(topics["/control/command"]["count"].get<std::size_t>(), log.cycles.size());
  for (std::size_t i = 0; i < log.cycles.size(); ++i) ASSERT_EQ(times(topics["/control/command"])[i], ns(log.cycles[i].command.t_s));
  std::map<std::string, std::size_t> can;
  for (const auto* frames : {&log.can_rx, &log.can_tx})
    for (const auto& r : *frames) {
      const auto* m = protocol.dbc().find(r.frame.id, r.frame.extended);
      ++can[m ? "/can/" + m->name : "/can/unknown"];
    }
  std::size_t can_total = 0;
  for (const auto& [topic, n] : can) {
    EXPECT_EQ(topics[topic]["count"].get<std::size_t>(), n) << topic;
    EXPECT_EQ(live_topics[topic]["count"].get<std::size_t>(), n) << topic;
    can_total += n;
  }
  EXPECT_EQ(can_total, log.can_rx.size() + log.can_tx.size());
  EXPECT_GE(can.size(), 7u) << "every message of the ATV's DBC went by";
  // What the trial's stack did.
  std::size_t posed = 0;
  for (const auto& s : live.track) posed += s.mode != "no pose";
  EXPECT_EQ(topics["/localization/pose"]["count"].get<std::size_t>(), posed);
  EXPECT_EQ(topics["/supervisor/state"]["count"].get<std::size_t>(), live.summary.supervisor_log.size());
  EXPECT_GE(live.summary.supervisor_log.size(), 3u);
  EXPECT_GT(topics["/gps/fix"]["count"].get<int>(), 40) << "10 Hz fixes for 10 s";
  EXPECT_GT(topics["/perception/disparity"]["count"].get<int>(), 10);
  EXPECT_LE(topics["/perception/disparity"]["count"].get<std::size_t>(), log.frames.size());
  EXPECT_GT(topics["/navigation/decision"]["count"].get<int>(), 50);
  EXPECT_EQ(topics["/navigation/histogram"]["count"], topics["/navigation/decision"]["count"]);
  EXPECT_GE(topics["/perception/grid"]["count"].get<int>(), 8);
  EXPECT_EQ(topics["/route/corridor"]["count"], 1);
  EXPECT_GE(topics["/route/track"]["count"].get<int>(), 9);
  EXPECT_EQ(topics["/tf"]["count"], topics["/localization/pose"]["count"]);
  for (const auto& [topic, x] : topics.items()) EXPECT_EQ(x["encoding"], "json") << topic;
  EXPECT_EQ(topics["/gps/fix"]["schema"], "foxglove.LocationFix");
  EXPECT_EQ(topics["/perception/grid"]["schema"], "foxglove.Grid");

  // The live file adds the truth; every other topic is the replay's, message for message.
  EXPECT_FALSE(topics.contains("/truth/pose"));
  EXPECT_EQ(live_topics["/truth/pose"]["count"].get<std::size_t>(), log.cycles.size());
  for (const auto& [topic, x] : topics.items()) {
    if (topic == "/tf") continue;  // the live one also carries enu -> truth
    EXPECT_EQ(times(live_topics[topic]), times(x)) << topic;
  }
  EXPECT_EQ(live_topics["/tf"]["count"].get<int>(), topics["/tf"]["count"].get<int>() + int(log.cycles.size()));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sleipnir::telemetry
