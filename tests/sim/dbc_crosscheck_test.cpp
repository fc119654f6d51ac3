// A second, independent DBC reader agrees with ours: candied (npm), reading the same
// config/atv.dbc, decodes a log recorded from a lock-step drive (computer, e-stop and emulated
// ECU on the in-memory bus) to the same raw and physical signal values.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "../drivers/can_test_util.hpp"
#include "sleipnir/drivers/candump.hpp"
#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/sim/actuator_ecu.hpp"
#include "test_data.hpp"

namespace sleipnir::sim {
namespace {

using namespace sleipnir::drivers;

/// Records 2 s of driving with steering/throttle sweeps, a PAUSE and a fault, plus one frame at
/// each limit of every signal and one id the DBC does not know.
void record_drive(const AtvProtocol& protocol, const std::string& path) {
  core::SimClock clock(1700000000.0);
  MemoryCanNetwork net(clock);
  auto ecu_node = net.attach("ecu"), computer = net.attach("computer"), estop = net.attach("estop"),
       logger = net.attach("logger");
  ActuatorEcu ecu(protocol, *ecu_node);
  AtvCommandEncoder enc(protocol), estop_enc(protocol);
  std::ofstream out(path);
  CandumpWriter writer(out);
  CanFrame f;
  for (int ms = 0; ms < 2000; ++ms) {
    clock.set(1700000000.0 + ms * 1e-3);
    const double t = ms * 1e-3;
    if (ms % 20 == 0 && ms < 1700) {  // the computer goes quiet at 1.7 s: a heartbeat fault
      enc.encode(Heartbeat{true, false}, f), computer->send(f);
      enc.encode(SteeringCommand{0.55 * std::sin(3.0 * t)}, f), computer->send(f);
      enc.encode(ThrottleCommand{0.5 + 0.5 * std::sin(2.0 * t)}, f), computer->send(f);
      enc.encode(BrakeCommand{0.0}, f), computer->send(f);
    }
    if (ms % 100 == 0) {
      estop_enc.encode(EstopStatus{ms >= 800 && ms < 1100 ? EstopState::kPause : EstopState::kRun}, f);
      estop->send(f);
    }
    ecu.set_wheel_speeds({3.0 * std::sin(t), -2.5, 29.0 * t / 2.0, -29.0 * t / 2.0});
    ecu.step(clock.now_s());
    while (logger->receive(f, 0.0) == CanStatus::kOk) writer.write(f, "can0", f.timestamp_s);
  }
  // Every signal at both limits.
  double t = clock.now_s();
  for (const auto& m : protocol.dbc().messages()) {
    for (std::size_t i = 0; i < m.signals.size(); ++i) {
      for (double v : {m.signals[i].min, m.signals[i].max}) {
        std::vector<double> phys(m.signals.size(), 0.0);
        for (std::size_t k = 0; k < m.signals.size(); ++k) phys[k] = m.signals[k].min <= 0 && m.signals[k].max >= 0 ? 0 : m.signals[k].min;
        phys[i] = v;
        ASSERT_TRUE(Dbc::encode(m, phys, f));
        writer.write(f, "can0", t += 0.001);
      }
    }
  }
  writer.write(make_can_frame(0x555, {1, 2, 3}), "can0", t += 0.001);
}

TEST(DbcCrossCheck, CandiedDecodesOurRecordedLogToTheSameValues) {
  const auto tool = testing::project_root() / "tools/dbc-check";
  if (!testing::executable("/usr/bin/node") && testing::run_process("command -v node").exit_code != 0) {
    GTEST_SKIP() << "node not installed (Debian package nodejs)";
  }
  if (!std::filesystem::exists(tool / "node_modules/candied/package.json")) {
    if (testing::run_process("command -v npm").exit_code != 0) {
      GTEST_SKIP() << "npm not installed, so candied could not be: Debian 12's nodejs has no npm (Debian package npm; "
                      "scripts/install-deps.sh installs it, then runs npm ci in "
                   << tool.string() << ")";
    }
    GTEST_SKIP() << "candied not installed in " << tool.string()
                 << "/node_modules: npm is here, but `npm ci` has not run there or failed (scripts/install-node-deps.sh "
                    "runs it; it needs the npm registry)";
  }
  const std::string dbc_path = (testing::project_root() / "config/atv.dbc").string();
  const AtvProtocol protocol = AtvProtocol::load(dbc_path);
  testing::TempDir dir;
  const std::string log = dir.file("drive.log");
  record_drive(protocol, log);

  const auto r = testing::run_process("node " + (tool / "decode_log.js").string() + " " + dbc_path + " " + log + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  std::ifstream in(log);
  CandumpReader reader(in, log);
  std::istringstream theirs(r.output);
  std::string line;
  int frames = 0, signals = 0, unknown = 0;
  std::map<std::string, int> per_message;
  std::set<int> modes;  // the ECU modes the drive went through
  std::vector<double> values;
  while (auto rec = reader.next()) {
    ASSERT_TRUE(std::getline(theirs, line)) << "candied stopped at log line " << reader.line();
    const auto j = nlohmann::json::parse(line);
    ASSERT_EQ(j["line"].get<std::size_t>(), reader.line());
    ASSERT_EQ(j["id"].get<std::uint32_t>(), rec->frame.id);
    const DbcStatus st = protocol.dbc().decode(rec->frame, values);
    if (!st) {
      EXPECT_TRUE(j["message"].is_null()) << line;
      ++unknown;
      continue;
    }
    ASSERT_EQ(j["message"].get<std::string>(), st.message->name) << line;
    ++per_message[st.message->name];
    if (st.message->name == "ActuatorFeedback" && rec->time_s < 1700000002.0) {
      modes.insert(int(values[std::size_t(st.message->signal_index("EcuMode"))]));
    }
    for (std::size_t i = 0; i < values.size(); ++i) {
      const auto& s = st.message->signals[i];
      const auto& sj = j["signals"][s.name];
      ASSERT_TRUE(sj.is_object()) << s.name << " missing in " << line;
      EXPECT_EQ(sj["raw"].get<std::int64_t>(), s.extract_raw(std::span(rec->frame.data.data(), rec->frame.dlc)))
          << s.name << " at log line " << reader.line();
      EXPECT_NEAR(sj["value"].get<double>(), values[i], 1e-9 * std::max(1.0, std::abs(values[i])))
          << s.name << " at log line " << reader.line();
      ++signals;
    }
    ++frames;
  }
  EXPECT_FALSE(std::getline(theirs, line)) << "candied printed more lines than the log has frames";
  EXPECT_TRUE(reader.errors().empty());
  EXPECT_EQ(unknown, 1);
  // The drive produced every message (commands, heartbeat, e-stop, feedback and wheel speed).
  for (const auto& m : protocol.dbc().messages()) EXPECT_GT(per_message[m.name], 2) << m.name;
  EXPECT_EQ(frames, 85 * 4 + 20 + 2 * 100 + 66);  // computer, e-stop, ECU at 50 Hz, limit frames
  EXPECT_EQ(modes, (std::set<int>{int(EcuMode::kActive), int(EcuMode::kPaused), int(EcuMode::kFault)}));
  std::printf("  candied agreed on %d frames, %d signal values\n", frames, signals);
}

}  // namespace
}  // namespace sleipnir::sim
