// Wall-clock laps of the dictionary build's stages (DictionaryBuildTimings), shared by its two
// inputs: dictionary_build.cpp (pair .npz files, synthetic pairs) and dictionary_build_shards.cpp.
#pragma once

#include <chrono>

namespace up::dictionary_build {

class StageClock {
 public:
  // Sets `slot` to the seconds since the last lap (or the start).
  void lap(double& slot) {
    slot = seconds_since(stage_);
    stage_ = std::chrono::steady_clock::now();
  }
  double total() const { return seconds_since(start_); }

 private:
  static double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), stage_ = start_;
};

}  // namespace up::dictionary_build
