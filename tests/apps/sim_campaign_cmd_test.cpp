// `sleipnir sim --trials N --shard K/M` and `sleipnir sim merge` through the real program: shards
// merged equal the campaign run on one machine, a killed shard resumes without running a finished
// trial again, SIGINT/SIGTERM leave a partial report, bad input is refused by name (exit status 2)
// and an incomplete merge names what is missing (3). Cheap trials: no perception, 2 cans
// (driven into: failures for the gallery), well under a second each.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.hpp"

extern char** environ;

namespace {

using sleipnir::testing::run_command;
namespace fs = std::filesystem;

const std::string kBin = SLEIPNIR_BINARY;
const std::string kCheap = " --quiet --cans 2 --perception none";

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sleipnir-campaign-cmd-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_file(p)); }

int trial_files(const fs::path& dir) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "trials", ec)) {
    const auto name = e.path().filename().string();
    n += name.rfind("seed-", 0) == 0 && name.size() > 5 && name.substr(name.size() - 5) == ".json";
  }
  return n;
}

// What differs from run to run (time, CPU, host, where the folders are) taken out of a summary.
nlohmann::json comparable(nlohmann::json s) {
  s.erase("cost");
  s["campaign"].erase("folders");
  for (auto& t : s["per_trial"]) {
    for (const char* k : {"wall_s", "cpu_s", "host", "perception_ms_mean"}) t.erase(k);
  }
  for (auto& g : s["gallery"]) g.erase("command");
  return s;
}

// The program started in the background (argv split on spaces), for signals.
pid_t start(const std::string& args) {
  std::vector<std::string> words{kBin};
  std::string w;
  for (char c : args + " ") {
    if (c == ' ') {
      if (!w.empty()) words.push_back(w);
      w.clear();
    } else {
      w += c;
    }
  }
  std::vector<char*> argv;
  for (auto& x : words) argv.push_back(x.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, kBin.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// Polls until `dir` holds at least `n` trial files or the program ended (bounded: 5 minutes).
bool wait_for_trials(const fs::path& dir, int n, pid_t pid) {
  for (int i = 0; i < 60000; ++i) {
    if (trial_files(dir) >= n) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(SimCampaign, ShardsMergedEqualTheCampaignRunWithJobs) {
  const auto d = temp_dir("shards");
  const std::string campaign = " --trials 6 --seed 21" + kCheap;
  const auto whole = run_command(kBin + " sim" + campaign + " --jobs 2 --out " + (d / "whole").string());
  ASSERT_TRUE(whole.exit_code == 0 || whole.exit_code == 3) << whole.output;
  // Shards 0 and 1 share a folder, shard 2 has its own.
  for (const auto& [shard, dir] : {std::pair{"0/3", "shared"}, std::pair{"1/3", "shared"}, std::pair{"2/3", "third"}}) {
    const auto r = run_command(kBin + " sim" + campaign + " --shard " + shard + " --jobs 1 --out " + (d / dir).string());
    ASSERT_EQ(r.exit_code, 0) << shard << ": " << r.output;
    EXPECT_FALSE(fs::exists(d / dir / "summary.json")) << "a shard of several writes no report";
  }
  EXPECT_EQ(trial_files(d / "shared"), 4);
  EXPECT_EQ(trial_files(d / "third"), 2);
  EXPECT_TRUE(fs::exists(d / "shared/progress-shard-0-of-3.json"));
  EXPECT_EQ(read_json(d / "third/progress-shard-2-of-3.json")["state"], "finished");

  std::map<fs::path, std::string> before;
  for (const char* dir : {"shared", "third"}) {
    for (const auto& e : fs::directory_iterator(d / dir / "trials")) before[e.path()] = read_file(e.path());
  }
  const auto merged = run_command(kBin + " sim merge " + (d / "shared").string() + " " + (d / "third").string() +
                                  " --out " + (d / "merged").string());
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  for (const auto& [path, text] : before) EXPECT_EQ(read_file(path), text) << path << " changed by the merge";
  const auto a = read_json(d / "whole/summary.json"), b = read_json(d / "merged/summary.json");
  EXPECT_FALSE(b["partial"].get<bool>());
  EXPECT_EQ(b["trials"], 6);
  EXPECT_EQ(comparable(a), comparable(b));
  EXPECT_GT(b["collisions"].get<int>(), 0) << "blind trials should hit cans (the gallery's failures)";
  for (const auto& g : b["gallery"]) {
    for (const auto& p : g["pictures"]) EXPECT_TRUE(fs::exists(d / "merged" / p.get<std::string>())) << p;
  }

  // The failed trial's command reruns it alone, to the same result.
  const auto& g = b["gallery"][0];
  const int seed = g["seed"].get<int>();
  const auto rerun = run_command("cd " + d.string() + " && " + g["command"].get<std::string>());
  ASSERT_TRUE(rerun.exit_code == 0 || rerun.exit_code == 3) << rerun.output;
  const auto alone = read_json(d / ("rerun-" + std::to_string(seed)) / "summary.json");
  nlohmann::json in_campaign;
  for (const auto& t : b["per_trial"])
    if (t["seed"] == seed) in_campaign = t;
  for (const char* k : {"succeeded", "collisions", "min_clearance_m", "time_s", "distance_m", "max_abs_lateral_offset_m",
                        "obstacles", "stop_reason"}) {
    EXPECT_EQ(alone[k], in_campaign[k]) << k;
  }

  // One folder alone is incomplete: the other shard's seeds are named (exit status 3).
  const auto part = run_command(kBin + " sim merge " + (d / "shared").string() + " --out " + (d / "part").string());
  EXPECT_EQ(part.exit_code, 3) << part.output;
  EXPECT_NE(part.output.find("2 of 6 seeds missing: 23, 26"), std::string::npos) << part.output;
  EXPECT_EQ(read_json(d / "part/summary.json")["missing_seeds"], nlohmann::json({23, 26}));
  // A seed in two folders is named (exit status 3).
  fs::copy_file(d / "shared/trials/seed-21.json", d / "third/trials/seed-21.json");
  const auto dup = run_command(kBin + " sim merge " + (d / "shared").string() + " " + (d / "third").string() + " --out " +
                               (d / "dup").string());
  EXPECT_EQ(dup.exit_code, 3) << dup.output;
  EXPECT_NE(dup.output.find("seed 21 is in more than one folder"), std::string::npos) << dup.output;
  fs::remove_all(d);
}

TEST(SimCampaign, AKilledShardResumesWithoutRunningAFinishedTrialAgain) {
  const auto d = temp_dir("killed");
  const std::string args = "sim --trials 24 --seed 1 --jobs 1 --shard 0/1 --out " + (d / "c").string() + kCheap;
  const pid_t pid = start(args);
  ASSERT_GT(pid, 0);
  const bool midway = wait_for_trials(d / "c", 3, pid);
  kill(pid, SIGKILL);
  wait_exit(pid);
  ASSERT_TRUE(midway) << "the campaign ended before 3 trials were written";
  struct Seen {
    std::string text;
    fs::file_time_type time;
  };
  std::map<fs::path, Seen> done;
  for (const auto& e : fs::directory_iterator(d / "c/trials")) {
    if (e.path().extension() == ".json") done[e.path()] = {read_file(e.path()), fs::last_write_time(e.path())};
  }
  ASSERT_LT(int(done.size()), 24) << "killed after the last trial";
  for (const auto& [path, seen] : done) EXPECT_NO_THROW(nlohmann::json::parse(seen.text)) << path << " is not whole";

  const auto again = run_command(kBin + " " + args);
  EXPECT_TRUE(again.exit_code == 0 || again.exit_code == 3) << again.output;
  EXPECT_EQ(trial_files(d / "c"), 24);
  for (const auto& [path, seen] : done) {
    EXPECT_EQ(read_file(path), seen.text) << path;
    EXPECT_EQ(fs::last_write_time(path), seen.time) << path << " was written again";
  }
  const auto p = read_json(d / "c/progress.json");
  EXPECT_EQ(p["resumed"].get<int>(), int(done.size()));
  EXPECT_EQ(p["done"], 24);
  EXPECT_FALSE(read_json(d / "c/summary.json")["partial"].get<bool>());
  fs::remove_all(d);
}

TEST(SimCampaign, SigintAndSigtermLeaveAPartialReport) {
  for (const int sig : {SIGINT, SIGTERM}) {
    const auto d = temp_dir("signal" + std::to_string(sig));
    const std::string args = "sim --trials 24 --seed 3 --jobs 1 --out " + (d / "c").string() + kCheap;
    const pid_t pid = start(args);
    ASSERT_GT(pid, 0);
    ASSERT_TRUE(wait_for_trials(d / "c", 2, pid)) << "the campaign ended before 2 trials were written";
    kill(pid, sig);
    EXPECT_EQ(wait_exit(pid), 3) << "signal " << sig;
    const auto s = read_json(d / "c/summary.json");
    EXPECT_TRUE(s["partial"].get<bool>());
    EXPECT_TRUE(s["interrupted"].get<bool>());
    EXPECT_EQ(s["trials"].get<int>(), trial_files(d / "c"));
    EXPECT_GE(s["trials"].get<int>(), 2);
    EXPECT_LT(s["trials"].get<int>(), 24);
    EXPECT_EQ(s["missing_seeds"].size(), std::size_t(24 - s["trials"].get<int>()));
    EXPECT_NE(read_file(d / "c/report.html").find("Partial:"), std::string::npos);
    EXPECT_EQ(read_json(d / "c/progress.json")["state"], "interrupted");
    // The same command again finishes the campaign.
    const auto again = run_command(kBin + " " + args);
    EXPECT_TRUE(again.exit_code == 0 || again.exit_code == 3) << again.output;
    EXPECT_FALSE(read_json(d / "c/summary.json")["partial"].get<bool>());
    fs::remove_all(d);
  }
}

TEST(SimCampaign, BadInputIsRefusedByName) {
  const auto d = temp_dir("bad");
  const auto sim = kBin + " sim --quiet --cans 0 --perception none --distance 20";
  auto refused = [&](const std::string& cmd, int code, const std::string& says) {
    const auto r = run_command(cmd);
    EXPECT_EQ(r.exit_code, code) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << cmd << "\n" << r.output;
  };
  const auto out = " --out " + (d / "c").string();
  refused(sim + " --trials 4 --shard 3/2" + out, 2, "--shard: '3/2': shard 3 does not exist among 2");
  refused(sim + " --trials 4 --shard 0/0" + out, 2, "--shard: '0/0'");
  refused(sim + " --trials 4 --shard 1/2", 2, "--shard: a shard needs --out");
  refused(sim + " --trials 10 --seed 4294967290" + out, 2, "--seed: seeds 4294967290 .. 4294967299 run past");
  refused(sim + " --seed -1" + out, 2, "--seed: seed -1 is outside");

  ASSERT_EQ(run_command(sim + " --trials 3 --seed 5" + out).exit_code, 0);
  // The folder holds that campaign: another one is refused, naming its manifest.
  refused(sim + " --trials 4 --seed 5" + out, 2, (d / "c/campaign.json").string() + ": the folder holds another campaign (the seeds");
  refused(kBin + " sim --quiet --cans 1 --perception none --distance 20 --trials 3 --seed 5" + out, 2,
          "another campaign (the options");
  // A single trial's report folder is no campaign's.
  ASSERT_EQ(run_command(sim + " --out " + (d / "one").string()).exit_code, 0);
  refused(sim + " --trials 3 --out " + (d / "one").string(), 2, "summary.json: the folder holds a report that is not a campaign's");

  // A truncated trial file, and one from another build: the run and the merge name the file.
  const auto file = d / "c/trials/seed-6.json";
  const auto whole = read_file(file);
  std::ofstream(file, std::ios::binary) << whole.substr(0, whole.size() / 2);
  refused(sim + " --trials 3 --seed 5" + out, 2, file.string() + ":byte");
  refused(kBin + " sim merge " + (d / "c").string() + " --out " + (d / "m").string(), 2, file.string() + ":byte");
  auto j = nlohmann::json::parse(whole);
  j["build"] = "sleipnir 0.0.9, source 0123456789ab";
  std::ofstream(file, std::ios::binary) << j.dump();
  refused(kBin + " sim merge " + (d / "c").string() + " --out " + (d / "m").string(), 2,
          file.string() + ": a trial of another build");
  refused(kBin + " sim merge " + (d / "one").string() + " --out " + (d / "m").string(), 2, "no campaign manifest");
  fs::remove_all(d);
}

}  // namespace
