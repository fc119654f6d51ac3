// `sleipnir drive`: its configuration is checked before anything moves. (The bench test, drive
// against the emulated receiver and ECU, is in drive_bench_test.cpp.)

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "run_command.hpp"

namespace {

using sleipnir::testing::run_command;
namespace fs = std::filesystem;

const std::string kBin = SLEIPNIR_BINARY;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sleipnir-drive-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(DriveCommand, TheShippedVehicleConfigurationLoadsUpToTheSerialPort) {
  // Every section of config/vehicle.yaml is read and the rig file loaded before the devices are
  // opened; the first device is the GPS port, which this machine does not have.
  const auto dir = temp_dir("shipped");
  std::stringstream text;
  text << std::ifstream("config/vehicle.yaml").rdbuf();
  const auto cfg = dir / "vehicle.yaml";
  std::ofstream(cfg) << replaced(text.str(), "/dev/ttyUSB0", (dir / "no-such-tty").string());
  const auto r = run_command(kBin + " drive --config " + cfg.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find((dir / "no-such-tty").string() + ": cannot open serial port"), std::string::npos) << r.output;
}

TEST(DriveCommand, APerceptionWithoutACameraIsRefusedNamingTheKey) {
  const auto dir = temp_dir("nocam");
  const auto cfg = dir / "c.yaml";
  std::ofstream(cfg) << "camera:\n  source: \"none\"\ncontrol:\n  autopilot:\n    perception: \"sparse\"\n";
  const auto r = run_command(kBin + " drive --config " + cfg.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(cfg.string() + ":camera.source: control.autopilot.perception is 'sparse' but there is no camera"),
            std::string::npos)
      << r.output;
}

TEST(DriveCommand, ABadValueOrRouteIsRefusedWithItsSource) {
  const auto dir = temp_dir("bad");
  const auto cfg = dir / "c.yaml";
  std::ofstream(cfg) << "drive:\n  control_rate_hz: 500\n";
  auto r = run_command(kBin + " drive --config " + cfg.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("control_rate_hz"), std::string::npos) << r.output;
  std::ofstream(cfg) << "control:\n  autopilot:\n    perception: \"none\"\n";
  std::ofstream(dir / "r.rddf") << "1,34.87,-116.95,12,8\n2,34.87,north,12,8\n";
  r = run_command(kBin + " drive --config " + cfg.string() + " --route " + (dir / "r.rddf").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("r.rddf:2"), std::string::npos) << r.output;
}

}  // namespace
