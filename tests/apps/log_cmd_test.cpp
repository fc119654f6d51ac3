// A log that survives the run ending badly: `sim --record` killed with SIGKILL at random moments
// leaves a log that `sleipnir log check` reads and `sleipnir replay` replays, to the very same
// commands, as far as it goes; a route section is logged exactly and replays identically.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.hpp"
#include "test_data.hpp"

namespace {

using sleipnir::testing::run_command;
namespace fs = std::filesystem;

const std::string kBin = SLEIPNIR_BINARY;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sleipnir-logcmd-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A short trial with no camera (so twenty of them take seconds), its log flushed every cycle.
std::vector<std::string> trial_args(const fs::path& dir, const fs::path& log) {
  return {kBin, "sim", "--quiet", "--perception", "none", "--cans", "0", "--distance", "60", "--config",
          (dir / "quick.yaml").string(), "--out", (dir / "out").string(), "--record", log.string()};
}

// The control cycles a log's control.csv holds in whole lines so far (after its header).
int control_lines(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return -1;
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  return int(std::count(text.begin(), text.end(), '\n')) - 1;
}

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

TEST(LogCommand, SimRecordKilledAtRandomMomentsReplaysAsFarAsItWent) {
  const auto dir = temp_dir("kill");
  std::ofstream(dir / "quick.yaml") << "record:\n  flush_period_s: 0.0\n  sync: false\n";
  // A whole run first: how many cycles its log holds.
  auto whole = trial_args(dir, dir / "whole");
  std::string line;
  for (const auto& a : whole) line += a + " ";
  const auto clean = run_command(line);
  ASSERT_TRUE(clean.exit_code == 0 || clean.exit_code == 3) << clean.output;
  const auto whole_check = run_command(kBin + " log check --json " + (dir / "whole").string());
  ASSERT_EQ(whole_check.exit_code, 0) << whole_check.output;
  const auto w = nlohmann::json::parse(whole_check.output);
  EXPECT_TRUE(w["clean_end"].get<bool>());
  const auto whole_cycles = w["cycles"].get<int>();
  ASSERT_GT(whole_cycles, 100);

  // Each run is killed once its log holds a random number of control cycles (from none to nine
  // tenths of a whole run): a moment in the run's own progress, whatever the machine's load.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> at_cycle(0, whole_cycles * 9 / 10);
  int killed = 0, cut_short = 0, with_cycles = 0;
  for (int k = 0; k < 20; ++k) {
    const fs::path log = dir / ("log" + std::to_string(k));
    const int target = at_cycle(rng);
    const pid_t pid = spawn(trial_args(dir, log));
    ASSERT_GT(pid, 0);
    int status = 0;
    bool exited = false;
    int seen = -1;
    while (seen < target) {
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        exited = true;
        break;
      }
      seen = control_lines(log / "control.csv");
      if (seen < target) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (!exited) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
    }
    const bool was_killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
    killed += was_killed;
    SCOPED_TRACE("kill " + std::to_string(k) + (was_killed ? " (killed)" : " (it had finished)"));
    ASSERT_TRUE(fs::exists(log / "manifest.json"));

    const auto check = run_command(kBin + " log check --json " + log.string());
    ASSERT_EQ(check.exit_code, 0) << check.output;
    const auto c = nlohmann::json::parse(check.output);
    const bool clean_end = c["clean_end"].get<bool>();
    const int cycles = c["cycles"].get<int>();
    // A run that was not killed ended cleanly. One killed after its log was finished (while it
    // wrote its report: the test's poll came late on a busy machine) holds the whole run.
    if (!was_killed) {
      EXPECT_TRUE(clean_end) << check.output;
    }
    if (clean_end) {
      EXPECT_EQ(cycles, whole_cycles) << check.output;
      EXPECT_TRUE(c["cut"].empty()) << check.output;
    } else {
      EXPECT_FALSE(c["cut"].empty()) << check.output;
      ++cut_short;
    }
    EXPECT_LE(cycles, whole_cycles);
    // Up to where it stopped: every cycle whose line was whole when it was killed, but the one
    // the writer thread may have been writing out (its checkpoint not yet appended).
    if (was_killed) {
      EXPECT_GE(cycles, seen - 1) << check.output;
    }
    with_cycles += cycles > 0;

    const auto r = run_command(kBin + " replay --json --out " + (dir / "replay").string() + " " + log.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
    EXPECT_TRUE(j["identical"].get<bool>()) << r.output;
    EXPECT_EQ(j["cycles"].get<int>(), cycles);
    if (!clean_end) {
      EXPECT_NE(r.output.find("did not end cleanly"), std::string::npos) << r.output;
    }
  }
  // The kills landed inside the runs: most cut the log short, most after some cycles.
  EXPECT_GE(killed, 18);
  EXPECT_GE(cut_short, 10);
  EXPECT_GE(with_cycles, 10);
  fs::remove_all(dir);
}

TEST(LogCommand, ARecordedRouteSectionReplaysIdentically) {
  const auto dir = temp_dir("section");
  const auto r = run_command(kBin + " sim --quiet --perception none --cans 0 --from-station 13.7 --distance 20 --out " +
                             (dir / "out").string() + " --record " + (dir / "log").string());
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
  const auto replay = run_command(kBin + " replay --json " + (dir / "log").string());
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  const auto j = nlohmann::json::parse(replay.output);
  EXPECT_TRUE(j["identical"].get<bool>()) << replay.output;
  EXPECT_TRUE(j["clean_end"].get<bool>());
  EXPECT_NEAR(j["route_length_m"].get<double>(), 20.0, 1e-6);
  // The log holds the route file as it was read, byte for byte, and the section beside it.
  std::ifstream a(sleipnir::testing::project_root() / "routes/site_visit.rddf"), b(dir / "log/route.rddf");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(a)), {}), std::string((std::istreambuf_iterator<char>(b)), {}));
  const auto check = run_command(kBin + " log check --json " + (dir / "log").string());
  ASSERT_EQ(check.exit_code, 0) << check.output;
  const auto c = nlohmann::json::parse(check.output);
  EXPECT_EQ(c["route_section"]["from_station_m"].get<double>(), 13.7);
  EXPECT_EQ(c["route_section"]["distance_m"].get<double>(), 20.0);
  fs::remove_all(dir);
}

}  // namespace
