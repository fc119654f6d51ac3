#include "sleipnir/eval/table2.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/params.hpp"
#include "test_data.hpp"

namespace sleipnir::eval {
namespace {

using namespace sleipnir::sim;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

perception::RectifiedStereo rig() {
  perception::RectifiedStereo g;
  g.width_px = 20;
  g.height_px = 10;
  g.fx_px = g.fy_px = 500.0;
  g.baseline_m = 0.2;  // f * B = 100 px m
  return g;
}

// The paper's rules for a block of pixels (sec. III): the median of what was found, "***" when
// nothing was, 100 m for zero or negative disparity.
struct BoxCase {
  const char* name;
  std::vector<float> values;  // written row-major into the box 5 x 2 at (4, 3), the rest NaN
  BoxRangeStatus status;
  double range_m;
  int valid_px;
};

TEST(Table2, MedianRangeInBoxFollowsThePapersRules) {
  const std::vector<BoxCase> cases = {
      {"all unknown", {kNaN, kNaN, kNaN}, BoxRangeStatus::kNone, 0.0, 0},
      {"one value", {kNaN, 10.0f}, BoxRangeStatus::kRange, 10.0, 1},
      {"odd count median", {2.0f, 50.0f, 10.0f, kNaN, kNaN}, BoxRangeStatus::kRange, 10.0, 3},
      {"even count takes the upper middle", {4.0f, 5.0f, 20.0f, 1.0f}, BoxRangeStatus::kRange, 20.0, 4},
      {"outliers do not move the median", {10.0f, 10.0f, 10.0f, 900.0f, -5.0f}, BoxRangeStatus::kRange, 10.0, 5},
      {"zero median is 100 m", {0.0f, 0.0f, 3.0f}, BoxRangeStatus::kNonPositive, 100.0, 3},
      {"negative median is 100 m", {-1.0f, -2.0f, 4.0f}, BoxRangeStatus::kNonPositive, 100.0, 3},
      {"infinite disparities are not valid", {std::numeric_limits<float>::infinity(), 25.0f}, BoxRangeStatus::kRange,
       4.0, 1},
  };
  for (const auto& c : cases) {
    cv::Mat d(10, 20, CV_32FC1, cv::Scalar(kNaN));
    d.at<float>(0, 0) = 1.0f;  // outside the box: never counted
    for (std::size_t i = 0; i < c.values.size(); ++i) d.at<float>(3 + int(i) / 5, 4 + int(i) % 5) = c.values[i];
    const BoxRange r = median_range_in_box(d, cv::Rect(4, 3, 5, 2), rig());
    EXPECT_EQ(r.status, c.status) << c.name;
    EXPECT_NEAR(r.range_m, c.range_m, 1e-9) << c.name;
    EXPECT_EQ(r.valid_px, c.valid_px) << c.name;
  }
}

TEST(Table2, MedianRangeInBoxClipsTheBoxAndPrintsAsThePaper) {
  cv::Mat d(10, 20, CV_32FC1, cv::Scalar(kNaN));
  d.at<float>(9, 19) = 50.0f;
  const BoxRange r = median_range_in_box(d, cv::Rect(15, 5, 30, 30), rig());  // runs past the corner
  EXPECT_EQ(r.status, BoxRangeStatus::kRange);
  EXPECT_NEAR(r.range_m, 2.0, 1e-9);
  EXPECT_EQ(to_table_text(r), "2.00");
  EXPECT_EQ(median_range_in_box(d, cv::Rect(-40, -40, 10, 10), rig()).status, BoxRangeStatus::kNone);
  EXPECT_EQ(median_range_in_box(cv::Mat(), cv::Rect(0, 0, 5, 5), rig()).status, BoxRangeStatus::kNone);
  BoxRange none, far;
  far.status = BoxRangeStatus::kNonPositive;
  far.range_m = 100.0;
  EXPECT_EQ(to_table_text(none), "***");
  EXPECT_EQ(to_table_text(far), "100");
}

TEST(Table2, PaperTableAsPrinted) {
  const auto& t = folsom_table2();
  ASSERT_EQ(t.size(), 23u);
  int stars = 0, hundreds = 0;
  for (const auto& im : t) {
    ASSERT_EQ(im.cans.size(), 2u);
    for (const auto& c : im.cans) {
      if (!c.paper_found_m) ++stars;
      else if (*c.paper_found_m == 100.0) ++hundreds;
    }
  }
  EXPECT_EQ(stars, 11);
  EXPECT_EQ(hundreds, 8);
  EXPECT_EQ(t.front().image, 4);
  EXPECT_EQ(t.back().image, 30);
  const auto nine = table2_select({9});
  ASSERT_EQ(nine.size(), 1u);
  EXPECT_DOUBLE_EQ(nine[0].cans[0].true_m, 27.1);
  EXPECT_DOUBLE_EQ(*nine[0].cans[0].paper_found_m, 100.0);
  EXPECT_DOUBLE_EQ(nine[0].cans[1].true_m, 12.8);
  EXPECT_DOUBLE_EQ(*nine[0].cans[1].paper_found_m, 17.5);
}

TEST(Table2, SelectAndCustomLayouts) {
  const auto rows = table2_select({29, 6});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].image, 6);  // the paper's order
  try {
    table2_select({5});
    FAIL() << "image 5 is not in the table";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("table2:image 5:"), std::string::npos) << e.what();
  }
  const auto custom = table2_custom({5.0, 10.0, 15.0});
  ASSERT_EQ(custom.size(), 2u);
  EXPECT_EQ(custom[0].cans.size(), 2u);
  EXPECT_EQ(custom[1].cans.size(), 1u);
  EXPECT_FALSE(custom[1].cans[0].paper_found_m);
  EXPECT_THROW(table2_custom({-3.0}), core::InputError);
}

// A reduced table: a near row (3.4 m and 7.5 m) and a far one (27.1 m and 12.8 m) at half the
// camera's resolution, dense stereo as configured. The goal: within 5 % up to 20 m,
// within 10 % up to 30 m, none missing.
TEST(Table2, ReducedTableMeetsTheGoalWithDenseStereo) {
  Table2Setup setup;
  setup.table2.camera_scale = 0.5;
  const auto r = run_table2(table2_select({6, 9}), setup, {6});
  ASSERT_EQ(r.cans.size(), 4u);
  EXPECT_EQ(r.width_px, 640);
  for (const auto& c : r.cans) {
    SCOPED_TRACE("image " + std::to_string(c.image) + " can " + std::to_string(c.can));
    ASSERT_EQ(c.found.status, BoxRangeStatus::kRange);
    EXPECT_GT(c.found.valid_px, 20);
    EXPECT_LE(std::abs(*c.error_pct()), c.true_m <= 20.0 ? 5.0 : 10.0) << c.found.range_m;
    // The cans stand where the table says: the renderer's truth in the box is the true range.
    EXPECT_NEAR(c.truth.range_m, c.true_m, 0.01 * c.true_m);
    // Can 1 left of the axis: in the upright view, left columns; the mirror box's view is transposed.
    EXPECT_GT(c.box_px.height, 0);
  }
  EXPECT_LT(r.cans[0].box_px.y, r.cans[1].box_px.y);  // can 1 (left) above can 2 in the transposed view
  EXPECT_TRUE(r.goal().met());

  const auto j = r.to_json();
  ASSERT_TRUE(j.contains("cans"));
  ASSERT_EQ(j["cans"].size(), 4u);
  for (const char* key : {"true_m", "found_m", "paper_found_m", "truth_render_m", "error_pct"}) {
    EXPECT_TRUE(j["cans"][0].contains(key)) << key;
  }
  EXPECT_DOUBLE_EQ(j["cans"][0]["paper_found_m"].get<double>(), 3.4);
  EXPECT_DOUBLE_EQ(j["cans"][2]["paper_found_m"].get<double>(), 100.0);  // the paper's 100 for image 9
  EXPECT_TRUE(j["goal"]["met"].get<bool>());
  const std::string md = r.markdown();
  EXPECT_NE(md.find("| 9 | 1 | 27.1 | 100.0 |"), std::string::npos) << md;

  ASSERT_EQ(r.frames.size(), 1u);
  const cv::Mat picture = table2_picture(r, true);
  EXPECT_EQ(picture.type(), CV_8UC3);
  EXPECT_EQ(picture.cols, 2 * 640);  // upright view and depth map side by side
  EXPECT_GT(picture.rows, 256);
}

// The farthest cans the goal covers (29.3 m, a disparity of 11 px) on the full 1280 x 1024 sensor:
// within 10 %. (At half resolution, 5.6 px, dense stereo finds them at 33 m: BENCHMARKS.md.)
TEST(Table2, FarRowOnTheFullSensorWithin10Percent) {
  const Table2Setup setup;  // the configured camera, dense stereo
  const auto r = run_table2(table2_select({23}), setup);
  ASSERT_EQ(r.cans.size(), 2u);
  EXPECT_EQ(r.width_px, 1280);
  for (const auto& c : r.cans) {
    ASSERT_EQ(c.found.status, BoxRangeStatus::kRange);
    EXPECT_LE(std::abs(*c.error_pct()), 10.0) << c.found.range_m;
    EXPECT_FALSE(c.paper_found_m);  // the paper found nothing there
  }
  EXPECT_NE(r.markdown().find("| 23 | 1 | 29.3 | *** |"), std::string::npos);
}

// The vehicle's perception on the full sensor (config/vehicle.yaml: dense with 128 disparities and a
// 17 px window, half scale but for the fovea, perception.dense_detail): the goal on the rows with the
// nearest cans the fovea does not cover (3.4 m beside 7.5 m; 6.1 m, whose top stands in the fovea,
// beside 19.2 m), the fovea's own (12.8 m, 27.1 m) and its far edge (29.3 m, 30.5 m). The output is
// at half scale: the picture keeps the frame's size.
TEST(Table2, TheVehiclesPerceptionMeetsTheGoalOnTheFullSensor) {
  Table2Setup setup;
  const auto vehicle = core::ConfigFile::load((testing::project_root() / "config/vehicle.yaml").string());
  setup.stereo.dense = vehicle.section<perception::DenseStereoOptions>("perception.dense_stereo");
  setup.stereo.dense_detail = vehicle.section<perception::DenseDetailOptions>("perception.dense_detail");
  ASSERT_TRUE(setup.stereo.dense_detail.enabled);
  const auto r = run_table2(table2_select({6, 8, 9, 24}), setup, {24});
  ASSERT_EQ(r.cans.size(), 8u);
  EXPECT_EQ(r.width_px, 1280);
  for (const auto& c : r.cans) {
    SCOPED_TRACE("image " + std::to_string(c.image) + " can " + std::to_string(c.can));
    ASSERT_EQ(c.found.status, BoxRangeStatus::kRange);
    EXPECT_LE(std::abs(*c.error_pct()), c.true_m <= 20.0 ? 5.0 : 10.0) << c.found.range_m;
  }
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(r.frames[0].disparity.disparity.size(), r.frames[0].left.size());
}

// The other matchers on the same reduced table: the sparse method with the accurate preset
// (config/stereo.yaml) and OpenCV's StereoBM, the peer.
TEST(Table2, ReducedTableWithSparseAccurateAndStereoBm) {
  Table2Setup sparse;
  sparse.table2.camera_scale = 0.5;
  sparse.perception = "sparse";
  sparse.stereo.sparse = core::ConfigFile::load((testing::project_root() / "config/stereo.yaml").string())
                      .section<perception::SparseStereoOptions>("perception.sparse_stereo");
  Table2Setup bm;
  bm.table2.camera_scale = 0.5;
  bm.perception = "bm";
  for (const Table2Setup* setup : {&sparse, &bm}) {
    const auto r = run_table2(table2_select({6, 9}), *setup);
    EXPECT_EQ(r.perception, setup->perception);
    ASSERT_EQ(r.cans.size(), 4u);
    for (const auto& c : r.cans) {
      SCOPED_TRACE(setup->perception + " image " + std::to_string(c.image) + " can " + std::to_string(c.can));
      ASSERT_EQ(c.found.status, BoxRangeStatus::kRange);
      EXPECT_LE(std::abs(*c.error_pct()), c.true_m <= 20.0 ? 5.0 : 10.0) << c.found.range_m;
    }
  }
}

// The shipped search (64 px) is sized for the half-scale trial camera; a can nearer than f B / 63
// aliases to a far range unless the search is widened to reach it (search_margin).
TEST(Table2, SearchReachesTheNearestCan) {
  Table2Setup setup;
  setup.table2.camera_scale = 0.5;   // f B = 165 px m: 2.2 m is 75 px
  setup.table2.lateral_offset_m = 0.0;
  const auto widened = run_table2(table2_custom({2.2}), setup);
  ASSERT_EQ(widened.cans[0].found.status, BoxRangeStatus::kRange);
  EXPECT_LE(std::abs(*widened.cans[0].error_pct()), 5.0) << widened.cans[0].found.range_m;
  setup.table2.search_margin = 0.0;  // as configured
  const auto configured = run_table2(table2_custom({2.2}), setup);
  ASSERT_EQ(configured.cans[0].found.status, BoxRangeStatus::kRange);
  EXPECT_GT(std::abs(*configured.cans[0].error_pct()), 20.0) << configured.cans[0].found.range_m;
}

// A can out of the camera's view has no box: "***", and it counts as missing for the goal.
TEST(Table2, CanOutOfViewIsMissing) {
  Table2Setup setup;
  setup.table2.camera_scale = 0.25;
  setup.table2.lateral_offset_m = 4.0;  // at 3 m, far outside the field of view
  const auto r = run_table2(table2_custom({3.0}), setup);
  ASSERT_EQ(r.cans.size(), 1u);
  EXPECT_EQ(r.cans[0].found.status, BoxRangeStatus::kNone);
  EXPECT_FALSE(r.cans[0].error_pct());
  EXPECT_EQ(r.goal().missing_upto_30m, 1);
  EXPECT_FALSE(r.goal().met());
  EXPECT_TRUE(r.to_json()["cans"][0]["found_m"].is_null());
}

TEST(Table2, RefusesBadOptions) {
  Table2Setup scale;
  scale.table2.camera_scale = 3.0;
  EXPECT_THROW(run_table2(table2_custom({5.0}), scale), core::InputError);
  Table2Setup matcher;
  matcher.perception = "lidar";
  EXPECT_THROW(run_table2(table2_custom({5.0}), matcher), core::InputError);
}

}  // namespace
}  // namespace sleipnir::eval
