// `sleipnir sim --course` through the real program: the harder course's scene in the summary, the
// same for a seed, its word kept by a campaign (and in the command that reruns a trial), and a
// course option out of range refused by name with exit status 2. Cheap trials: no perception.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.hpp"

namespace {

using sleipnir::testing::run_command;
namespace fs = std::filesystem;

const std::string kBin = SLEIPNIR_BINARY;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sleipnir-course-cmd-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }

TEST(SimCourseCmd, HardCourseTrialWritesItsSceneTheSameForASeed) {
  const auto dir = temp_dir("hard");
  for (const char* run : {"a", "b"}) {
    const auto r = run_command(kBin + " sim --course hard --perception none --seed 4 --quiet --out " + (dir / run).string());
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;  // driven blind: it may hit what it cannot see
  }
  const auto a = read_json(dir / "a/summary.json"), b = read_json(dir / "b/summary.json");
  ASSERT_TRUE(a.contains("course")) << a.dump();
  for (const char* k : {"sun_azimuth_rad", "sun_elevation_rad", "ground_albedo", "ground_texture_contrast", "undulation_m"}) {
    EXPECT_TRUE(a["course"].contains(k)) << k;
  }
  EXPECT_EQ(a["course"]["undulation_m"], 0.3);
  EXPECT_EQ(a["obstacles"], b["obstacles"]);
  EXPECT_EQ(a["course"], b["course"]);
  EXPECT_EQ(a["time_s"], b["time_s"]);
  int traversable = 0, cans = 0;
  for (const auto& o : a["obstacles"]) {
    traversable += o.value("traversable", false) ? 1 : 0;
    cans += o["kind"] == "trash_can" ? 1 : 0;
  }
  EXPECT_EQ(traversable, 6);
  EXPECT_EQ(cans, 2);
  // The paper's course: no course key, the obstacles the cans alone.
  const auto p = run_command(kBin + " sim --perception none --seed 4 --quiet --out " + (dir / "paper").string());
  ASSERT_TRUE(p.exit_code == 0 || p.exit_code == 3) << p.output;
  const auto paper = read_json(dir / "paper/summary.json");
  EXPECT_FALSE(paper.contains("course"));
  ASSERT_EQ(paper["obstacles"].size(), 2u);
  EXPECT_EQ(paper["obstacles"][0]["east_m"], a["obstacles"][0]["east_m"]) << "the course's draws never move a seed's cans";
  fs::remove_all(dir);
}

TEST(SimCourseCmd, CampaignKeepsTheCourseAndRerunsWithIt) {
  const auto dir = temp_dir("campaign");
  const auto r = run_command(kBin + " sim --course hard --perception none --trials 2 --seed 1 --jobs 1 --quiet --out " +
                             (dir / "c").string());
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
  const auto manifest = read_json(dir / "c/campaign.json");
  EXPECT_EQ(manifest.dump().find("\"course\":\"hard\"") != std::string::npos, true) << manifest.dump();
  const auto summary = read_json(dir / "c/summary.json");
  ASSERT_FALSE(summary["gallery"].empty()) << summary.dump();
  for (const auto& g : summary["gallery"]) {  // each trial's rerun command runs it on the same course
    EXPECT_NE(g["command"].get<std::string>().find(" --course hard "), std::string::npos) << g["command"];
  }
  // The same folder with another course is another campaign.
  const auto other = run_command(kBin + " sim --perception none --trials 2 --seed 1 --jobs 1 --quiet --out " + (dir / "c").string());
  EXPECT_EQ(other.exit_code, 2) << other.output;
  fs::remove_all(dir);
}

TEST(SimCourseCmd, CourseOptionsOutOfRangeAreExitStatus2NamingThem) {
  const auto dir = temp_dir("bad");
  std::ofstream(dir / "rocks.yaml") << "sim:\n  site_visit:\n    course:\n      rocks: 99\n";
  std::ofstream(dir / "sun.yaml") << "sim:\n  site_visit:\n    course:\n      draw_sun: true\n"
                                     "      sun_elevation_min_rad: 1.4\n      sun_elevation_max_rad: 1.0\n";
  std::ofstream(dir / "gate.yaml") << "sim:\n  site_visit:\n    course:\n      gate: true\n      gate_gap_m: 1.2\n";
  struct Case {
    std::string args, says;
  } cases[] = {
      {"--course harder", "--course"},
      {"--config " + (dir / "rocks.yaml").string(), "rocks.yaml:4: 'sim.site_visit.course.rocks' = 99"},
      {"--config " + (dir / "sun.yaml").string(), "sim.site_visit.course.sun_elevation_min_rad: 1.4 is above sim.site_visit.course.sun_elevation_max_rad"},
      {"--config " + (dir / "gate.yaml").string(), "sim.site_visit.course.gate_gap_m: 1.2 m is too narrow for the vehicle"},
  };
  for (const auto& c : cases) {
    const auto r = run_command(kBin + " sim --perception none --quiet --out " + (dir / "o").string() + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
  }
  fs::remove_all(dir);
}

}  // namespace
