#include "sleipnir/core/params.hpp"

#include <gtest/gtest.h>

namespace sleipnir::core {
namespace {

struct Inner {
  int count = 3;
  static const ParamTable<Inner>& params() {
    using O = Inner;
    static const auto t = ParamTable<O>().add(SLEIPNIR_PARAM(count), "", 1, 10, "how many");
    return t;
  }
};

struct Opts {
  double gain = 0.5;
  bool enabled = true;
  std::string mode = "fast";
  Inner inner;
  static const ParamTable<Opts>& params() {
    using O = Opts;
    static const auto t = ParamTable<O>()
                              .add(SLEIPNIR_PARAM(gain), "1/s", 0.0, 2.0, "loop gain")
                              .add(SLEIPNIR_PARAM(enabled), "switch")
                              .add(SLEIPNIR_PARAM(mode), "speed", {"fast", "slow"})
                              .nest(SLEIPNIR_PARAM(inner));
    return t;
  }
};

std::string error_of(const std::string& yaml) {
  try {
    ConfigFile::parse(yaml, "test.yaml").section<Opts>("ctl");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Params, DefaultsWhenSectionAbsent) {
  const auto o = ConfigFile::parse("other: {x: 1}\n", "t.yaml").section<Opts>("ctl");
  EXPECT_DOUBLE_EQ(o.gain, 0.5);
  EXPECT_TRUE(o.enabled);
  EXPECT_EQ(o.inner.count, 3);
}

TEST(Params, OverridesNestedKeys) {
  const auto o = ConfigFile::parse("ctl:\n  gain: 1.5\n  mode: slow\n  inner:\n    count: 7\n", "t.yaml").section<Opts>("ctl");
  EXPECT_DOUBLE_EQ(o.gain, 1.5);
  EXPECT_EQ(o.mode, "slow");
  EXPECT_EQ(o.inner.count, 7);
}

TEST(Params, RefusesOutOfRangeWithKeyLineAndRange) {
  EXPECT_EQ(error_of("ctl:\n  gain: 3\n"), "test.yaml:2: 'ctl.gain' = 3.0 1/s is out of range [0.0, 2.0]");
}

TEST(Params, RefusesUnknownKeyAndNamesKnownOnes) {
  const auto e = error_of("ctl:\n  gian: 1\n");
  EXPECT_NE(e.find("test.yaml:2: unknown parameter 'ctl.gian'"), std::string::npos) << e;
  EXPECT_NE(e.find("gain"), std::string::npos);
}

TEST(Params, RefusesWrongTypesAndWords) {
  EXPECT_NE(error_of("ctl:\n  gain: fast\n").find("'ctl.gain' = 'fast' is not a number"), std::string::npos);
  EXPECT_NE(error_of("ctl:\n  mode: medium\n").find("is not one of: fast, slow"), std::string::npos);
  EXPECT_NE(error_of("ctl:\n  inner:\n    count: 2.5\n").find("test.yaml:3: 'ctl.inner.count' must be a whole number"),
            std::string::npos);
}

TEST(Params, RefusesAComplexKey) {
  // Found by fuzz/config_fuzz.cpp: "? a: b" makes a map a key; it used to escape as a yaml-cpp exception.
  EXPECT_EQ(error_of("ctl:\n  inner:\n   ? count: 2\n"), "test.yaml:3: a key under 'ctl.inner' must be a plain name");
}

TEST(Params, SyntaxErrorNamesLine) {
  try {
    ConfigFile::parse("a: [1, 2\nb: 3\n", "bad.yaml");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "bad.yaml");
    EXPECT_FALSE(e.position().empty());
  }
}

TEST(Params, ADuplicateKeyIsRefusedWithBothLines) {
  // YAML keeps one of the two silently; a configuration refuses both.
  const auto e = error_of("ctl:\n  gain: 1.0\n  inner:\n    count: 2\n  gain: 1.5\n");
  EXPECT_NE(e.find("test.yaml:5: duplicate key 'gain' (first given on line 2)"), std::string::npos) << e;
  EXPECT_NE(error_of("ctl: {}\nctl: {}\n").find("test.yaml:2: duplicate key 'ctl'"), std::string::npos);
}

TEST(Params, FilesBeyondTheSizeOrNestingLimitOrExpandingThroughAliasesAreRefused) {
  ConfigFileLimits limits;
  limits.max_bytes = 64;
  limits.max_depth = 3;
  auto refused = [&](const std::string& yaml) {
    try {
      ConfigFile::parse(yaml, "test.yaml", limits);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refused(std::string(65, '#')).find("test.yaml: is 65 bytes, more than limits.max_config_bytes = 64 bytes"),
            std::string::npos);
  EXPECT_EQ(refused("a:\n  b:\n    c: 1\n"), "");
  EXPECT_NE(refused("a:\n  b:\n    c:\n      d: 1\n").find("test.yaml:4: nested deeper than limits.max_config_depth = 3"),
            std::string::npos);
  EXPECT_NE(refused("a: [[[[1]]]]").find("nested deeper than limits.max_config_depth = 3"), std::string::npos);
  limits.max_bytes = 1 << 20;
  limits.max_depth = 32;
  std::string bomb = "a: &a [x, x, x, x, x, x, x, x]\n";
  for (int k = 1; k < 8; ++k) {
    bomb += "b" + std::to_string(k) + ": &b" + std::to_string(k) + " [";
    for (int j = 0; j < 8; ++j) bomb += (j ? ", *" : "*") + std::string(k == 1 ? "a" : "b" + std::to_string(k - 1));
    bomb += "]\n";
  }
  EXPECT_NE(refused(bomb).find("aliases repeated within each other"), std::string::npos);
}

TEST(Params, ANotANumberIsNamedAsYamlWritesIt) {
  const auto e = error_of("ctl:\n  gain: .nan\n");
  EXPECT_NE(e.find("test.yaml:2: 'ctl.gain' = .nan 1/s is out of range [0.0, 2.0]"), std::string::npos) << e;
}

TEST(Params, DescribeListsEveryParameterWithUnitAndRange) {
  const auto info = Opts::params().describe(Opts{});
  ASSERT_EQ(info.size(), 4u);
  EXPECT_EQ(info[0].key, "gain");
  EXPECT_EQ(info[0].unit, "1/s");
  EXPECT_EQ(info[0].range, "[0.0, 2.0]");
  EXPECT_EQ(info[3].key, "inner.count");
}

}  // namespace
}  // namespace sleipnir::core
