#include "sleipnir/perception/polyline.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sleipnir/perception/sparse_stereo.hpp"

namespace sleipnir::perception {
namespace {

SparseStereoOptions synthetic_options() {
  SparseStereoOptions o = SparseStereoOptions::accurate();
  o.matching.max_disparity_px = 24;
  return o;
}

// A bright rectangle on a dark ground, the right view shifted left by `d` px.
void rectangle_pair(double d, cv::Mat& left, cv::Mat& right) {
  left = cv::Mat(150, 220, CV_8UC1, cv::Scalar(40));
  right = left.clone();
  cv::rectangle(left, cv::Rect(70, 40, 90, 70), cv::Scalar(200), cv::FILLED);
  cv::rectangle(right, cv::Rect(70 - int(d), 40, 90, 70), cv::Scalar(200), cv::FILLED);
}

TEST(Polylines, RectangleGivesItsSidesAtOneDisparity) {
  cv::Mat left, right;
  rectangle_pair(8, left, right);
  const SparseStereo matcher(synthetic_options());
  const auto res = matcher.compute(left, right, RectifiedStereo{});
  // The two sides across the epipolar line: long polylines at x = 70 (+) and x = 160 (-), all at d = 8.
  int sides = 0;
  for (const auto& p : res.polylines) {
    if (p.run != PolylineRun::kAcross || p.vertices.size() < 12) continue;
    const double x = p.vertices[p.vertices.size() / 2].x_px;
    const bool at_left_side = std::fabs(x - 69.5) < 1.0, at_right_side = std::fabs(x - 159.5) < 1.0;
    ASSERT_TRUE(at_left_side || at_right_side) << "a long across polyline at x = " << x;
    EXPECT_EQ(p.polarity, at_left_side ? 1 : -1);
    for (const auto& v : p.vertices) {
      ASSERT_TRUE(std::isfinite(v.disparity_px));
      EXPECT_NEAR(v.disparity_px, 8.0, 0.25);
    }
    ++sides;
  }
  EXPECT_EQ(sides, 2);
  // The top and bottom run along the epipolar line and carry no stereo of their own.
  int along = 0;
  for (const auto& p : res.polylines) along += p.run == PolylineRun::kAlong && p.vertices.size() >= 12;
  EXPECT_EQ(along, 2);
}

TEST(Polylines, DepthStepSplitsTheEdge) {
  // Two stacked blocks whose left sides line up in the left view; the upper is far (d = 4), the
  // lower near (d = 12): the edge at x = 70 must become two polylines, one per depth.
  cv::Mat left(160, 220, CV_8UC1, cv::Scalar(40)), right = left.clone();
  cv::rectangle(left, cv::Rect(70, 30, 90, 50), cv::Scalar(200), cv::FILLED);
  cv::rectangle(left, cv::Rect(70, 80, 90, 50), cv::Scalar(130), cv::FILLED);
  cv::rectangle(right, cv::Rect(66, 30, 90, 50), cv::Scalar(200), cv::FILLED);
  cv::rectangle(right, cv::Rect(58, 80, 90, 50), cv::Scalar(130), cv::FILLED);
  const auto res = SparseStereo(synthetic_options()).compute(left, right, RectifiedStereo{});
  bool far_line = false, near_line = false;
  for (const auto& p : res.polylines) {
    if (p.run != PolylineRun::kAcross || p.vertices.size() < 6) continue;
    if (std::fabs(p.vertices.front().x_px - 69.5) > 1.5) continue;
    float lo = 1e9f, hi = -1e9f;
    for (const auto& v : p.vertices) {
      if (!v.measured) continue;
      lo = std::min(lo, v.disparity_px);
      hi = std::max(hi, v.disparity_px);
    }
    EXPECT_LE(hi - lo, 2.0f) << "one polyline holds both depths";
    far_line = far_line || std::fabs(hi - 4.0f) < 0.5f;
    near_line = near_line || std::fabs(lo - 12.0f) < 0.5f;
  }
  EXPECT_TRUE(far_line);
  EXPECT_TRUE(near_line);
}

TEST(Polylines, MatchedPolylinesPairOneToOne) {
  cv::Mat left, right;
  rectangle_pair(10, left, right);
  const auto res = SparseStereo(synthetic_options()).compute(left, right, RectifiedStereo{});
  std::vector<int> claimed(res.right_polylines.size(), 0);
  int matched = 0;
  for (std::size_t i = 0; i < res.polylines.size(); ++i) {
    const int j = res.polylines[i].partner;
    if (j < 0) continue;
    ++matched;
    ++claimed[std::size_t(j)];
    EXPECT_EQ(res.right_polylines[std::size_t(j)].partner, int(i));
  }
  EXPECT_GE(matched, 2);
  for (int c : claimed) EXPECT_LE(c, 1);
}

TEST(Polylines, FillInterpolatesAlongTheChain) {
  Polyline p;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (float d : {nan, 4.0f, nan, nan, 10.0f, nan}) {
    PolylineVertex v;
    v.disparity_px = d;
    v.measured = std::isfinite(d);
    p.vertices.push_back(v);
  }
  fill_disparities(p);
  const float expected[] = {4.0f, 4.0f, 6.0f, 8.0f, 10.0f, 10.0f};
  for (std::size_t k = 0; k < 6; ++k) EXPECT_FLOAT_EQ(p.vertices[k].disparity_px, expected[k]) << k;
  Polyline none;
  none.vertices.resize(3);
  fill_disparities(none);
  EXPECT_FALSE(none.has_disparity()) << "no known point: stays unknown (purple)";
}

TEST(Polylines, SimplifyDropsPointsOnAStraightLine) {
  // A straight run with one corner: only the ends and the corner survive.
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k <= 5; ++k) pts.emplace_back(k * 0.1, 0.0, 5.0);
  for (int k = 1; k <= 5; ++k) pts.emplace_back(0.5, k * 0.1, 5.0);
  const auto s = simplify_polyline(pts, 0.01);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_TRUE(s[1].isApprox(Eigen::Vector3d(0.5, 0.0, 5.0)));
  EXPECT_EQ(simplify_polyline(pts, -1.0).size(), pts.size()) << "a negative tolerance keeps every point";
}

TEST(Polylines, MetresFollowZEqualsFBOverD) {
  Polyline p;
  for (int k = 0; k < 4; ++k) {
    PolylineVertex v;
    v.x_px = 100.0f;
    v.y_px = 50.0f + 10.0f * k;
    v.disparity_px = 20.0f;
    p.vertices.push_back(v);
  }
  RectifiedStereo g;
  g.fx_px = g.fy_px = 800;
  g.cx_px = 100;
  g.cy_px = 50;
  g.baseline_m = 0.5;
  const auto m = polylines_to_metres({p}, g, 0.001);
  ASSERT_EQ(m.size(), 1u);
  ASSERT_EQ(m[0].vertices_m.size(), 2u) << "a straight vertical line keeps its ends";
  EXPECT_NEAR(m[0].vertices_m[0].z(), 800 * 0.5 / 20, 1e-9);
  EXPECT_NEAR(m[0].vertices_m[1].y(), 30.0 * 20.0 / 800, 1e-9);
}

TEST(Polylines, RectangleTopAndBottomTakeTheSidesDisparity) {
  // The top and bottom run along the epipolar line: with no stereo of their own they are joined to
  // the sides they touch and filled from them (II.D), so the whole outline is at d = 8.
  cv::Mat left, right;
  rectangle_pair(8, left, right);
  SparseStereoOptions o = synthetic_options();
  o.polylines.join_unmatched_reach_fields = 1.5;
  const auto res = SparseStereo(o).compute(left, right, RectifiedStereo{});
  int along = 0;
  for (const auto& p : res.polylines) {
    if (p.run != PolylineRun::kAlong || p.vertices.size() < 12) continue;
    ++along;
    for (const auto& v : p.vertices) {
      ASSERT_TRUE(std::isfinite(v.disparity_px)) << "y = " << v.y_px;
      EXPECT_NEAR(v.disparity_px, 8.0, 0.25);
    }
  }
  EXPECT_EQ(along, 2);
  o.polylines.join_unmatched_reach_fields = 0.0;  // the default
  int unmatched = 0;  // the top edge: not one of its fields matched (the bottom has a corner that is)
  for (const auto& p : SparseStereo(o).compute(left, right, RectifiedStereo{}).polylines) {
    if (p.run != PolylineRun::kAlong || p.vertices.size() < 12) continue;
    if (std::none_of(p.vertices.begin(), p.vertices.end(), [](const PolylineVertex& v) { return v.measured; })) {
      ++unmatched;
      EXPECT_FALSE(p.has_disparity()) << "not joined: stays unknown (purple)";
    }
  }
  EXPECT_GE(unmatched, 1);
}

// Constructed polylines on a rectangular grid of 4 px fields: the effect of each II.D / II.E step
// is known exactly.
FieldGrid test_grid() {
  FieldGrid g;
  g.rows = 30;
  g.cols = 40;
  g.spacing_x_px = g.spacing_y_px = 4;
  g.hexagonal = false;
  return g;
}

// A polyline across the epipolar line in grid column `col`, rows row0 to row1 (either order), its
// edges at x = 4 col + 0.5, all at disparity `d` (NaN: unknown).
Polyline across(const FieldGrid& g, int col, int row0, int row1, float d, int polarity = 1) {
  Polyline p;
  p.run = PolylineRun::kAcross;
  p.polarity = polarity;
  const int step = row1 >= row0 ? 1 : -1;
  for (int r = row0; r != row1 + step; r += step) {
    PolylineVertex v;
    v.field = g.index(r, col);
    v.x_px = float(g.spacing_x_px * col) + 0.5f;
    v.y_px = float(g.spacing_y_px * r);
    v.disparity_px = d;
    v.measured = std::isfinite(d);
    p.vertices.push_back(v);
  }
  return p;
}

// A polyline along the epipolar line in grid row `row`, columns col0 to col1, no disparity.
Polyline along(const FieldGrid& g, int row, int col0, int col1) {
  Polyline p;
  p.run = PolylineRun::kAlong;
  p.polarity = 1;
  for (int c = col0; c <= col1; ++c) {
    PolylineVertex v;
    v.field = g.index(row, c);
    v.x_px = float(g.spacing_x_px * c);
    v.y_px = float(g.spacing_y_px * row) + 0.5f;
    p.vertices.push_back(v);
  }
  return p;
}

// Left fields of `line` matched to the right fields `shift` columns to their left.
void match_columns(const Polyline& line, int shift, std::vector<int>& left_partner) {
  for (const auto& v : line.vertices) left_partner[std::size_t(v.field)] = v.field - shift;
}

std::vector<int> inverse(const std::vector<int>& partner) {
  std::vector<int> out(partner.size(), -1);
  for (std::size_t i = 0; i < partner.size(); ++i)
    if (partner[i] >= 0) out[std::size_t(partner[i])] = int(i);
  return out;
}

const float kNan = std::numeric_limits<float>::quiet_NaN();

TEST(PolylineSteps, TallyCountsEachPartnerMostFirst) {
  const FieldGrid g = test_grid();
  const std::vector<Polyline> left{across(g, 10, 0, 5, 8.0f)};
  const std::vector<Polyline> right{across(g, 5, 3, 4, kNan), across(g, 8, 0, 2, kNan)};
  std::vector<int> lp(std::size_t(g.size()), -1);
  for (int r = 0; r <= 2; ++r) lp[std::size_t(g.index(r, 10))] = g.index(r, 8);
  for (int r = 3; r <= 4; ++r) lp[std::size_t(g.index(r, 10))] = g.index(r, 5);  // row 5 unmatched
  const auto t = tally_correspondences(left, lp, polyline_of_field(right, g.size()));
  ASSERT_EQ(t.size(), 1u);
  ASSERT_EQ(t[0].size(), 2u);
  EXPECT_EQ(t[0][0].polyline, 1);
  EXPECT_EQ(t[0][0].vertices, 3);
  EXPECT_EQ(t[0][1].polyline, 0);
  EXPECT_EQ(t[0][1].vertices, 2);
}

TEST(PolylineSteps, JointNeedsEndsThatContinueEachOther) {
  const FieldGrid g = test_grid();
  const Polyline a = across(g, 5, 0, 4, 8.0f);
  // Rows 6 to 9 after a gap of one field: joins when one missing field may be bridged.
  EXPECT_TRUE(find_joint(a, across(g, 5, 6, 9, 8.0f), g, 1, 2.0).joins);
  EXPECT_FALSE(find_joint(a, across(g, 5, 6, 9, 8.0f), g, 0, 2.0).joins);
  EXPECT_TRUE(find_joint(a, across(g, 5, 5, 9, 8.0f), g, 0, 2.0).joins);
  EXPECT_FALSE(find_joint(a, across(g, 7, 5, 9, 8.0f), g, 1, 2.0).joins) << "two columns aside";
  EXPECT_FALSE(find_joint(a, across(g, 5, 5, 9, 8.0f, -1), g, 1, 2.0).joins) << "the other polarity";
  EXPECT_FALSE(find_joint(a, across(g, 5, 5, 9, 12.0f), g, 1, 2.0).joins) << "a disparity jump";
  EXPECT_TRUE(find_joint(a, across(g, 5, 5, 9, kNan), g, 1, 2.0).joins) << "an unknown disparity is acceptable";
  EXPECT_FALSE(find_joint(a, across(g, 5, 3, 8, 8.0f), g, 1, 2.0).joins) << "overlapping";
  // b given the other way round: its last vertex meets a's last.
  const Polyline b = across(g, 5, 9, 6, 8.0f);
  const PolylineJoint j = find_joint(a, b, g, 1, 2.0);
  ASSERT_TRUE(j.joins);
  EXPECT_TRUE(j.a_back);
  EXPECT_FALSE(j.b_front);
  const Polyline ab = join_polylines(a, b, j);
  ASSERT_EQ(ab.vertices.size(), 9u);
  for (std::size_t k = 1; k < ab.vertices.size(); ++k) EXPECT_GT(ab.vertices[k].y_px, ab.vertices[k - 1].y_px) << k;
}

TEST(PolylineSteps, MergeCombinesTheLinesOneLineMatches) {
  // Left line rows 0-9 at d = 8; on the right its edge broke at row 5 into two lines.
  const FieldGrid g = test_grid();
  const std::vector<Polyline> left{across(g, 10, 0, 9, 8.0f)};
  std::vector<int> lp(std::size_t(g.size()), -1);
  match_columns(left[0], 2, lp);
  lp[std::size_t(g.index(5, 10))] = -1;
  PolylineOptions o;
  std::vector<Polyline> right{across(g, 8, 0, 4, 8.0f), across(g, 8, 6, 9, 8.0f)};
  EXPECT_EQ(merge_matched_polylines(left, lp, right, g.size(), g, o), 1);
  ASSERT_EQ(right.size(), 1u);
  EXPECT_EQ(right[0].vertices.size(), 9u);
  // Not when the two right lines do not continue each other, nor when the step is off.
  std::vector<Polyline> apart{across(g, 8, 0, 4, 8.0f), across(g, 8, 7, 9, 8.0f)};
  EXPECT_EQ(merge_matched_polylines(left, lp, apart, g.size(), g, o), 0);
  EXPECT_EQ(apart.size(), 2u);
  o.merge_matched = false;
  std::vector<Polyline> off{across(g, 8, 0, 4, 8.0f), across(g, 8, 6, 9, 8.0f)};
  EXPECT_EQ(merge_matched_polylines(left, lp, off, g.size(), g, o), 0);
}

TEST(PolylineSteps, ReadjustMovesStrayMatchesOntoTheMainPartner) {
  // Left line rows 0-7 at d = 8 (x 40.5 -> 32.5); rows 3 and 4 were matched to a stray right
  // line at x = 20.5 (d = 20). The main partner has free fields on rows 3 and 4 at x = 32.5.
  const FieldGrid g = test_grid();
  Polyline line = across(g, 10, 0, 7, 8.0f);
  std::vector<Polyline> right{across(g, 8, 0, 7, 8.0f), across(g, 5, 3, 4, 20.0f)};
  std::vector<int> lp(std::size_t(g.size()), -1);
  match_columns(line, 2, lp);
  for (int r = 3; r <= 4; ++r) {
    lp[std::size_t(g.index(r, 10))] = g.index(r, 5);
    line.vertices[std::size_t(r)].disparity_px = 20.0f;
    right[0].vertices[std::size_t(r)].disparity_px = kNan;
  }
  std::vector<int> rp = inverse(lp);
  const auto right_of = polyline_of_field(right, g.size());
  EXPECT_EQ(readjust_matches(line, 0, right, lp, rp, right_of, g, -1, 1.0), 2);
  for (int r = 3; r <= 4; ++r) {
    EXPECT_FLOAT_EQ(line.vertices[std::size_t(r)].disparity_px, 8.0f) << r;
    EXPECT_EQ(lp[std::size_t(g.index(r, 10))], g.index(r, 8));
    EXPECT_EQ(rp[std::size_t(g.index(r, 8))], g.index(r, 10));
    EXPECT_EQ(rp[std::size_t(g.index(r, 5))], -1) << "the stray line loses its matches";
    EXPECT_FALSE(std::isfinite(right[1].vertices[std::size_t(r - 3)].disparity_px));
  }
  EXPECT_EQ(tally_correspondences({line}, lp, polyline_of_field(right, g.size()))[0].size(), 1u);
}

TEST(PolylineSteps, ReadjustNeedsAFreeFieldWithinTolerance) {
  const FieldGrid g = test_grid();
  const auto setup = [&](Polyline& line, std::vector<int>& lp, int shift) {
    line = across(g, 10, 0, 7, 8.0f);
    lp.assign(std::size_t(g.size()), -1);
    match_columns(line, shift, lp);
    for (int r = 3; r <= 4; ++r) {
      lp[std::size_t(g.index(r, 10))] = g.index(r, 5);
      line.vertices[std::size_t(r)].disparity_px = 20.0f;
    }
  };
  Polyline line;
  std::vector<Polyline> right;
  std::vector<int> lp;
  // The main partner has no field on rows 3 and 4 (its edge is broken there).
  setup(line, lp, 2);
  right = {across(g, 8, 0, 2, 8.0f), across(g, 5, 3, 4, 20.0f), across(g, 8, 5, 7, 8.0f)};
  auto rp = inverse(lp);
  EXPECT_EQ(readjust_matches(line, 0, right, lp, rp, polyline_of_field(right, g.size()), g, -1, 1.0), 0);
  // Off, and a tolerance the 4 px column step does not meet.
  setup(line, lp, 1);
  right = {across(g, 9, 0, 7, 8.0f), across(g, 5, 3, 4, 20.0f)};
  for (int r = 3; r <= 4; ++r) lp[std::size_t(g.index(r, 10))] = g.index(r, 5);
  rp = inverse(lp);
  EXPECT_EQ(readjust_matches(line, 0, right, lp, rp, polyline_of_field(right, g.size()), g, -1, 0.0), 0);
  EXPECT_EQ(readjust_matches(line, 0, right, lp, rp, polyline_of_field(right, g.size()), g, -1, 3.9), 0)
      << "rows 0-2 say d = 8 but the main partner's edge lies 4 px away";
}

TEST(PolylineSteps, SplitGivesOnePartnerPerPieceAndDropsALoneStray) {
  const FieldGrid g = test_grid();
  std::vector<Polyline> right{across(g, 8, 0, 3, 8.0f), across(g, 4, 4, 7, 24.0f)};
  const auto right_of = polyline_of_field(right, g.size());
  std::vector<Polyline> left{across(g, 10, 0, 7, 8.0f)};
  std::vector<int> lp(std::size_t(g.size()), -1);
  for (int r = 0; r <= 3; ++r) lp[std::size_t(g.index(r, 10))] = g.index(r, 8);
  for (int r = 4; r <= 7; ++r) lp[std::size_t(g.index(r, 10))] = g.index(r, 4);
  auto rp = inverse(lp);
  split_polylines(left, lp, rp, right_of, 2);
  ASSERT_EQ(left.size(), 2u);
  EXPECT_EQ(left[0].vertices.size(), 4u);
  EXPECT_EQ(left[0].partner, 0);
  EXPECT_EQ(left[1].vertices.size(), 4u);
  EXPECT_EQ(left[1].partner, 1);
  // One stray match in the middle of a line is dropped, not split on.
  std::vector<Polyline> right2{across(g, 8, 0, 7, 8.0f), across(g, 4, 3, 3, 24.0f)};
  std::vector<Polyline> left2{across(g, 10, 0, 7, 8.0f)};
  lp.assign(std::size_t(g.size()), -1);
  match_columns(left2[0], 2, lp);
  lp[std::size_t(g.index(3, 10))] = g.index(3, 4);
  rp = inverse(lp);
  split_polylines(left2, lp, rp, polyline_of_field(right2, g.size()), 2);
  ASSERT_EQ(left2.size(), 1u);
  EXPECT_EQ(lp[std::size_t(g.index(3, 10))], -1);
  EXPECT_EQ(rp[std::size_t(g.index(3, 4))], -1);
  EXPECT_FALSE(std::isfinite(left2[0].vertices[3].disparity_px));
}

TEST(PolylineSteps, MatchingMergesBeforeItSplits) {
  // II.D's order: the right view's two pieces of one edge are combined, so the left line stays whole.
  const FieldGrid g = test_grid();
  const auto run = [&](bool merge, std::vector<Polyline>& left, std::vector<Polyline>& right) {
    left = {across(g, 10, 0, 9, 8.0f)};
    right = {across(g, 8, 0, 4, 8.0f), across(g, 8, 6, 9, 8.0f)};
    std::vector<int> lp(std::size_t(g.size()), -1);
    match_columns(left[0], 2, lp);
    lp[std::size_t(g.index(5, 10))] = -1;
    PolylineOptions o;
    o.merge_matched = merge;
    match_polylines(left, right, lp, g, o);
  };
  std::vector<Polyline> left, right;
  run(true, left, right);
  ASSERT_EQ(left.size(), 1u);
  ASSERT_EQ(right.size(), 1u);
  EXPECT_EQ(left[0].partner, 0);
  EXPECT_EQ(right[0].partner, 0);
  run(false, left, right);
  EXPECT_EQ(left.size(), 2u) << "without the merge the left line is split in two";
}

TEST(PolylineSteps, ReassemblyRejoinsPiecesWhosePartnersAgree) {
  const FieldGrid g = test_grid();
  PolylineOptions o;
  o.reassemble = true;  // off by default
  // Two pieces of one left edge (row 4 lost) matched to two pieces of one right edge.
  std::vector<Polyline> left{across(g, 10, 0, 3, 8.0f), across(g, 10, 5, 8, 8.0f)};
  std::vector<Polyline> right{across(g, 8, 5, 8, 8.0f), across(g, 8, 0, 3, 8.0f)};
  left[0].partner = 1, right[1].partner = 0, left[1].partner = 0, right[0].partner = 1;
  EXPECT_EQ(reassemble_fragments(left, right, g, o), 1);
  ASSERT_EQ(left.size(), 1u);
  ASSERT_EQ(right.size(), 1u);
  EXPECT_EQ(left[0].vertices.size(), 8u);
  EXPECT_EQ(right[0].vertices.size(), 8u);
  EXPECT_EQ(left[0].partner, 0);
  EXPECT_EQ(right[0].partner, 0);
  // A piece with no partner joins one that has.
  left = {across(g, 10, 0, 3, 8.0f), across(g, 10, 4, 8, kNan)};
  right = {across(g, 8, 0, 3, 8.0f)};
  left[0].partner = 0, right[0].partner = 0;
  EXPECT_EQ(reassemble_fragments(left, right, g, o), 1);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].partner, 0);
  // Partners that do not continue each other keep the pieces apart (one-to-one holds).
  left = {across(g, 10, 0, 3, 8.0f), across(g, 10, 5, 8, 8.0f)};
  right = {across(g, 8, 0, 3, 8.0f), across(g, 2, 5, 8, 8.0f)};
  left[0].partner = 0, right[0].partner = 0, left[1].partner = 1, right[1].partner = 1;
  EXPECT_EQ(reassemble_fragments(left, right, g, o), 0);
  EXPECT_EQ(left.size(), 2u);
  o.reassemble = false;
  left = {across(g, 10, 0, 3, 8.0f), across(g, 10, 4, 8, kNan)};
  EXPECT_EQ(reassemble_fragments(left, right, g, o), 0);
}

TEST(PolylineSteps, UnmatchedLineTakesTheDisparityOfTheLinesAtItsEnds) {
  // The top of a box runs along the epipolar line (no stereo of its own) from the left side
  // (d = 8) to the right side (d = 6); once joined and filled it slopes from 8 to 6.
  const FieldGrid g = test_grid();
  std::vector<Polyline> lines{across(g, 10, 0, 5, 8.0f), across(g, 20, 0, 5, 6.0f), along(g, 0, 11, 19),
                              along(g, 20, 11, 19)};
  EXPECT_EQ(join_unmatched_polylines(lines, g, 1.5), 1);
  fill_disparities(lines[2]);
  const auto& top = lines[2].vertices;
  for (std::size_t k = 0; k < top.size(); ++k) {
    EXPECT_FLOAT_EQ(top[k].disparity_px, 8.0f - 2.0f * float(k) / 8.0f) << k;
    EXPECT_FALSE(top[k].measured);
  }
  EXPECT_FALSE(lines[3].has_disparity()) << "a line far from any other stays unknown";
  std::vector<Polyline> off{across(g, 10, 0, 5, 8.0f), along(g, 0, 11, 19)};
  EXPECT_EQ(join_unmatched_polylines(off, g, 0.0), 0);
  EXPECT_FALSE(off[1].has_disparity());
}

TEST(PolylineSteps, SmoothingKeepsRampsAndStepsAndDropsALoneOutlier) {
  Polyline p;
  const auto set = [&](std::vector<float> d) {
    p.vertices.assign(d.size(), PolylineVertex{});
    for (std::size_t k = 0; k < d.size(); ++k) p.vertices[k].disparity_px = d[k];
  };
  const auto get = [&] {
    std::vector<float> d;
    for (const auto& v : p.vertices) d.push_back(v.disparity_px);
    return d;
  };
  set({6, 6, 6, 11, 6, 6});  // a level line with one outlier
  smooth_disparities(p, 1);
  EXPECT_EQ(get(), (std::vector<float>{6, 6, 6, 6, 6, 6}));
  set({4, 5, 6, 7, 8, 9, 10});
  smooth_disparities(p, 2);
  EXPECT_EQ(get(), (std::vector<float>{4, 5, 6, 7, 8, 9, 10})) << "a straight ramp stays";
  set({4, 4, 4, 6, 6, 6});
  smooth_disparities(p, 1);
  EXPECT_EQ(get(), (std::vector<float>{4, 4, 4, 6, 6, 6})) << "a step stays";
  set({4, 12, 4});
  smooth_disparities(p, 0);
  EXPECT_EQ(get(), (std::vector<float>{4, 12, 4})) << "radius 0: unchanged";
  smooth_disparities(p, 1);
  EXPECT_EQ(get(), (std::vector<float>{4, 4, 4}));
}

}  // namespace
}  // namespace sleipnir::perception
