#include <cinechaser/core/Options.h>
#include <gtest/gtest.h>
#include <mrpt/config/CConfigFileMemory.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

struct DemoOptions : public StageOptions {
  double r_safe = 0.3;  ///< [m] clearance
  int n = 4;            ///< count
  bool planar = true;   ///< flag
  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override {
    MRPT_LOAD_CONFIG_VAR(r_safe, double, c, s);
    MRPT_LOAD_CONFIG_VAR(n, int, c, s);
    MRPT_LOAD_CONFIG_VAR(planar, bool, c, s);
  }
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override {
    MRPT_SAVE_CONFIG_VAR_COMMENT(r_safe, "[m] clearance");
    MRPT_SAVE_CONFIG_VAR_COMMENT(n, "count");
    MRPT_SAVE_CONFIG_VAR_COMMENT(planar, "flag");
  }
  void validate(const std::string& s) const override {
    requireOption(r_safe > 0, s, "r_safe", r_safe, "must be > 0");
  }
};

enum class Mode { kFast, kExact };
const ChoiceNames<Mode> kModeNames = {{Mode::kFast, "fast"}, {Mode::kExact, "exact"}};

struct ChoiceOptions : public StageOptions {
  Mode mode = Mode::kFast;  ///< fast | exact
  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override {
    loadChoice(c, s, "mode", mode, kModeNames);
  }
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override {
    saveChoice(c, s, "mode", mode, kModeNames, choiceList(kModeNames));
  }
  void validate(const std::string&) const override {}
};

TEST(Options, ChoicesParseStrictlyAndRoundTrip) {
  EXPECT_EQ(parseChoice("exact", kModeNames, "demo", "mode"), Mode::kExact);
  EXPECT_STREQ(choiceName(Mode::kFast, kModeNames), "fast");
  EXPECT_EQ(choiceList(kModeNames), "fast | exact");
  // spelled exactly, case included
  EXPECT_EQ(test::errorText<ConfigError>([] { parseChoice("Exact", kModeNames, "demo", "mode"); }),
            "[demo] mode = Exact: must be one of fast | exact");
  ChoiceOptions a;
  a.mode = Mode::kExact;
  mrpt::config::CConfigFileMemory saved;
  a.saveToConfigFile(saved, "demo");
  const mrpt::config::CConfigFileMemory cfg(saved.getContent());
  ChoiceOptions b;
  loadOptionsStrict(b, cfg, "demo");
  EXPECT_EQ(b.mode, Mode::kExact);
  ChoiceOptions c;
  loadOptionsStrict(c, mrpt::config::CConfigFileMemory("[other]\nx = 1\n"), "demo");
  EXPECT_EQ(c.mode, Mode::kFast);  // absent: the default stays
}

TEST(Options, LoadsKnownKeys) {
  mrpt::config::CConfigFileMemory cfg("[demo]\nr_safe = 0.5\nn = 7\nplanar = false\n");
  DemoOptions o;
  loadOptionsStrict(o, cfg, "demo");
  EXPECT_DOUBLE_EQ(o.r_safe, 0.5);
  EXPECT_EQ(o.n, 7);
  EXPECT_FALSE(o.planar);
}

TEST(Options, MissingSectionKeepsDefaults) {
  mrpt::config::CConfigFileMemory cfg("[other]\nx = 1\n");
  DemoOptions o;
  loadOptionsStrict(o, cfg, "demo");
  EXPECT_DOUBLE_EQ(o.r_safe, 0.3);
}

TEST(Options, UnknownKeyNamesSectionAndKey) {
  mrpt::config::CConfigFileMemory cfg("[demo]\nr_saef = 0.5\n");
  DemoOptions o;
  EXPECT_TRUE(test::throwsMentioning<ConfigError>([&] { loadOptionsStrict(o, cfg, "demo"); },
                                                  {"[demo] unknown key 'r_saef'"}));
}

TEST(Options, NonNumericValueRejected) {
  mrpt::config::CConfigFileMemory cfg("[demo]\nr_safe = abc\n");
  DemoOptions o;
  EXPECT_THROW(loadOptionsStrict(o, cfg, "demo"), ConfigError);
}

// An integer key takes an integer within its type's range; nothing is truncated or wrapped.
TEST(Options, IntegerKeyRejectsFractionsExponentsAndOverflow) {
  for (const char* v : {"4.5", "1e30", "1.9", "99999999999999999999", "-99999999999999999999",
                        "0x10", "4 5", "nan"}) {
    mrpt::config::CConfigFileMemory cfg(std::string("[demo]\nn = ") + v + "\n");
    DemoOptions o;
    EXPECT_TRUE(test::throwsMentioning<ConfigError>([&] { loadOptionsStrict(o, cfg, "demo"); },
                                                    {"[demo] n = "}))
        << "n = " << v << " was read as " << o.n;
  }
  for (const auto& [text, value] : std::vector<std::pair<std::string, int>>{
           {"7", 7}, {"+7", 7}, {"-3", -3}, {"007", 7}, {"2147483647", 2147483647}}) {
    mrpt::config::CConfigFileMemory cfg("[demo]\nn = " + text + "\n");
    DemoOptions o;
    ASSERT_NO_THROW(loadOptionsStrict(o, cfg, "demo")) << text;
    EXPECT_EQ(o.n, value) << text;
  }
}

TEST(Options, DoubleKeyStillTakesIntegersAndFractions) {
  mrpt::config::CConfigFileMemory cfg("[demo]\nr_safe = 1\n");
  DemoOptions o;
  loadOptionsStrict(o, cfg, "demo");
  EXPECT_EQ(o.r_safe, 1.0);
}

TEST(Options, BadBoolRejected) {
  mrpt::config::CConfigFileMemory cfg("[demo]\nplanar = maybe\n");
  DemoOptions o;
  EXPECT_THROW(loadOptionsStrict(o, cfg, "demo"), ConfigError);
}

TEST(Options, RuleViolationNamesValueAndRule) {
  mrpt::config::CConfigFileMemory cfg("[demo]\nr_safe = -1\n");
  DemoOptions o;
  EXPECT_EQ(test::errorText<ConfigError>([&] { loadOptionsStrict(o, cfg, "demo"); }),
            "[demo] r_safe = -1: must be > 0");
}

TEST(Options, StrictFileRejectsDuplicates) {
  const std::string path = ::testing::TempDir() + "/dup.ini";
  {
    std::ofstream f(path);
    f << "[a]\nx = 1\n[b]\ny = 2\n[a]\nz = 3\n";
  }
  mrpt::config::CConfigFileMemory cfg;
  EXPECT_TRUE(test::throwsMentioning<ConfigError>([&] { loadIniFileStrict(path, cfg); },
                                                  {":5: duplicate section [a]"}));
  {
    std::ofstream f(path);
    f << "[a]\nx = 1\nx = 2\n";
  }
  EXPECT_THROW(loadIniFileStrict(path, cfg), ConfigError);
  EXPECT_THROW(loadIniFileStrict(path + ".missing", cfg), ConfigError);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace cinechaser

namespace cinechaser {
namespace {

TEST(Options, ParsesPointLists) {
  const auto pts = parsePointList("1 2 3; 4,5,6 ;-1e-1 0 7.5", "s", "k");
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_DOUBLE_EQ(pts[1].y, 5);
  EXPECT_DOUBLE_EQ(pts[2].x, -0.1);
  EXPECT_TRUE(parsePointList("", "s", "k").empty());
  EXPECT_THROW(parsePointList("1 2; 3 4 5", "s", "k"), ConfigError);
  EXPECT_THROW(parsePointList("1 2 x", "s", "k"), ConfigError);
  EXPECT_THROW(parsePointList("1 2 nan", "s", "k"), ConfigError);
  EXPECT_EQ(parseNumberList("0.5, 1 2", "s", "k").size(), 3u);
}

}  // namespace
}  // namespace cinechaser

namespace cinechaser {
namespace {

TEST(Options, LayeredIniOverridesIncludedFiles) {
  const std::string dir = ::testing::TempDir();
  {
    std::ofstream f(dir + "/base.ini");
    f << "[demo]\nr_safe = 0.4\nn = 2\n[other]\nq = 1\n";
  }
  {
    std::ofstream f(dir + "/top.ini");
    f << "[include]\nfiles = base.ini\n[demo]\nn = 9\n";
  }
  mrpt::config::CConfigFileMemory cfg;
  std::map<std::string, std::string> dirs;
  loadLayeredIni(dir + "/top.ini", cfg, &dirs);
  DemoOptions o;
  loadOptionsStrict(o, cfg, "demo");
  EXPECT_DOUBLE_EQ(o.r_safe, 0.4);
  EXPECT_EQ(o.n, 9);
  EXPECT_EQ(cfg.read_int("other", "q", 0), 1);
  EXPECT_FALSE(cfg.sectionExists("include"));
  {
    std::ofstream f(dir + "/cycle.ini");
    f << "[include]\nfiles = cycle.ini\n";
  }
  EXPECT_THROW(loadLayeredIni(dir + "/cycle.ini", cfg), ConfigError);
  {
    std::ofstream f(dir + "/badinc.ini");
    f << "[include]\nfile = base.ini\n";
  }
  EXPECT_THROW(loadLayeredIni(dir + "/badinc.ini", cfg), ConfigError);
  EXPECT_EQ(resolvePath("/a/b", "c.ini"), "/a/b/c.ini");
  EXPECT_EQ(resolvePath("/a/b", "/c.ini"), "/c.ini");
}

TEST(ErrorMessages, ReportACallThatThrowsNothingTheWrongTypeOrAnotherMessage) {
  const auto none = [] {};
  const auto config = [] { throw ConfigError("[demo] n = 3: must be > 4"); };
  EXPECT_FALSE(test::throwsMentioning<ConfigError>(none, {"n = 3"}));
  EXPECT_FALSE(test::throwsMentioning<ConfigError>(config, {"n = 3", "must be < 2"}));
  EXPECT_TRUE(test::throwsMentioning<ConfigError>(config, {"[demo]", "n = 3", "must be > 4"}));
  EXPECT_EQ(test::errorText<ConfigError>(none), "(nothing thrown)");
  EXPECT_EQ(test::errorText<ConfigError>(config), "[demo] n = 3: must be > 4");
  EXPECT_THROW(test::throwsMentioning<std::invalid_argument>(config, {}), ConfigError);
}

}  // namespace
}  // namespace cinechaser
