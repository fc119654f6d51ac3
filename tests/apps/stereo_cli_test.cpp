// `sleipnir stereo` end to end: JSON contract, ground-truth metrics, outputs, mirror-box frames, errors.

#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "run_command.hpp"
#include "sleipnir/perception/mirror_box.hpp"
#include "test_data.hpp"

namespace {

using sleipnir::testing::run_command;
const std::string kBin = SLEIPNIR_BINARY;

nlohmann::json last_json_line(const std::string& out) {
  const auto start = out.rfind("\n{");
  return nlohmann::json::parse(start == std::string::npos ? out : out.substr(start + 1));
}

TEST(StereoCli, JsonWithGroundTruthForSparseAndSgbm) {
  SLEIPNIR_REQUIRE_SHARED_DATA(dir, "stereo/tsukuba/left.png");
  const std::string d = dir.parent_path().string() + "/";
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string common = " stereo --left " + d + "left.png --right " + d + "right.png --gt " + d +
                             "disp_gt.png --gt-scale 16 --mask " + d + "nonocc.png --max-disparity 16 --json";
  const auto r = run_command(kBin + common + " --out " + (tmp / "sleipnir_sparse_disp.png").string() + " --viz " +
                             (tmp / "sleipnir_sparse_viz.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = last_json_line(r.output);
  EXPECT_EQ(j["method"], "sparse");
  EXPECT_EQ(j["width"], 384);
  EXPECT_EQ(j["height"], 288);
  for (const char* k : {"ms", "points", "density", "bad1", "bad2", "bad3", "median_abs_err_px"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_GT(j["points"].get<int>(), 2000);
  EXPECT_LT(j["bad1"].get<double>(), 0.033) << "below SGBM's 3.3 %";
  const cv::Mat disp = cv::imread((tmp / "sleipnir_sparse_disp.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(disp.type(), CV_16UC1);
  EXPECT_GT(cv::countNonZero(disp), 1500);
  EXPECT_FALSE(cv::imread((tmp / "sleipnir_sparse_viz.png").string()).empty());

  const auto s = run_command(kBin + common + " --method sgbm");
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const auto js = last_json_line(s.output);
  EXPECT_EQ(js["method"], "sgbm");
  EXPECT_GT(js["density"].get<double>(), 0.9);
  EXPECT_LT(js["bad1"].get<double>(), 0.05);
}

TEST(StereoCli, MirrorBoxFrameMatchesLikeThePair) {
  SLEIPNIR_REQUIRE_SHARED_DATA(dir, "stereo/venus/left.png");
  // Build the frame the mirror box would record for Venus turned on its side: the upper view is the
  // transposed left image, the lower the transposed right one.
  cv::Mat l = cv::imread((dir.parent_path() / "left.png").string(), cv::IMREAD_GRAYSCALE);
  cv::Mat r = cv::imread((dir.parent_path() / "right.png").string(), cv::IMREAD_GRAYSCALE);
  cv::Mat lt, rt;
  cv::transpose(l, lt);
  cv::transpose(r, rt);
  const std::string frame = (std::filesystem::temp_directory_path() / "sleipnir_mirror_frame.png").string();
  cv::imwrite(frame, sleipnir::perception::compose_mirror_frame(lt, rt));
  const auto a = run_command(kBin + " stereo --frame " + frame + " --max-disparity 20 --json");
  const auto b = run_command(kBin + " stereo --left " + (dir.parent_path() / "left.png").string() + " --right " +
                             (dir.parent_path() / "right.png").string() + " --max-disparity 20 --json");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(last_json_line(a.output)["points"], last_json_line(b.output)["points"]);
  EXPECT_EQ(last_json_line(a.output)["width"], 434);
}

TEST(StereoCli, BadInputIsNamed) {
  const auto r = run_command(kBin + " stereo --left /nonexistent/l.png --right /nonexistent/r.png");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/l.png: no such file"), std::string::npos) << r.output;
  const std::string odd = (std::filesystem::temp_directory_path() / "sleipnir_odd_frame.png").string();
  cv::imwrite(odd, cv::Mat(101, 64, CV_8UC1, cv::Scalar(9)));
  const auto f = run_command(kBin + " stereo --frame " + odd);
  EXPECT_EQ(f.exit_code, 2);
  EXPECT_NE(f.output.find("frame height 101 px is odd"), std::string::npos) << f.output;
}

}  // namespace
