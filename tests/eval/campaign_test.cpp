// Campaigns (eval/campaign*.hpp): the statistics against published values, shards and seed
// ranges, the manifest and trial files, merging folders, and a real campaign of cheap trials that
// resumes without running a finished trial again.

#include "sleipnir/eval/campaign.hpp"

#include <atomic>
#include <cmath>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/eval/campaign_merge.hpp"
#include "sleipnir/eval/campaign_report.hpp"
#include "sleipnir/eval/campaign_statistics.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/navigation/route_section.hpp"
#include "test_data.hpp"

namespace sleipnir::eval {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("sleipnir-campaign-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

TEST(CampaignStatistics, WilsonIntervalMatchesPublishedValues) {
  // 8 of 10: [0.490, 0.943] (Newcombe 1998, method 3); all of 300: [300 / (300 + z^2), 1].
  const auto a = wilson_interval(8, 10);
  EXPECT_NEAR(a.estimate, 0.8, 1e-12);
  EXPECT_NEAR(a.lower, 0.4902, 5e-4);
  EXPECT_NEAR(a.upper, 0.9433, 5e-4);
  const auto b = wilson_interval(300, 300);
  EXPECT_NEAR(b.lower, 300.0 / (300.0 + kZ95 * kZ95), 1e-9);
  EXPECT_DOUBLE_EQ(b.upper, 1.0);
  const auto none = wilson_interval(0, 20);
  EXPECT_DOUBLE_EQ(none.lower, 0.0);
  EXPECT_NEAR(none.upper, 0.1611, 5e-4);
  const auto empty = wilson_interval(0, 0);
  EXPECT_DOUBLE_EQ(empty.lower, 0.0);
  EXPECT_DOUBLE_EQ(empty.upper, 1.0);
}

TEST(CampaignStatistics, PoissonRateBoundsAreGarwoods) {
  // Exact 95 % limits for a Poisson count: 0 -> [0, 3.689], 1 -> [0.0253, 5.572], 10 -> [4.795, 18.39].
  const auto zero = poisson_rate_interval(0, 1.0);
  EXPECT_DOUBLE_EQ(zero.lower, 0.0);
  EXPECT_NEAR(zero.upper, -std::log(0.025), 1e-9);
  const auto one = poisson_rate_interval(1, 1.0);
  EXPECT_NEAR(one.lower, 0.02532, 1e-4);
  EXPECT_NEAR(one.upper, 5.5716, 1e-3);
  const auto ten = poisson_rate_interval(10, 2.0);  // per unit of exposure: halved
  EXPECT_NEAR(ten.estimate, 5.0, 1e-12);
  EXPECT_NEAR(ten.lower, 4.7954 / 2.0, 1e-3);
  EXPECT_NEAR(ten.upper, 18.3904 / 2.0, 1e-3);
  EXPECT_DOUBLE_EQ(poisson_rate_interval(3, 0.0).upper, 0.0);
}

TEST(CampaignStatistics, PercentilesInterpolateAsNumpy) {
  const std::vector<double> v{1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(percentile(v, 50), 2.5);
  EXPECT_DOUBLE_EQ(percentile(v, 90), 3.7);
  EXPECT_DOUBLE_EQ(percentile(v, 0), 1.0);
  EXPECT_DOUBLE_EQ(percentile(v, 100), 4.0);
  const auto d = distribution_json({4, std::nan(""), 1, 3, 2});
  EXPECT_EQ(d["n"], 4);
  EXPECT_DOUBLE_EQ(d["p50"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(d["min"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(d["mean"].get<double>(), 2.5);
  EXPECT_EQ(distribution_json({})["n"], 0);
}

TEST(CampaignShards, ParseRefusesWhatIsNoShard) {
  const auto s = Shard::parse("2/5", "--shard");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  EXPECT_TRUE(s.owns(7));
  EXPECT_FALSE(s.owns(8));
  for (const char* bad : {"3/2", "0/0", "2/2", "-1/3", "1", "a/b", "1/2/3", "1/", "/2", " 1/2"}) {
    try {
      Shard::parse(bad, "--shard");
      ADD_FAILURE() << bad << " accepted";
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.source(), "--shard") << bad;
    }
  }
  // Every trial belongs to exactly one shard.
  for (std::uint32_t i = 0; i < 20; ++i) {
    int owners = 0;
    for (int k = 0; k < 3; ++k) owners += Shard{k, 3}.owns(i);
    EXPECT_EQ(owners, 1) << i;
  }
}

TEST(CampaignShards, SeedRangeMustFitThirtyTwoBits) {
  const auto r = SeedRange::checked(4294967290LL, 6, "--seed");
  EXPECT_EQ(r.last(), 4294967295u);
  EXPECT_TRUE(r.contains(4294967295u));
  EXPECT_FALSE(r.contains(4294967289u));
  EXPECT_THROW(SeedRange::checked(4294967290LL, 7, "--seed"), core::InputError);
  EXPECT_THROW(SeedRange::checked(-1, 3, "--seed"), core::InputError);
  EXPECT_THROW(SeedRange::checked(1, 0, "--seed"), core::InputError);
  EXPECT_THROW(SeedRange::checked(4294967296LL, 1, "--seed"), core::InputError);
}

CampaignManifest manifest_for(std::uint32_t first, std::uint32_t count) {
  CampaignManifest m;
  m.seeds = {first, count};
  m.identity.config_text = "sim:\n  site_visit:\n    camera_scale: 0.25\n";
  m.identity.config_path = "/somewhere/quick.yaml";
  m.identity.route = "routes/site_visit.rddf";
  m.identity.route_hash = text_hash("route");
  m.identity.overrides = {{"cans", 0}, {"perception", "none"}};
  m.identity.versions = {{"sleipnir", "0.1.0"}, {"source", "abc"}};
  m.program = "/opt/sleipnir/bin/sleipnir";
  return m;
}

TEST(CampaignManifestTest, RoundTripsAndNamesWhatDiffers) {
  const auto m = manifest_for(5, 10);
  const auto back = CampaignManifest::parse(m.to_json().dump(), "campaign.json");
  EXPECT_EQ(back.difference(m), "");
  EXPECT_EQ(back.identity.config_id(), m.identity.config_id());
  auto other = m;
  other.identity.versions["source"] = "def";
  EXPECT_NE(other.difference(m).find("the build"), std::string::npos) << other.difference(m);
  EXPECT_EQ(other.identity.config_id(), m.identity.config_id());  // the build is not the configuration
  other = m;
  other.identity.config_text += "    camera_rate_hz: 5.0\n";
  EXPECT_NE(other.difference(m).find("configuration"), std::string::npos);
  EXPECT_NE(other.identity.config_id(), m.identity.config_id());
  other = m;
  other.seeds.count = 11;
  EXPECT_NE(other.difference(m).find("seeds (5..15 vs 5..14)"), std::string::npos) << other.difference(m);
  other = m;
  other.identity.overrides["cans"] = 2;
  EXPECT_NE(other.difference(m).find("options"), std::string::npos);
  // The rerun command names the configuration copy, the options and the seed.
  EXPECT_EQ(m.rerun_command(7, "/r/campaign.yaml", "rerun-7"),
            "/opt/sleipnir/bin/sleipnir sim --route routes/site_visit.rddf --cans 0 --perception none "
            "--config /r/campaign.yaml --seed 7 --out rerun-7");
}

TEST(CampaignManifestTest, BrokenManifestIsRefusedWithTheByte) {
  const auto text = manifest_for(1, 3).to_json().dump();
  try {
    CampaignManifest::parse(text.substr(0, text.size() / 2), "d/campaign.json");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.source(), "d/campaign.json");
    EXPECT_NE(e.position().find("byte"), std::string::npos);
    EXPECT_NE(e.reason().find("truncated"), std::string::npos) << e.what();
  }
  auto j = manifest_for(1, 3).to_json();
  j["config_text"] = "edited";
  EXPECT_THROW(CampaignManifest::parse(j.dump(), "d/campaign.json"), core::InputError);  // config_id no longer matches
}

TrialRecord record_of(const CampaignManifest& m, std::uint32_t seed, bool ok, double clearance_m, double distance_m = 200.0) {
  TrialRecord r;
  r.seed = seed;
  r.config_id = m.identity.config_id();
  r.build = m.identity.build();
  r.wall_s = 1.0;
  r.cpu_s = 0.9;
  r.summary = {{"seed", seed},         {"succeeded", ok},      {"collisions", ok ? 0 : 1}, {"corridor_exits", 0},
               {"distance_m", distance_m}, {"mean_speed_mps", 3.0}, {"min_clearance_m", clearance_m},
               {"max_abs_lateral_offset_m", 0.5}, {"min_boundary_distance_m", 2.0}, {"time_s", 60.0},
               {"stop_reason", ok ? "finished" : "time limit"}};
  return r;
}

TEST(CampaignFiles, TrialFilesAreCheckedAgainstTheCampaign) {
  const auto dir = fresh_dir("files");
  const auto m = manifest_for(1, 4);
  open_campaign_dir(dir, m);
  write_trial_record(dir, record_of(m, 2, true, 1.0));
  const auto r = read_trial_record(trial_file(dir, 2), m);
  EXPECT_EQ(r.seed, 2u);
  EXPECT_TRUE(r.succeeded());
  EXPECT_EQ(trial_file_seed("x/seed-17.json"), 17u);
  EXPECT_FALSE(trial_file_seed("x/seed-17.json.tmp-5").has_value());
  EXPECT_FALSE(trial_file_seed("x/seed-.json").has_value());

  auto refused = [&](const std::string& text, const char* says) {
    std::ofstream(trial_file(dir, 3), std::ios::binary) << text;
    try {
      read_trial_record(trial_file(dir, 3), m);
      ADD_FAILURE() << "accepted: " << says;
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.source(), trial_file(dir, 3).string());
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  const auto whole = record_of(m, 3, true, 1.0).to_json().dump();
  refused(whole.substr(0, whole.size() - 7), "truncated");
  auto other_build = record_of(m, 3, true, 1.0);
  other_build.build = "sleipnir 0.1.0, source zzz";
  refused(other_build.to_json().dump(), "another build");
  auto other_config = record_of(m, 3, true, 1.0);
  other_config.config_id = "0000000000000000";
  refused(other_config.to_json().dump(), "another configuration");
  refused(record_of(m, 4, true, 1.0).to_json().dump(), "not the seed 3 of its name");
  fs::remove_all(dir);
}

TEST(CampaignFiles, AFolderHoldingAnotherCampaignIsRefused) {
  const auto dir = fresh_dir("other");
  open_campaign_dir(dir, manifest_for(1, 4));
  open_campaign_dir(dir, manifest_for(1, 4));  // the same campaign: resumes
  try {
    open_campaign_dir(dir, manifest_for(1, 5));
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.source(), (dir / "campaign.json").string());
    EXPECT_NE(std::string(e.what()).find("another campaign"), std::string::npos);
  }
  const auto report = fresh_dir("report");
  fs::create_directories(report);
  std::ofstream(report / "summary.json") << "{}";
  EXPECT_THROW(open_campaign_dir(report, manifest_for(1, 4)), core::InputError);
  fs::remove_all(dir);
  fs::remove_all(report);
}

TEST(CampaignMerge, NamesMissingAndDuplicatedSeedsAndSumsTheShards) {
  const auto a = fresh_dir("merge-a"), b = fresh_dir("merge-b");
  const auto m = manifest_for(10, 6);
  open_campaign_dir(a, m);
  open_campaign_dir(b, m);
  write_trial_record(a, record_of(m, 10, true, 1.5));
  // The failed trial as a harder course writes it: what it hit and when, where it stood.
  auto failed = record_of(m, 12, false, -0.1);
  failed.summary["completed"] = false;
  failed.summary["route_length_m"] = 213.9;
  failed.summary["course"] = {{"standing_s", 121.0},
                              {"stood_before", {{"obstacle", 2}, {"kind", "grass"}, {"distance_m", 5.81}, {"height_m", 0.52}}}};
  failed.summary["obstacles"] = nlohmann::json::array(
      {{{"kind", "trash_can"}, {"radius_m", 0.3}, {"height_m", 1.0}},
       {{"kind", "post"}, {"radius_m", 0.08}, {"height_m", 1.4}, {"hit_t_s", 24.2}}});
  write_trial_record(a, failed);
  write_trial_record(b, failed);  // in both
  write_trial_record(b, record_of(m, 13, true, 0.4));
  auto merged = read_campaign({a, b});
  EXPECT_FALSE(merged.complete());
  EXPECT_EQ(merged.missing, (std::vector<std::uint32_t>{11, 14, 15}));
  ASSERT_EQ(merged.duplicated.size(), 1u);
  EXPECT_EQ(merged.duplicated[0].first, 12u);
  EXPECT_EQ(merged.trials.size(), 3u);
  EXPECT_EQ(seed_list(merged.missing), "11, 14, 15");
  EXPECT_EQ(seed_list({1, 2, 3, 4, 7, 9, 10}), "1..4, 7, 9, 10");

  const auto out = fresh_dir("merge-out");
  const auto before = read_file(trial_file(a, 12));
  const auto s = write_campaign_report(out, merged);
  EXPECT_EQ(read_file(trial_file(a, 12)), before);
  EXPECT_TRUE(s["partial"].get<bool>());
  EXPECT_EQ(s["trials"], 3);
  EXPECT_EQ(s["succeeded"], 2);
  EXPECT_EQ(s["collisions"], 1);
  EXPECT_NEAR(s["distance_km"].get<double>(), 0.6, 1e-12);
  EXPECT_NEAR(s["collisions_per_km"]["estimate"].get<double>(), 1.0 / 0.6, 1e-9);
  EXPECT_NEAR(s["success_rate_wilson95"]["lower"].get<double>(), wilson_interval(2, 3).lower, 1e-12);
  EXPECT_DOUBLE_EQ(s["min_clearance_m"].get<double>(), -0.1);
  EXPECT_DOUBLE_EQ(s["distributions"]["closest_approach_m"]["p50"].get<double>(), 0.4);
  // The gallery: the failed trial first, then the closest of the others.
  ASSERT_EQ(s["gallery"].size(), 3u);
  EXPECT_EQ(s["gallery"][0]["seed"], 12);
  EXPECT_EQ(s["gallery"][1]["seed"], 13);
  EXPECT_NE(s["gallery"][0]["command"].get<std::string>().find("--seed 12"), std::string::npos);
  // Each failure's cause: the obstacle hit, and where and how long the trial stood.
  const auto why = s["gallery"][0]["why"].get<std::string>();
  EXPECT_NE(why.find("hit a post 0.16 m across and 1.40 m tall at 24.2 s"), std::string::npos) << why;
  EXPECT_EQ(why.find("trash_can"), std::string::npos) << why;
  EXPECT_NE(why.find("did not finish: time limit after 200 m of 214 m, standing 121 s, stood 5.8 m before grass 0.52 m tall"),
            std::string::npos)
      << why;
  EXPECT_EQ(read_file(out / "campaign.yaml"), m.identity.config_text);
  for (const char* f : {"summary.json", "report.html", "closest_approach.png", "lateral_offset.png"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  EXPECT_NE(read_file(out / "report.html").find("Missing seeds: 11, 14, 15"), std::string::npos);
  // What sim and sim merge print: the line and the brief, from the same summary.
  const std::string head = fmt::format("2 of 3 trials succeeded (66.7 %, 95 % interval [{:.1f}, {:.1f}] %);",
                                       100 * wilson_interval(2, 3).lower, 100 * wilson_interval(2, 3).upper);
  EXPECT_EQ(campaign_line(s).substr(0, head.size()), head);
  EXPECT_NE(campaign_line(s).find("; collisions 1; corridor exits 0; 0.60 km; closest approach -0.10 m"), std::string::npos)
      << campaign_line(s);
  EXPECT_FALSE(campaign_brief(s).contains("per_trial"));
  EXPECT_FALSE(campaign_brief(s).contains("gallery"));
  EXPECT_EQ(campaign_brief(s)["trials"], 3);
  // A report inside a trials folder is refused; a different campaign's folder too.
  EXPECT_THROW(write_campaign_report(trials_dir(a) / "r", merged), core::InputError);
  const auto c = fresh_dir("merge-c");
  open_campaign_dir(c, manifest_for(10, 7));
  EXPECT_THROW(read_campaign({a, c}), core::InputError);
  EXPECT_THROW(read_campaign({a, a}), core::InputError);
  for (const auto& d : {a, b, c, out}) fs::remove_all(d);
}

// A real campaign of cheap trials: no cans, no perception, 30 m of the course.
struct CheapCampaign {
  navigation::Corridor corridor{navigation::route_section(
      navigation::Corridor(navigation::load_rddf((sleipnir::testing::project_root() / "routes/site_visit.rddf").string())),
      0.0, 30.0)};
  navigation::SpeedProfile profile{corridor, {}};
  SiteVisitOptions options = [] {
    SiteVisitOptions o;
    o.obstacles.cans = 0;
    o.autopilot.perception = control::Perception::kNone;
    return o;
  }();
};

TEST(CampaignRunner, ResumesWithoutRunningAFinishedTrialAgain) {
  const CheapCampaign cheap;
  const auto dir = fresh_dir("resume");
  auto m = manifest_for(100, 5);
  open_campaign_dir(dir, m);
  CampaignOptions c;
  c.dir = dir;
  c.jobs = 2;
  c.shard = {1, 2};  // trials 1 and 3: seeds 101 and 103
  const core::SteadyClock clock;
  std::vector<CampaignProgress> seen;
  const auto first = run_campaign(cheap.corridor, cheap.profile, cheap.options, m, c, clock, nullptr,
                                  [&](const CampaignProgress& p) { seen.push_back(p); });
  EXPECT_FALSE(first.interrupted);
  EXPECT_EQ(first.progress.trials, 2);
  EXPECT_EQ(first.progress.done, 2);
  EXPECT_EQ(first.progress.state, "finished");
  ASSERT_EQ(seen.size(), 4u);  // the start, each trial, the end
  EXPECT_EQ(seen.front().done, 0);
  EXPECT_TRUE(fs::exists(trial_file(dir, 101)));
  EXPECT_TRUE(fs::exists(trial_file(dir, 103)));
  EXPECT_FALSE(fs::exists(trial_file(dir, 100)));
  EXPECT_TRUE(fs::exists(trials_dir(dir) / "track_101.png"));
  const auto progress = nlohmann::json::parse(read_file(progress_file(dir, c.shard)));
  EXPECT_EQ(progress["state"], "finished");
  EXPECT_EQ(progress["done"], 2);

  // Seed 103's file stays as it is; 101's is gone (as if the run had been killed before it) and a
  // killed writer's leftover lies beside it: only 101 runs again.
  const auto kept = read_file(trial_file(dir, 103));
  fs::remove(trial_file(dir, 101));
  std::ofstream(trials_dir(dir) / "seed-101.json.tmp-99999") << "{\"seed\": 1";
  const auto again = run_campaign(cheap.corridor, cheap.profile, cheap.options, m, c, clock);
  EXPECT_EQ(again.progress.resumed, 1);
  EXPECT_EQ(again.progress.done, 2);
  EXPECT_EQ(read_file(trial_file(dir, 103)), kept);
  EXPECT_FALSE(fs::exists(trials_dir(dir) / "seed-101.json.tmp-99999"));
  // The same seed is the same trial.
  const auto r101 = read_trial_record(trial_file(dir, 101), m);
  EXPECT_TRUE(r101.succeeded());

  // A stop before the start runs nothing and says so.
  c.shard = {0, 2};
  std::atomic<bool> stop{true};
  const auto stopped = run_campaign(cheap.corridor, cheap.profile, cheap.options, m, c, clock, &stop);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_EQ(stopped.progress.state, "interrupted");
  EXPECT_EQ(stopped.progress.done, 0);
  EXPECT_FALSE(fs::exists(trial_file(dir, 100)));
  fs::remove_all(dir);
}

TEST(CampaignRunner, ACancelledTrialEndsAtOnceWithoutAResult) {
  const CheapCampaign cheap;
  int asked = 0;
  const auto r = run_site_visit(cheap.corridor, cheap.profile, {}, cheap.options, 1, {}, nullptr, nullptr,
                                [&] { return ++asked > 10; });
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(asked, 11);
  EXPECT_FALSE(r.summary.route.completed);
}

}  // namespace
}  // namespace sleipnir::eval
