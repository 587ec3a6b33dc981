// Stated ranges of the numeric keys (common/config.h's Range, getInRange), every shipped scenario inside them, and
// the exit codes an exception maps to (app/interrupt.h). The CLI's side of both is in test_cli.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <new>
#include <stdexcept>

#include "app/interrupt.h"
#include "app/scenario.h"
#include "common/config.h"
#include "support/input_error.h"

TEST(Config, RangesAndNumberText) {
  EXPECT_EQ(sag::Range::closed(0, 1).text(), "[0, 1]");
  EXPECT_EQ(sag::Range::leftOpen(0, 100).text(), "(0, 100]");
  EXPECT_EQ(sag::Range::open(0.5, 1).text(), "(0.5, 1)");
  EXPECT_TRUE(sag::Range::leftOpen(0, 100).contains(100));
  EXPECT_FALSE(sag::Range::leftOpen(0, 100).contains(0));
  EXPECT_FALSE(sag::Range::open(0.5, 1).contains(1));
  EXPECT_FALSE(sag::Range::closed(-1e300, 1e300).contains(std::nan("")));
  EXPECT_EQ(sag::numberText(1e308), "1e+308");
  EXPECT_EQ(sag::numberText(86400), "86400");
  EXPECT_EQ(sag::numberText(0.1), "0.1");
}

// The range getters: the value's origin (file:line or the --set argument), the key, the range, the value.
TEST(Config, RangeGettersNameTheOriginTheKeyAndTheRange) {
  const auto dir = std::filesystem::temp_directory_path() / "sag_test_config";
  std::filesystem::create_directories(dir);
  const auto defaults = dir / "defaults.yaml", file = dir / "overlay.yaml";
  std::ofstream(defaults) << "a:\n  x: 1.0\n  n: 3\n  v: [1, 2]\n";
  std::ofstream(file) << "a:\n  x: 200\n";
  sag::Config c = sag::Config::load(file.string(), defaults.string());
  using sag::Range;
  using sag::test::inputErrorOf;
  EXPECT_EQ(inputErrorOf([&] { c.getInRange("a.x", Range::leftOpen(0, 100)); }),
            file.string() + ":2: key 'a.x': expected a number in (0, 100], got 200");
  EXPECT_EQ(c.getInRange("a.x", Range::closed(0, 200)), 200.0);
  c.set("a.x=.inf");
  EXPECT_EQ(inputErrorOf([&] { c.getInRange("a.x", Range::closed(0, 1e308)); }),
            "--set a.x=.inf: key 'a.x': expected a finite number, got '.inf'");
  c.set("a.x=.nan");
  EXPECT_NE(inputErrorOf([&] { c.getDouble("a.x"); }).find("expected a finite number"), std::string::npos);
  EXPECT_EQ(c.getIntInRange("a.n", 1, 100), 3);
  c.set("a.n=101");
  EXPECT_EQ(inputErrorOf([&] { c.getIntInRange("a.n", 1, 100); }),
            "--set a.n=101: key 'a.n': expected an integer in 1..100, got 101");
  c.set("a.v=[1, -2]");
  EXPECT_EQ(inputErrorOf([&] { c.getVectorInRange("a.v", 2, Range::closed(0, 1e6)); }),
            "--set a.v=[1, -2]: key 'a.v': element 1: expected a number in [0, 1e+06], got -2");
}

// The stated ranges hold every shipped scenario and the defaults (each scenario loads as shipped).
TEST(Config, EveryShippedScenarioIsInsideTheRanges) {
  const auto names = sag::app::scenarioNames();
  EXPECT_GE(names.size(), 16u);
  for (const auto& n : names) {
    EXPECT_EQ(sag::test::inputErrorOf([&] { (void)sag::app::loadScenario(n, {}); }), "") << n;
  }
}

// What reaches the top of a command: InputError (and a stray YAML exception) is bad input, anything else internal.
TEST(ExitCodes, ExceptionsMapToExitCodes) {
  EXPECT_EQ(sag::app::exitCodeFor(sag::InputError("x")), 2);
  EXPECT_EQ(sag::app::exitCodeFor(YAML::BadConversion(YAML::Mark::null_mark())), 2);
  EXPECT_EQ(sag::app::exitCodeFor(std::runtime_error("x")), 3);
  EXPECT_EQ(sag::app::exitCodeFor(std::logic_error("x")), 3);
  EXPECT_EQ(sag::app::exitCodeFor(std::bad_alloc()), 3);
  EXPECT_EQ(sag::app::exitCodeForSignal(SIGINT), 130);
  EXPECT_EQ(sag::app::exitCodeForSignal(SIGTERM), 143);
}
