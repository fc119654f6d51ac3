// `sleipnir can record|decode|play`, run as a user runs them.

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../drivers/can_test_util.hpp"
#include "../drivers/pty_link.hpp"
#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/drivers/candump.hpp"
#include "test_data.hpp"

namespace sleipnir {
namespace {

using namespace sleipnir::drivers;

std::string sleipnir_cmd() { return SLEIPNIR_BINARY; }

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] == '{') out.push_back(nlohmann::json::parse(line));
  }
  return out;
}

TEST(CanDecode, EveryFrameBecomesAJsonLineWithUnitsAndUnknownIdsAreListed) {
  const auto protocol = AtvProtocol::load((testing::project_root() / "config/atv.dbc").string());
  testing::TempDir dir;
  const std::string log = dir.file("drive.log");
  {
    std::ofstream out(log);
    CandumpWriter w(out);
    AtvCommandEncoder enc(protocol);
    CanFrame f;
    enc.encode(SteeringCommand{-0.25}, f);
    w.write(f, "can0", 1700000000.5);
    enc.encode(EstopStatus{EstopState::kPause}, f);
    w.write(f, "can0", 1700000000.52);
    w.write(make_can_frame(0x7A0, {0xAB}), "can0", 1700000000.53);
    out << "(1700000000.540000) can0 100#ZZ\n";  // a corrupt line
    f.data[2] ^= 0xFF;                             // a corrupt frame: checksum fails
    w.write(f, "can0", 1700000000.55);
  }
  const auto r = testing::run_process(sleipnir_cmd() + " can decode " + log + " 2>" + dir.file("err.txt"));
  const std::string err = testing::read_text(dir.file("err.txt"));
  EXPECT_EQ(r.exit_code, 2) << "a bad line is bad input: exit status 2; " << err;
  const auto lines = json_lines(r.output);
  ASSERT_EQ(lines.size(), 4u) << r.output;
  EXPECT_DOUBLE_EQ(lines[0]["time_s"].get<double>(), 1700000000.5);
  EXPECT_EQ(lines[0]["message"], "SteeringCommand");
  EXPECT_EQ(lines[0]["id"], "0x100");
  EXPECT_DOUBLE_EQ(lines[0]["signals"]["SteeringAngleCmd"]["value"].get<double>(), -0.25);
  EXPECT_EQ(lines[0]["signals"]["SteeringAngleCmd"]["unit"], "rad");
  EXPECT_EQ(lines[0]["signals"]["SteeringCounter"]["value"], 0);
  EXPECT_EQ(lines[0]["integrity"], "ok");
  EXPECT_EQ(lines[1]["message"], "EstopStatus");
  EXPECT_EQ(lines[1]["id"], "0x18FF0A50");
  EXPECT_EQ(lines[1]["signals"]["EstopState"]["label"], "PAUSE");
  EXPECT_EQ(lines[2]["unknown"], true);
  EXPECT_EQ(lines[2]["id"], "0x7A0");
  EXPECT_EQ(lines[2]["data"], "AB");
  EXPECT_EQ(lines[3]["integrity"], "bad checksum");
  EXPECT_NE(err.find(log + ":4: character 30: expected data as pairs of hex digits"), std::string::npos) << err;
  EXPECT_NE(err.find("decoded 3 frames; ids not in config/atv.dbc: 0x7A0 (1); 1 bad lines"), std::string::npos) << err;
}

TEST(CanDecode, AMissingLogIsNamed) {
  const auto r = testing::run_process(sleipnir_cmd() + " can decode /nonexistent.log 2>&1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("sleipnir: /nonexistent.log: no such file"), std::string::npos) << r.output;
}

TEST(CanRecord, WritesWhatAnSlcanAdapterReceivesAsACandumpLog) {
  testing::PtyPort adapter;
  testing::TempDir dir;
  const std::string log = dir.file("rec.log");
  FILE* proc = ::popen((sleipnir_cmd() + " can record --bus slcan:" + adapter.device() + "@500000 -o " + log +
                        " --count 3 --interface vcan0 2>&1")
                           .c_str(),
                       "r");
  ASSERT_NE(proc, nullptr);
  std::vector<std::string> commands;
  for (int i = 0; i < 3; ++i) {
    commands.push_back(adapter.read_line(5000));
    adapter.write("\r");
  }
  EXPECT_EQ(commands, (std::vector<std::string>{"C", "S6", "O"}));
  adapter.write("t1002ABCD\rT18FF0A50103\rr2008\r");
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, proc)) out += buf;
  EXPECT_EQ(::pclose(proc), 0) << out;
  EXPECT_NE(out.find("recorded 3 frames from slcan:" + adapter.device() + "@500000"), std::string::npos) << out;
  std::ifstream in(log);
  CandumpReader reader(in, log);
  std::vector<std::string> frames;
  double first_s = 0;
  while (auto r = reader.next()) {
    EXPECT_EQ(r->interface, "vcan0");
    if (frames.empty()) first_s = r->time_s;
    frames.push_back(to_string(r->frame));
  }
  EXPECT_EQ(frames, (std::vector<std::string>{"100#ABCD", "18FF0A50#03", "200#R8"}));
  const double now_s = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  EXPECT_NEAR(first_s, now_s, 60.0) << "log times are seconds since the Unix epoch, as candump writes";
  // Status requests (F, every can.slcan_status_period_s) come among the commands; the last is C.
  std::string last = adapter.read_line(2000);
  while (last == "F") last = adapter.read_line(2000);
  EXPECT_EQ(last, "C") << "the channel is closed at the end";
}

TEST(CanPlay, SendsALogOntoAnSlcanBusInOrderAndAtItsPace) {
  testing::PtyPort adapter;
  testing::TempDir dir;
  const std::string log = dir.file("play.log");
  std::ofstream(log) << "(1700000000.000000) can0 100#0102\n"
                        "(1700000000.050000) can0 18FF0A50#020000\n"
                        "(1700000000.060000) can0 20000040#0000000000000000\n"
                        "(1700000000.100000) can0 201#\n";
  const auto start = std::chrono::steady_clock::now();
  FILE* proc = ::popen((sleipnir_cmd() + " can play " + log + " --bus slcan:" + adapter.device() + "@125000 2>&1").c_str(), "r");
  ASSERT_NE(proc, nullptr);
  std::vector<std::string> lines;
  for (int i = 0; i < 3; ++i) {
    lines.push_back(adapter.read_line(5000));
    adapter.write("\r");
  }
  for (int i = 0; i < 3; ++i) lines.push_back(adapter.read_line(5000));
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, proc)) out += buf;
  EXPECT_EQ(::pclose(proc), 0) << out;
  EXPECT_EQ(lines, (std::vector<std::string>{"C", "S4", "O", "t10020102", "T18FF0A503020000", "t2010"}))
      << "the error frame is not replayed";
  EXPECT_GE(elapsed_s, 0.1) << "frames keep their 100 ms spacing";
  EXPECT_NE(out.find("played 3 frames onto slcan:"), std::string::npos) << out;
}

}  // namespace
}  // namespace sleipnir

namespace sleipnir {
namespace {

TEST(CanDrill, WritesThePictureTheLogAndASummary) {
  testing::TempDir dir;
  const auto r = testing::run_process(sleipnir_cmd() + " can drill --json --out " + dir.file("d") + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j["events"].size(), 9u);
  EXPECT_EQ(j["events"][0]["event"], "steering command stops");
  EXPECT_NEAR(j["events"][0]["detect_s"].get<double>(), 0.181, 1e-6);
  EXPECT_TRUE(std::filesystem::file_size(dir.file("d/drill.png")) > 10000);
  // The drill's log decodes with no integrity failures except the one corrupt frame it injects.
  const auto dec = testing::run_process(sleipnir_cmd() + " can decode " + dir.file("d/drill.log") + " 2>/dev/null");
  ASSERT_EQ(dec.exit_code, 0);
  int bad = 0, lines = 0;
  for (const auto& l : json_lines(dec.output)) {
    ++lines;
    if (l.value("integrity", "ok") != "ok") ++bad;
  }
  EXPECT_EQ(bad, 1);
  EXPECT_EQ(lines, j["frames"].get<int>());
}

}  // namespace
}  // namespace sleipnir
