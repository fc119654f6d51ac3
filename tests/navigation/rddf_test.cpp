#include "sleipnir/navigation/rddf.hpp"

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/units.hpp"
#include "test_data.hpp"

namespace sleipnir::navigation {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_rddf(text, "t.rddf");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Rddf, Parses2005Layout) {
  const auto r = parse_rddf("1,37.0,-122.0,10,5\n2,37.001,-122.0,20,10\n", "t.rddf");
  ASSERT_EQ(r.waypoints.size(), 2u);
  EXPECT_EQ(r.waypoints[1].number, 2);
  EXPECT_DOUBLE_EQ(r.waypoints[0].lateral_boundary_offset_m, 3.048);
  EXPECT_DOUBLE_EQ(r.waypoints[1].speed_limit_mps, core::mph_to_mps(10));
  EXPECT_FALSE(r.waypoints[0].phase_line);
}

TEST(Rddf, Parses2004LayoutWithPhaseLines) {
  const auto r = parse_rddf("1,34.7607233,-117.0107599,90,10,####,####,####\n2,34.761,-117.01,12,15,13,30,00\n", "t.rddf");
  ASSERT_EQ(r.waypoints.size(), 2u);
  EXPECT_FALSE(r.waypoints[0].phase_line);
  ASSERT_TRUE(r.waypoints[1].phase_line);
  EXPECT_EQ(r.waypoints[1].phase_line->hour, 13);
  EXPECT_EQ(r.waypoints[1].phase_line->minute, 30);
}

TEST(Rddf, AcceptsCrlfNoFinalNewlineAndTrailingBlankLines) {
  EXPECT_EQ(parse_rddf("1,37,-122,10,5\r\n2,37.001,-122,10,5", "t").waypoints.size(), 2u);
  EXPECT_EQ(parse_rddf("1,37,-122,10,5\n2,37.001,-122,10,5\n\n\r\n  \n", "t").waypoints.size(), 2u);
}

// Every refusal names the file and the line.
struct Refusal {
  const char* name;
  const char* text;
  const char* message;
};

class RddfRefusal : public ::testing::TestWithParam<Refusal> {};

TEST_P(RddfRefusal, NamesLineAndReason) { EXPECT_EQ(error_of(GetParam().text), GetParam().message); }

INSTANTIATE_TEST_SUITE_P(
    Cases, RddfRefusal,
    ::testing::Values(
        Refusal{"FieldCount", "1,37,-122,10,5\n2,37.001,-122,10\n",
                "t.rddf:2: expected 5 fields (2005 layout) or 8 fields (2004 layout), found 4"},
        Refusal{"NotANumber", "1,37,-122,10,5\n2,37.0x1,-122,10,5\n", "t.rddf:2: latitude '37.0x1' is not a number"},
        Refusal{"EmptyField", "1,37,-122,,5\n2,37.001,-122,10,5\n", "t.rddf:1: lateral boundary offset '' is not a number"},
        Refusal{"LatitudeRange", "1,37,-122,10,5\n\n2,91.5,-122,10,5\n", "t.rddf:3: latitude 91.5 out of range [-90, 90]"},
        Refusal{"LongitudeRange", "1,37,-190.25,10,5\n2,37.001,-122,10,5\n",
                "t.rddf:1: longitude -190.25 out of range [-180, 180]"},
        Refusal{"Numbering", "1,37,-122,10,5\n3,37.001,-122,10,5\n",
                "t.rddf:2: waypoint number 3 where 2 was expected (numbers run consecutively from 1)"},
        Refusal{"NumberingStartsAtOne", "0,37,-122,10,5\n1,37.001,-122,10,5\n",
                "t.rddf:1: waypoint number 0 where 1 was expected (numbers run consecutively from 1)"},
        Refusal{"NegativeOffset", "1,37,-122,10,5\n2,37.001,-122,-4,5\n", "t.rddf:2: lateral boundary offset -4 ft is negative"},
        Refusal{"NegativeSpeed", "1,37,-122,10,-5\n2,37.001,-122,10,5\n", "t.rddf:1: speed limit -5 mph is negative"},
        Refusal{"OneWaypoint", "\n1,37,-122,10,5\n", "t.rddf:2: a route needs at least two waypoints, found 1"},
        Refusal{"Empty", "", "t.rddf:1: a route needs at least two waypoints, found 0"},
        Refusal{"HalfPhaseLine", "1,37,-122,10,5,13,####,####\n2,37.001,-122,10,5\n",
                "t.rddf:1: phase line must be three numbers or three '####' placeholders"}),
    [](const auto& tc) { return std::string(tc.param.name); });

TEST(Rddf, RoundTripsThroughFormat) {
  const auto r = parse_rddf("1,37.1234567,-122.7654321,10,5\n2,37.001,-122,12.5,7.5\n", "t");
  const auto back = parse_rddf(format_rddf(r), "u");
  ASSERT_EQ(back.waypoints.size(), 2u);
  EXPECT_NEAR(back.waypoints[0].latitude_deg, 37.1234567, 1e-9);
  EXPECT_NEAR(back.waypoints[1].lateral_boundary_offset_m, r.waypoints[1].lateral_boundary_offset_m, 1e-3);
  EXPECT_NEAR(back.waypoints[1].speed_limit_mps, r.waypoints[1].speed_limit_mps, 1e-3);
}

TEST(Rddf, Race2004FileParses) {
  SLEIPNIR_REQUIRE_SHARED_DATA(path, "routes/dgc2004/RDDF.txt");
  const auto r = load_rddf(path.string());
  ASSERT_EQ(r.waypoints.size(), 2586u);
  double lat_min = 90, lat_max = -90, lon_min = 180, lon_max = -180;
  int phase_lines = 0;
  for (const auto& w : r.waypoints) {
    lat_min = std::min(lat_min, w.latitude_deg);
    lat_max = std::max(lat_max, w.latitude_deg);
    lon_min = std::min(lon_min, w.longitude_deg);
    lon_max = std::max(lon_max, w.longitude_deg);
    phase_lines += w.phase_line.has_value();
  }
  // The folder's README: bounding box and the four phase lines.
  EXPECT_DOUBLE_EQ(lat_min, 34.7470083);
  EXPECT_DOUBLE_EQ(lat_max, 35.7141454);
  EXPECT_DOUBLE_EQ(lon_min, -117.0219988);
  EXPECT_DOUBLE_EQ(lon_max, -115.3645230);
  EXPECT_EQ(phase_lines, 4);
  EXPECT_EQ(r.waypoints[731].phase_line->hour, 13);
  EXPECT_DOUBLE_EQ(r.waypoints.back().speed_limit_mps, 0.0);
}

}  // namespace
}  // namespace sleipnir::navigation
