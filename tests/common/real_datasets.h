// The small real dataset files of ../shared/datasets (ref/datasets.md §5), outside the project: found
// through UNIPLANNER_DATASETS_DIR or next to the source tree. Tests GTEST_SKIP, saying where they
// looked, when a file is absent (a user's clone has no ../shared).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace up::testing {

inline std::filesystem::path real_datasets_dir() {
  if (const char* dir = std::getenv("UNIPLANNER_DATASETS_DIR")) return dir;
  return std::filesystem::path(UNIPLANNER_SOURCE_DIR) / ".." / "shared" / "datasets";
}

// `relative` under the datasets dir; empty if absent.
inline std::filesystem::path find_real_dataset(const std::string& relative) {
  const std::filesystem::path path = real_datasets_dir() / relative;
  return std::filesystem::exists(path) ? path : std::filesystem::path();
}

// Expects f() to throw a std::exception whose message contains every part.
inline void expect_error_naming(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no error raised";
  } catch (const std::exception& e) {
    for (const std::string& part : parts) EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

}  // namespace up::testing

// Declares `var` for the real file or skips the test naming where it looked.
#define UP_REAL_DATASET_OR_SKIP(var, relative)                                                      \
  const std::filesystem::path var = ::up::testing::find_real_dataset(relative);                     \
  if (var.empty())                                                                                  \
  GTEST_SKIP() << "real dataset file absent: " << (::up::testing::real_datasets_dir() / (relative)) \
               << " (set UNIPLANNER_DATASETS_DIR)"
