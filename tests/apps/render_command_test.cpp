// `sleipnir render` end to end: the program writes pictures that decode and a JSON summary.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

namespace {

std::string run(const std::string& args, int* rc) {
  const std::string cmd = std::string(SLEIPNIR_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  const int status = p ? pclose(p) : -1;
  *rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

TEST(RenderCommand, WritesFrameDepthAndBoxes) {
  const auto dir = std::filesystem::temp_directory_path() / ("sleipnir_render_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "camera.yaml") << "sim:\n  camera:\n    width_px: 320\n    height_px: 256\n    focal_px: 275\n";
    std::ofstream(dir / "scene.yaml") << "obstacles:\n  - {kind: trash_can, east_m: 8.0, north_m: 0.5}\n"
                                         "  - {kind: trash_can, east_m: 14.0, north_m: -1.0}\n";
  }
  int rc = 0;
  const std::string out = run("render --config " + (dir / "camera.yaml").string() + " --scene " +
                                  (dir / "scene.yaml").string() + " --out " + (dir / "out").string() + " --json",
                              &rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out);
  ASSERT_EQ(j["boxes"].size(), 2u) << out;
  EXPECT_EQ(j["boxes"][0]["kind"], "trash_can");
  EXPECT_NEAR(j["boxes"][0]["range_m"].get<double>(), 7.0, 0.05);  // camera 1 m ahead of the origin
  const cv::Mat frame = cv::imread((dir / "out" / "frame.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(frame.cols, 320);
  EXPECT_EQ(frame.rows, 256);
  const cv::Mat depth = cv::imread((dir / "out" / "depth.png").string(), cv::IMREAD_COLOR);
  EXPECT_EQ(depth.cols, 320);
  EXPECT_EQ(depth.rows, 128);  // the upper view, upright
  const cv::Mat left = cv::imread((dir / "out" / "left.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(left.cols, 128);   // transposed: rows are the epipolar lines
  EXPECT_EQ(left.rows, 320);
  std::filesystem::remove_all(dir);
}

TEST(RenderCommand, BadSceneNamesFileAndLine) {
  const auto path = std::filesystem::temp_directory_path() / ("sleipnir_bad_scene_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << "obstacles:\n  - {kind: trash_can, east_m: 8.0}\n  - {kind: tree}\n";
  int rc = 0;
  const std::string out = run("render --scene " + path.string() + " --out /tmp", &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find(path.string() + ":3: 'obstacles[1].kind' = 'tree' is not one of"), std::string::npos) << out;
  std::filesystem::remove(path);
}

}  // namespace
