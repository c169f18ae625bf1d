// A fresh, empty directory under the build tree for one test, named after the test, plus the
// one way tests run a Python reference script (/usr/bin/python3 has numpy, torch, scikit-learn).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace up::testing {

inline std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(UNIPLANNER_BUILD_DIR) / "test_scratch" /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Runs tests/reference/<script> with the arguments; returns the exit status (0 = success).
inline int run_reference_script(const std::string& script, const std::string& arguments) {
  const std::string command =
      "/usr/bin/python3 " + std::string(UNIPLANNER_SOURCE_DIR) + "/tests/reference/" + script + " " + arguments;
  return std::system(command.c_str());
}

}  // namespace up::testing
