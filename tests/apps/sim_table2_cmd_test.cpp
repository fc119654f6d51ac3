// `sleipnir sim table2`: the paper's Table 2 in simulation, through the real binary.

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "run_command.hpp"

namespace {

using sleipnir::testing::run_command;
namespace fs = std::filesystem;

const std::string kBin = SLEIPNIR_BINARY;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sleipnir-table2-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(SimTable2Cmd, ReducedTableAsJsonWithFilesAndNoTrial) {
  const auto dir = temp_dir("json");
  // Run in an empty folder: the site-visit trial (the `sim` callback) would write a sim-* report there.
  const auto r = run_command("cd " + dir.string() + " && " + kBin +
                             " sim table2 --images 29 --camera-scale 0.5 --json --out out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(0, r.output.find('\n')));
  ASSERT_EQ(j["cans"].size(), 2u);
  for (const auto& c : j["cans"]) {
    for (const char* key : {"true_m", "found_m", "paper_found_m", "truth_render_m", "error_pct"}) {
      EXPECT_TRUE(c.contains(key)) << key;
    }
    EXPECT_NEAR(c["found_m"].get<double>(), c["true_m"].get<double>(), 0.05 * c["true_m"].get<double>());
  }
  EXPECT_DOUBLE_EQ(j["cans"][0]["paper_found_m"].get<double>(), 11.4);
  EXPECT_TRUE(j["cans"][1]["paper_found_m"].is_null());  // the paper's ***
  EXPECT_EQ(j["perception"], "dense");                   // the shipped perception is none: dense runs
  EXPECT_TRUE(fs::exists(dir / "out/table2.md"));
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir / "out/table2.json"))["cans"].size(), 2u);
  const cv::Mat png = cv::imread((dir / "out/table2.png").string());
  EXPECT_EQ(png.cols, 2 * 640);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.path().filename() == "out" ? 0 : 1;
  EXPECT_EQ(entries, 0) << "the site-visit trial ran too";
  fs::remove_all(dir);
}

TEST(SimTable2Cmd, MarkdownTableOnStdout) {
  const auto r = run_command(kBin + " sim table2 --ranges 8 --camera-scale 0.25");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("| image | can | true (m) | paper found (m) | our found (m) |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| 0 | 1 | 8.0 | *** |"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("succeeded"), std::string::npos) << r.output;
}

TEST(SimTable2Cmd, UnknownImageIsRefusedByNumber) {
  const auto r = run_command(kBin + " sim table2 --images 5 --camera-scale 0.25");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("table2:image 5: the paper's Table 2 has no such image"), std::string::npos) << r.output;
}

}  // namespace
