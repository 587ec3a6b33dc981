#pragma once
// A temporary folder of the running test's own. ctest runs every test as its own process, two or more at a
// time, so a file name shared by two tests (one writing while the other loads it) is a race.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_robot.h"

namespace sag::test {

inline std::filesystem::path scratchDir() {
  const auto dir = std::filesystem::temp_directory_path() / ("sag_scratch_" + testTag("no_test"));
  std::filesystem::create_directories(dir);
  return dir;
}

// scratchDir() / name, as the string most loaders take.
inline std::string scratchPath(const std::string& name) { return (scratchDir() / name).string(); }

}  // namespace sag::test
