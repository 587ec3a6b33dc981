#pragma once
// The robot a scenario test runs on: SAG_TEST_ROBOT (a folder of robots/), else the scenario's own. ctest runs
// the paper robot's scenario tests once more on every other robot under robots/ (tests/CMakeLists.txt) with it
// set; support/pipeline.h loads the scenarios on it, and a tolerance that depends on the robot's size comes from
// the robot's model (pipeline.h: massRatio, baseBody).
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

namespace sag::test {

// "" when unset: the scenario's robot (robot.name, hyqreal_gen3 by default).
inline std::string testRobot() {
  const char* r = std::getenv("SAG_TEST_ROBOT");
  return r ? std::string(r) : std::string();
}

// A name for the test's files, unique per robot: ctest may run one test on two robots at once.
inline std::string testTag(const std::string& fallback) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string tag = info ? std::string(info->test_suite_name()) + "." + info->name() : fallback;
  for (char& c : tag) c = c == '/' ? '_' : c;
  return testRobot().empty() ? tag : testRobot() + "." + tag;
}

}  // namespace sag::test
