// `sleipnir sim bench`, run as a user runs it beside `sleipnir drive`: the configuration it writes
// names its live devices, the real slcan driver opens its adapter while it runs, and it stops on
// --duration or SIGTERM with a summary.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/serial_port.hpp"
#include "sleipnir/drivers/slcan.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace sleipnir;

const std::string kBin = SLEIPNIR_BINARY;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sleipnir-bench-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// The program with stdout and stderr into files of `dir`.
struct Running {
  pid_t pid = -1;
  fs::path out, err;
  Running(const fs::path& dir, std::vector<std::string> args) : out(dir / "stdout"), err(dir / "stderr") {
    args.insert(args.begin(), kBin);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid, kBin.c_str(), &fa, nullptr, argv.data(), environ) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  /// The exit status, or -1 when it did not exit normally within timeout_s (then it is killed).
  int wait(double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int status = 0;
    while (::waitpid(pid, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        pid = -1;
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  ~Running() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

bool wait_for_file(const fs::path& p, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!fs::exists(p)) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

TEST(SimBenchCmd, WritesDrivesConfigNamingLiveDevicesAndSummarizesTheRun) {
  const auto dir = temp_dir("run");
  const auto cfg_path = dir / "drive.yaml";
  // It runs until the test has seen what it needs and stops it (SIGTERM): nothing here depends on
  // how fast a busy machine starts the bench or the driver.
  Running p(dir, {"sim", "bench", "--write-config", cfg_path.string(), "--json", "--out", (dir / "out").string()});
  ASSERT_GT(p.pid, 0);
  ASSERT_TRUE(wait_for_file(cfg_path, 60.0)) << read_all(p.err);

  // While it runs: the file is whole (written then renamed) and its devices exist ...
  const auto cfg = core::ConfigFile::load(cfg_path.string());
  const auto gps = cfg.section<drivers::SerialPortOptions>("gps.serial");
  EXPECT_EQ(gps.baud, 115200);
  EXPECT_EQ(gps.device.rfind("/dev/pts/", 0), 0u) << gps.device;
  EXPECT_TRUE(fs::exists(gps.device)) << gps.device;
  const auto bus = cfg.root()["can"]["bus"].as<std::string>();
  ASSERT_EQ(bus.rfind("slcan:/dev/pts/", 0), 0u) << bus;
  ASSERT_NE(bus.find("@500000"), std::string::npos) << bus;
  EXPECT_EQ(cfg.root()["camera"]["source"].as<std::string>(), "none");
  EXPECT_EQ(cfg.root()["control"]["autopilot"]["perception"].as<std::string>(), "none");
  EXPECT_NE(read_all(cfg_path).find("# written by `sleipnir sim bench`"), std::string::npos);

  // ... and the real slcan driver opens the adapter and hears the ECU and the e-stop receiver.
  int frames = 0;
  {
    core::SteadyClock clock;
    drivers::SlcanOptions o;
    o.device = bus.substr(6, bus.find('@') - 6);
    drivers::SlcanBus can(o, clock);
    drivers::CanFrame f;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (frames < 20 && std::chrono::steady_clock::now() < deadline) frames += can.receive(f, 0.05) == drivers::CanStatus::kOk;
  }
  EXPECT_GE(frames, 20) << "feedback and wheel speed at 50 Hz, e-stop at 10 Hz";
  // Two status lines: the bench has run at least a second and a half.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  auto status_lines = [&] {
    const auto e = read_all(p.err);
    std::size_t n = 0;
    for (auto at = e.find("bench t "); at != std::string::npos; at = e.find("bench t ", at + 1)) ++n;
    return n;
  };
  while (status_lines() < 2 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(status_lines(), 2u) << read_all(p.err);
  ::kill(p.pid, SIGTERM);

  ASSERT_EQ(p.wait(60.0), 0) << read_all(p.err);
  const auto out = read_all(p.out);
  const auto j = nlohmann::json::parse(out.substr(0, out.find('\n')));
  for (const char* key : {"distance_m", "time_s", "station_m", "route_length_m", "reached_end", "max_abs_lateral_offset_m",
                          "min_boundary_distance_m", "corridor_exits", "ecu", "gps", "can", "faults", "faults_injected"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["stop_reason"], "signal");
  EXPECT_GE(j["time_s"].get<double>(), 1.5);
  EXPECT_FALSE(j["reached_end"].get<bool>());
  EXPECT_LT(j["distance_m"].get<double>(), 0.01) << "nobody drove it";
  EXPECT_EQ(j["ecu"]["mode"], "STANDBY");
  EXPECT_GT(j["route_length_m"].get<double>(), 100.0);
  EXPECT_GE(j["gps"]["epochs_sent"].get<int>(), 10);
  EXPECT_GE(j["can"]["frames_to_host"].get<int>(), frames);
  EXPECT_EQ(j["can"]["adapter_open"], false) << "the driver closed it when it went";
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir / "out/summary.json"))["time_s"], j["time_s"]);
  const auto csv = read_all(dir / "out/track.csv");
  EXPECT_EQ(csv.rfind("t_s,east_m,north_m,", 0), 0u);
  EXPECT_GE(std::count(csv.begin(), csv.end(), '\n'), 14) << "the truth at 10 Hz";
  fs::remove_all(dir);
}

TEST(SimBenchCmd, StopsAtItsDuration) {
  const auto dir = temp_dir("duration");
  Running p(dir, {"sim", "bench", "--duration", "1", "--json"});
  ASSERT_GT(p.pid, 0);
  ASSERT_EQ(p.wait(60.0), 0) << read_all(p.err);
  const auto out = read_all(p.out);
  const auto j = nlohmann::json::parse(out.substr(0, out.find('\n')), nullptr, false);
  ASSERT_TRUE(j.is_object()) << out;
  EXPECT_EQ(j["stop_reason"], "duration");
  EXPECT_GE(j["time_s"].get<double>(), 1.0) << "not before it";
  fs::remove_all(dir);
}

TEST(SimBenchCmd, SigtermStopsItWithASummary) {
  const auto dir = temp_dir("term");
  const auto cfg_path = dir / "drive.yaml";
  Running p(dir, {"sim", "bench", "--write-config", cfg_path.string(), "--faults", "estop_pause@0.2"});
  ASSERT_GT(p.pid, 0);
  ASSERT_TRUE(wait_for_file(cfg_path, 60.0)) << read_all(p.err);
  ::kill(p.pid, SIGTERM);
  ASSERT_EQ(p.wait(60.0), 0) << read_all(p.err);
  const auto out = read_all(p.out);
  EXPECT_NE(out.find("gps: /dev/pts/"), std::string::npos) << out;
  EXPECT_NE(out.find("can: slcan:/dev/pts/"), std::string::npos) << out;
  EXPECT_NE(out.find("bench: signal after"), std::string::npos) << out;
  EXPECT_NE(out.find("course not completed"), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST(SimBenchCmd, ABadFaultSpecIsRefusedNamingIt) {
  const auto dir = temp_dir("bad");
  Running p(dir, {"sim", "bench", "--faults", "estop_paws@3", "--duration", "1"});
  ASSERT_GT(p.pid, 0);
  EXPECT_EQ(p.wait(60.0), 2);
  EXPECT_NE(read_all(p.err).find("--faults:"), std::string::npos) << read_all(p.err);
  fs::remove_all(dir);
}

}  // namespace
