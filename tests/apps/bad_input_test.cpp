// Issue 20's findings, through the program as a careless user meets them: every bad input is
// refused by name with exit status 2 (`source:position: reason`), a write that fails is exit
// status 1 with the path, an input beyond a limit is refused before the work with the limit named,
// and a stream with a lie in it loses only the lie.

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "run_command.hpp"
#include "test_data.hpp"

namespace {

using sleipnir::testing::run_command;
namespace fs = std::filesystem;

const std::string kBin = SLEIPNIR_BINARY;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sleipnir-bad-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string site_visit() { return (sleipnir::testing::project_root() / "routes/site_visit.rddf").string(); }

// A PNG header (signature and IHDR) claiming a size; nothing to decode behind it.
void write_png_header(const fs::path& p, std::uint32_t w, std::uint32_t h) {
  std::string b = "\x89PNG\r\n\x1a\n";
  b += std::string("\0\0\0\x0dIHDR", 8);
  for (std::uint32_t v : {w, h}) {
    for (int k = 3; k >= 0; --k) b += char((v >> (8 * k)) & 0xFF);
  }
  b += std::string("\x08\x00\x00\x00\x00", 5);
  b += std::string("\0\0\0\0", 4);
  write(p, b);
}

// --- the exit-status rule -----------------------------------------------------------------------

TEST(BadInput, AFailedWriteIsExitStatus1WithThePath) {
  for (const std::string format : {"--kml", "--geojson", "--gpx", "--qgc"}) {  // streamed or whole, the same
    const auto r = run_command(kBin + " route export " + site_visit() + " " + format + " /dev/full");
    EXPECT_EQ(r.exit_code, 1) << format << ": " << r.output;
    EXPECT_NE(r.output.find("sleipnir: /dev/full: cannot write: No space left on device"), std::string::npos)
        << format << ": " << r.output;
  }
  const auto png = run_command(kBin + " vfh --synthetic can --viz /dev/full");
  EXPECT_EQ(png.exit_code, 1) << png.output;
  EXPECT_NE(png.output.find("/dev/full: cannot write"), std::string::npos) << png.output;
  // What a command prints must reach its reader too.
  const auto out = run_command("{ " + kBin + " route info " + site_visit() + " > /dev/full; }");
  EXPECT_EQ(out.exit_code, 1) << out.output;
  EXPECT_NE(out.output.find("stdout: cannot write"), std::string::npos) << out.output;
}

TEST(BadInput, CommandLineErrorsAreExitStatus2NamingTheSource) {
  const auto dir = temp_dir("cli");
  struct Case {
    std::string args, says;
  } cases[] = {
      {"stereo --left /nonexistent.png --right /nonexistent.png", "/nonexistent.png: no such file"},
      {"stereo --left x.png --right x.png --max-disparity 0", "--max-disparity: Value 0 not in range 1 to 1024"},
      {"replay /nonexistent-log", "/nonexistent-log: is not a log directory"},
      {"replay " + dir.string(), "manifest.json: missing: not a log directory"},
      {"route info /nonexistent.rddf", "/nonexistent.rddf: no such file"},
      {"route info " + dir.string(), dir.string() + ": is a directory, not a file"},
      {"gps decode " + dir.string(), dir.string() + ": is a directory, not a file"},
      {"can decode " + dir.string(), dir.string() + ": is a directory, not a file"},
      {"sim --distance nan", "--distance: 'nan' is not a finite number"},
      {"can decode", "command line: file is required"},
  };
  for (const auto& c : cases) {
    const auto r = run_command(kBin + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
  }
  fs::remove_all(dir);
}

// --- refuse what is wrong, by name ---------------------------------------------------------------

TEST(BadInput, ConfigurationMistakesAreRefusedWithFileAndLineOnEveryCommand) {
  const auto dir = temp_dir("config");
  write(dir / "misspelled.yaml", "contrl:\n  autopilot:\n    perception: none\n");
  write(dir / "scalar.yaml", "control: 5\n");
  write(dir / "twice.yaml", "control:\n  autopilot:\n    perception: none\n    perception: dense\n");
  write(dir / "twice_top.yaml", "gps:\n  decoder:\n    protocol: nmea\ngps:\n  serial:\n    baud: 9600\n");
  write(dir / "nan.yaml", "control:\n  route_follower:\n    pursuit:\n      lookahead_min_m: .nan\n");
  const std::string route = site_visit();
  const std::string commands[] = {"sim --cans 0 --perception none --distance 1 --quiet --out " + (dir / "o").string() + " --config",
                                  "route info " + route + " --config", "route export " + route + " --gpx " +
                                      (dir / "r.gpx").string() + " --config",
                                  "vfh --synthetic open --config", "stereo --left x.png --right x.png --config",
                                  "gps decode x.log --config"};
  struct Case {
    std::string file, says;
  } cases[] = {{"misspelled.yaml", "misspelled.yaml:1: unknown parameter 'contrl'"},
               {"scalar.yaml", "scalar.yaml:1: 'control' must be a map of parameters"},
               {"twice.yaml", "twice.yaml:4: duplicate key 'perception' (first given on line 3)"},
               {"twice_top.yaml", "twice_top.yaml:4: duplicate key 'gps' (first given on line 1)"},
               {"nan.yaml", "nan.yaml:4: 'control.route_follower.pursuit.lookahead_min_m' = .nan m is out of range"}};
  for (const auto& cmd : commands) {
    for (const auto& c : cases) {
      const auto r = run_command(kBin + " " + cmd + " " + (dir / c.file).string());
      EXPECT_EQ(r.exit_code, 2) << cmd << " " << c.file << "\n" << r.output;
      EXPECT_NE(r.output.find(c.says), std::string::npos) << cmd << " " << c.file << "\n" << r.output;
    }
  }
  // A rig file's sections too.
  std::string rig = sleipnir::testing::project_root().string() + "/config/vfh_rig.yaml";
  std::ifstream in(rig);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  write(dir / "rig.yaml", text + "rgi:\n  stereo: {}\n");
  const auto r = run_command(kBin + " vfh --synthetic open --rig " + (dir / "rig.yaml").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown section 'rgi'"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(BadInput, VfhRefusesADisparityImageOfTheWrongDepthOrChannels) {
  const auto dir = temp_dir("depth");
  cv::Mat rgb16(32, 32, CV_16UC3, cv::Scalar(256, 512, 768)), rgba(32, 32, CV_8UC4, cv::Scalar(1, 2, 3, 255)),
      bits(32, 32, CV_8UC1, cv::Scalar(0));
  bits(cv::Rect(0, 0, 16, 32)) = 255;
  ASSERT_TRUE(cv::imwrite((dir / "rgb16.png").string(), rgb16));
  ASSERT_TRUE(cv::imwrite((dir / "rgba.png").string(), rgba));
  ASSERT_TRUE(cv::imwrite((dir / "bits.png").string(), bits, {cv::IMWRITE_PNG_BILEVEL, 1}));
  for (const auto& [file, says] : {std::pair{"rgb16.png", "3 channel(s) of 16 bit(s)"}, std::pair{"rgba.png", "4 channel(s) of 8 bit(s)"},
                                   std::pair{"bits.png", "1 channel(s) of 1 bit(s)"}}) {
    const auto r = run_command(kBin + " vfh --disparity " + (dir / file).string());
    EXPECT_EQ(r.exit_code, 2) << file << "\n" << r.output;
    EXPECT_NE(r.output.find(std::string(file) + ": a disparity image has one channel of 8 or 16 bits"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << r.output;
  }
  fs::remove_all(dir);
}

TEST(BadInput, NanAndNonPositiveScalesAndSpeedsAreRefused) {
  for (const std::string& args : std::vector<std::string>{"--disparity-scale 0", "--disparity-scale nan", "--disparity-scale -2", "--speed nan",
                                 "--speed -1", "--speed-limit inf", "--target-deg nan"}) {
    const auto r = run_command(kBin + " vfh --synthetic open " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(args.substr(0, args.find(' ')) + ":"), std::string::npos) << r.output;
  }
}

TEST(BadInput, RouteOffsetsAndSpeedsBeyondAnyCourseAreRefusedWithTheLine) {
  const auto dir = temp_dir("rddf");
  write(dir / "wide.rddf", "1,35.0,-117.0,1e308,10\n2,35.001,-117.0,10,0\n");
  write(dir / "fast.rddf", "1,35.0,-117.0,10,10\n2,35.001,-117.0,10,5000\n");
  for (const auto& [file, says] : {std::pair{"wide.rddf", "wide.rddf:1: lateral boundary offset 1e308 ft is more than 10000 ft"},
                                   std::pair{"fast.rddf", "fast.rddf:2: speed limit 5000 mph is more than 300 mph"}}) {
    for (const std::string& cmd : std::vector<std::string>{"route info", "route export --gpx " + (dir / "x.gpx").string()}) {
      const auto r = run_command(kBin + " " + cmd + " " + (dir / file).string());
      EXPECT_EQ(r.exit_code, 2) << cmd << " " << file << "\n" << r.output;
      EXPECT_NE(r.output.find(says), std::string::npos) << r.output;
    }
  }
  // A byte-order mark is not a character of the first waypoint's number.
  std::ifstream in(site_visit());
  write(dir / "bom.rddf", "\xEF\xBB\xBF" + std::string((std::istreambuf_iterator<char>(in)), {}));
  const auto bom = run_command(kBin + " route info --json " + (dir / "bom.rddf").string());
  ASSERT_EQ(bom.exit_code, 0) << bom.output;
  EXPECT_EQ(nlohmann::json::parse(bom.output)["waypoints"], 8);
  fs::remove_all(dir);
}

TEST(BadInput, CanDecodeCallsRemoteFramesRemote) {
  const auto dir = temp_dir("remote");
  write(dir / "r.log", "(1.000000) can0 100#R\n(1.100000) can0 18FF0A50#R2\n(1.200000) can0 7FF#R\n");
  const auto r = run_command(kBin + " can decode " + (dir / "r.log").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(R"("id":"0x100","remote":true,"dlc":0,"message":"SteeringCommand")"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(R"("remote":true,"dlc":2,"message":"EstopStatus")"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("unknown"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("3 remote requests"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(BadInput, NmeaNegativeSpeedAndCourseOutOfRangeAreDroppedAndListed) {
  const auto dir = temp_dir("nmea");
  auto sentence = [](const std::string& body) {
    unsigned char x = 0;
    for (char c : body) x ^= static_cast<unsigned char>(c);
    char tail[8];
    std::snprintf(tail, sizeof tail, "*%02X\r\n", x);
    return "$" + body + tail;
  };
  write(dir / "rmc.nmea", sentence("GPRMC,120000.00,A,3500.0000,N,11700.0000,W,-5.0,-400.0,150107,,,A") +
                              sentence("GPRMC,120001.00,A,3500.0001,N,11700.0000,W,3.0,360.0,150107,,,A"));
  const auto r = run_command(kBin + " gps decode --problems " + (dir / "rmc.nmea").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"epochs\":2"), std::string::npos) << r.output;  // both epochs kept
  EXPECT_EQ(r.output.find("\"speed\":-"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("\"track\":-400"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("\"track\":360"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GPRMC speed -5.0 kn is negative: the speed is dropped"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GPRMC course -400.0 deg is outside [0, 360)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GPRMC course 360.0 deg is outside [0, 360)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"speed\":1.54"), std::string::npos) << r.output;  // 3 kn kept
  fs::remove_all(dir);
}

TEST(BadInput, ProblemsSaysHowManyItDidNotList) {
  const auto dir = temp_dir("problems");
  std::string text;
  for (int k = 0; k < 100; ++k) text += "$GPGGA,120000.00,3500.0000,N,11700.0000,W,1,08,1.0,100.0,M,0.0,M,,*00\r\n";
  write(dir / "bad.nmea", text);
  const auto r = run_command(kBin + " gps decode --problems " + (dir / "bad.nmea").string());
  EXPECT_NE(r.output.find("bad.nmea: 36 more problems not listed (the first 64 are)"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// --- stereo at the command boundary: OpenCV's matchers and their assertions ------------------------

TEST(BadInput, StereoRefusesPairsOpenCvsMatchersCannotTakeInsteadOfAborting) {
  SLEIPNIR_REQUIRE_SHARED_DATA(tsukuba, "stereo/tsukuba");
  const auto dir = temp_dir("stereo");
  for (int s : {1, 2}) {
    cv::Mat m(s, s, CV_8UC1, cv::Scalar(100));
    ASSERT_TRUE(cv::imwrite((dir / ("i" + std::to_string(s) + ".png")).string(), m));
  }
  const std::string l = (tsukuba / "left.png").string(), rr = (tsukuba / "right.png").string();
  struct Case {
    std::string args, says;
  } cases[] = {
      {"--method sgbm --left " + (dir / "i1.png").string() + " --right " + (dir / "i1.png").string(), "i1.png: 1 px wide"},
      {"--method sgbm --left " + (dir / "i2.png").string() + " --right " + (dir / "i2.png").string(), "i2.png: 2 px wide"},
      {"--method bm --left " + (dir / "i1.png").string() + " --right " + (dir / "i1.png").string(),
       "i1.png: 1x1 px is smaller than StereoBM's 15 px window"},
      {"--method sgbm --max-disparity 385 --left " + l + " --right " + rr, "left.png: 384 px wide, but --max-disparity 385 searches 400"},
      {"--method sgbm --max-disparity 1024 --left " + l + " --right " + rr, "searches 1024 disparities"},
      {"--method sgbm --max-disparity 369 --left " + l + " --right " + rr, "searches 384 disparities"},
  };
  for (const auto& c : cases) {
    const auto r = run_command(kBin + " stereo " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
  }
  // Just inside what SGBM takes, it matches.
  const auto ok = run_command(kBin + " stereo --json --method sgbm --max-disparity 368 --left " + l + " --right " + rr);
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  fs::remove_all(dir);
}

TEST(BadInput, StereoGroundTruthAndMaskAreReadAsEveryImageIs) {
  const auto dir = temp_dir("gt");
  cv::Mat img(48, 64, CV_8UC1);
  cv::randu(img, 0, 255);
  ASSERT_TRUE(cv::imwrite((dir / "l.png").string(), img));
  ASSERT_TRUE(cv::imwrite((dir / "g.png").string(), cv::Mat(48, 64, CV_16UC1, cv::Scalar(16 * 4))));
  write(dir / "text.png", "not an image\n");
  write_png_header(dir / "big.png", 20000, 20000);
  const std::string pair = " stereo --json --max-disparity 16 --left " + (dir / "l.png").string() + " --right " + (dir / "l.png").string();
  struct Case {
    std::string args, says;
  } cases[] = {
      {" --gt " + (dir / "text.png").string(), "text.png: cannot read the ground-truth image"},
      {" --gt " + (dir / "big.png").string(), "big.png: 20000 x 20000 = 400000000 pixels is more than limits.max_image_pixels"},
      {" --gt " + (dir / "g.png").string() + " --gt-scale 16 --mask " + (dir / "text.png").string(),
       "text.png: cannot read the mask image"},
      {" --gt " + (dir / "g.png").string() + " --gt-scale 16 --mask " + (dir / "big.png").string(),
       "big.png: 20000 x 20000 = 400000000 pixels is more than limits.max_image_pixels"},
  };
  for (const auto& c : cases) {
    const auto r = run_command(kBin + pair + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
  }
  fs::remove_all(dir);
}

// --- limits with names ----------------------------------------------------------------------------

TEST(BadInput, InputsBeyondTheLimitsAreRefusedBeforeTheWorkWithTheLimitNamed) {
  const auto dir = temp_dir("limits");
  // A 20000 x 20000 image (the issue's 389 KB PNG cost 8.3 GB): refused from its header, at once.
  write_png_header(dir / "big.png", 20000, 20000);
  const auto t0 = std::chrono::steady_clock::now();
  for (const std::string& cmd : std::vector<std::string>{"stereo --left " + (dir / "big.png").string() + " --right " + (dir / "big.png").string(),
                                "stereo --method bm --left " + (dir / "big.png").string() + " --right " + (dir / "big.png").string(),
                                "vfh --disparity " + (dir / "big.png").string()}) {
    const auto r = run_command(kBin + " " + cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("big.png: 20000 x 20000 = 400000000 pixels is more than limits.max_image_pixels = 100000000"),
              std::string::npos)
        << r.output;
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
  // A route longer than the configuration allows (here lowered to 10 waypoints).
  std::string route;
  for (int k = 1; k <= 12; ++k) route += std::to_string(k) + ",35.0" + std::to_string(k) + ",-117.0,10,10\n";
  write(dir / "long.rddf", route);
  write(dir / "limits.yaml", "limits:\n  max_route_waypoints: 10\n");
  for (const std::string& cmd : std::vector<std::string>{"route info", "route export --gpx " + (dir / "x.gpx").string()}) {
    const auto r = run_command(kBin + " " + cmd + " " + (dir / "long.rddf").string() + " --config " + (dir / "limits.yaml").string());
    EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("long.rddf: 12 lines, more than limits.max_route_waypoints = 10 waypoints"), std::string::npos)
        << r.output;
  }
  // A configuration file larger than 4 MiB, and one nested deeper than 32 levels.
  write(dir / "huge.yaml", "junk:\n" + std::string(5 << 20, '#') + "\n");
  std::string deep = "control:\n";
  for (int k = 0; k < 40; ++k) deep += std::string(2 * k + 2, ' ') + "k:\n";
  write(dir / "deep.yaml", deep);
  for (const auto& [file, says] : {std::pair{"huge.yaml", "huge.yaml: is 5242887 bytes, more than limits.max_config_bytes = 4194304 bytes"},
                                   std::pair{"deep.yaml", "deep.yaml:33: nested deeper than limits.max_config_depth = 32 levels"}}) {
    const auto r = run_command(kBin + " sim --quiet --config " + (dir / file).string());
    EXPECT_EQ(r.exit_code, 2) << file << "\n" << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << r.output;
  }
  fs::remove_all(dir);
}

// --- a GPS stream with a lie in it -----------------------------------------------------------------

TEST(BadInput, AnNctHeaderWithABadLengthLosesNoFrameBehindIt) {
  SLEIPNIR_REQUIRE_SHARED_DATA(navcom, "gps/gpsd/navcom.log");
  const auto dir = temp_dir("nct");
  std::ifstream in(navcom, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  // The issue's case: 02 99 66 B1 with length 2044, 1565 bytes before the end.
  bytes.insert(bytes.size() - 1565, std::string("\x02\x99\x66\xB1\xFC\x07", 6));
  write(dir / "bad.log", bytes);
  const auto r = run_command(kBin + " gps decode --problems " + (dir / "bad.log").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"frames\":77"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"epochs\":6"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("NCT frame 0xB1 claims 2048 bytes, running past the frame at byte"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

}  // namespace
