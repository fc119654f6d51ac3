#include "sleipnir/perception/sparse_match.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace sleipnir::perception {
namespace {

using T = FeatureType;

// Table 1 of the paper, transcribed row by row (none, +L, -L, +P, -P, +C, -C).
TEST(TypeMatchScore, IsTableOneCaseByCase) {
  const T types[7] = {T::kNone, T::kPlusL, T::kMinusL, T::kPlusP, T::kMinusP, T::kPlusC, T::kMinusC};
  const int expected[7][7] = {{2, 1, 1, 1, 1, 1, 1}, {1, 5, 0, 0, 0, 0, 0}, {1, 0, 5, 0, 0, 0, 0}, {1, 0, 0, 3, 0, 1, 1},
                              {1, 0, 0, 0, 3, 1, 1}, {1, 0, 0, 1, 1, 5, 0}, {1, 0, 0, 1, 1, 0, 5}};
  for (int a = 0; a < 7; ++a) {
    for (int b = 0; b < 7; ++b) {
      EXPECT_EQ(type_match_score(types[a], types[b]), expected[a][b]) << to_string(types[a]) << " vs " << to_string(types[b]);
      EXPECT_EQ(type_match_score(types[a], types[b]), type_match_score(types[b], types[a])) << "Table 1 is symmetric";
    }
  }
}

struct ScoreCase {
  const char* name;
  T a;
  float sa;
  T b;
  float sb;
  double expected;
};

// Equation (1): Type_match - W |S_u - S_l| / 255 with W = 3.
TEST(PointMatchScore, IsEquationOneCaseByCase) {
  const ScoreCase cases[] = {
      {"same line, same contrast", T::kPlusL, 120, T::kPlusL, 120, 5.0},
      {"same line, contrast differs by 100", T::kPlusL, 200, T::kPlusL, 100, 5.0 - 3.0 * 100 / 255},
      {"opposite polarity lines", T::kPlusL, 200, T::kMinusL, -200, 0.0 - 3.0 * 400 / 255},
      {"no feature in either", T::kNone, 0, T::kNone, 0, 2.0},
      {"no feature against a line", T::kNone, 0, T::kMinusL, -255, 1.0 - 3.0},
      {"parallel lines", T::kPlusP, 50, T::kPlusP, 80, 3.0 - 3.0 * 30 / 255},
      {"corner against parallel", T::kPlusC, 90, T::kMinusP, -90, 1.0 - 3.0 * 180 / 255},
      {"line against corner", T::kPlusL, 90, T::kPlusC, 90, 0.0},
  };
  for (const auto& c : cases) EXPECT_NEAR(point_match_score(c.a, c.sa, c.b, c.sb, 3.0), c.expected, 1e-9) << c.name;
}

// A feature map of `rows` x `cols` fields (rectangular grid, spacing 10) with vertical lines
// (+L fields) at the given columns and contrasts.
FeatureMap lines(int rows, int cols, std::initializer_list<std::tuple<int, float, float>> columns) {
  FeatureMap fm;
  fm.grid.rows = rows;
  fm.grid.cols = cols;
  fm.grid.spacing_x_px = fm.grid.spacing_y_px = 10;
  fm.grid.origin_x_px = fm.grid.origin_y_px = 10;
  fm.grid.hexagonal = false;
  fm.fields.assign(std::size_t(rows * cols), FieldFeature{});
  for (const auto& [col, contrast, offset] : columns) {
    for (int r = 0; r < rows; ++r) {
      FieldFeature& f = fm.fields[std::size_t(fm.grid.index(r, col))];
      f.type = contrast > 0 ? T::kPlusL : T::kMinusL;
      f.contrast_l = contrast;
      f.offset_x_px = offset;
    }
  }
  return fm;
}

IsolatedStereoOptions opts(double max_d = 105) {
  IsolatedStereoOptions o;
  o.max_disparity_px = max_d;
  return o;
}

TEST(IsolatedStereo, OneLineEachMatchesMutuallyWithEdgeDisparity) {
  const FeatureMap left = lines(5, 20, {{12, 100.f, 0.3f}});
  const FeatureMap right = lines(5, 20, {{9, 100.f, -0.2f}});
  const auto m = isolated_stereo(left, right, opts());
  for (int r = 0; r < 5; ++r) {
    const FieldMatch& a = m.left[std::size_t(left.grid.index(r, 12))];
    ASSERT_TRUE(a.matched);
    EXPECT_TRUE(a.mutual);
    EXPECT_EQ(a.partner, right.grid.index(r, 9));
    EXPECT_EQ(a.shift, 3);
    EXPECT_NEAR(a.disparity_px, 30.0 + 0.3 + 0.2, 1e-5) << "from the two edges' subpixel positions";
  }
}

// II.B: one line in the upper image, two in the lower; the stronger match is kept, the other discarded.
TEST(IsolatedStereo, OneLineAgainstTwoKeepsTheStrongerMatch) {
  const FeatureMap left = lines(5, 20, {{12, 100.f, 0.0f}});
  const FeatureMap right = lines(5, 20, {{9, 100.f, 0.0f}, {6, 40.f, 0.0f}});
  const auto m = isolated_stereo(left, right, opts());
  for (int r = 0; r < 5; ++r) {
    EXPECT_EQ(m.left[std::size_t(left.grid.index(r, 12))].partner, right.grid.index(r, 9));
    const FieldMatch& weak = m.right[std::size_t(right.grid.index(r, 6))];
    EXPECT_NE(weak.partner, left.grid.index(r, 12)) << "the weaker line must not keep the left line";
  }
  // Uniqueness: no right field is claimed by two left fields.
  std::vector<int> claims(right.fields.size(), 0);
  for (const auto& a : m.left)
    if (a.partner >= 0) ++claims[std::size_t(a.partner)];
  for (int c : claims) EXPECT_LE(c, 1);
}

TEST(IsolatedStereo, ChosenShiftMaximisesTheWindowScore) {
  // Three lines of different contrasts: each left field's chosen shift is the argmax of eq. (1)
  // summed over its 5 x 3 window (window_score is the plain statement of the law).
  const FeatureMap left = lines(6, 24, {{14, 100.f, 0.0f}, {17, -60.f, 0.0f}, {20, 150.f, 0.0f}});
  const FeatureMap right = lines(6, 24, {{10, 90.f, 0.0f}, {13, -60.f, 0.0f}, {16, 150.f, 0.0f}, {3, 100.f, 0.0f}});
  std::vector<FieldMatch> m;
  const auto o = opts();
  search_one_way(left, right, -1, o, m);
  for (int r = 0; r < 6; ++r) {
    for (int c : {14, 17, 20}) {
      const FieldMatch& a = m[std::size_t(left.grid.index(r, c))];
      ASSERT_TRUE(a.matched);
      double best = -1e9;
      int arg = -1;
      for (int k = 0; k <= int(std::ceil(o.max_disparity_px / 10.0)) && c - k >= 0; ++k) {
        const double s = window_score(left, right, r, c, k, -1, o);
        if (s > best + 1e-4) {
          best = s;
          arg = k;
        }
      }
      EXPECT_EQ(a.shift, arg) << "row " << r << " col " << c;
      EXPECT_NEAR(a.score, best, 1e-3);
    }
  }
}

TEST(IsolatedStereo, NoNegativeDisparities) {
  const FeatureMap left = lines(5, 20, {{6, 100.f, 0.0f}});
  const FeatureMap right = lines(5, 20, {{9, 100.f, 0.0f}});
  const auto m = isolated_stereo(left, right, opts());
  for (const auto& a : m.left) EXPECT_FALSE(a.matched && a.partner >= 0) << "a right line to the right of the left one is no match";
}

TEST(IsolatedStereo, OppositePolarityDoesNotMatch) {
  const FeatureMap left = lines(5, 20, {{12, 100.f, 0.0f}});
  const FeatureMap right = lines(5, 20, {{9, -100.f, 0.0f}});
  const auto m = isolated_stereo(left, right, opts());
  for (const auto& a : m.left) EXPECT_LT(a.partner, 0);
}

TEST(IsolatedStereo, WithoutACentreFeatureTheWindowGivesARoughDisparity) {
  // The left line's neighbours in the window carry the match; the right field at the centre is
  // missing (occluded), so the disparity is the window's shift and there is no partner.
  FeatureMap left = lines(5, 20, {{12, 100.f, 0.0f}, {13, -80.f, 0.0f}});
  FeatureMap right = lines(5, 20, {{10, -80.f, 0.0f}});
  const auto m = isolated_stereo(left, right, opts());
  const FieldMatch& a = m.left[std::size_t(left.grid.index(2, 12))];
  ASSERT_TRUE(a.matched);
  EXPECT_EQ(a.partner, -1);
  EXPECT_EQ(a.shift, 3);
  EXPECT_FLOAT_EQ(a.disparity_px, 30.0f);
}

TEST(IsolatedStereo, MaxDisparityLimitsTheSlide) {
  const FeatureMap left = lines(5, 20, {{15, 100.f, 0.0f}});
  const FeatureMap right = lines(5, 20, {{5, 100.f, 0.0f}});  // 100 px away
  EXPECT_GE(isolated_stereo(left, right, opts(105)).left[std::size_t(left.grid.index(2, 15))].partner, 0);
  EXPECT_LT(isolated_stereo(left, right, opts(50)).left[std::size_t(left.grid.index(2, 15))].partner, 0);
}

}  // namespace
}  // namespace sleipnir::perception
