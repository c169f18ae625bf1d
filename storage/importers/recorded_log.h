// What the Waymo and Lyft importers hand to pair extraction: one recorded scenario (a Waymo
// Scenario record or a Lyft scene) as tracks on its time grid, in the dataset's world frame.
//   timestamps_s  (T,)  seconds of each step (real steps are about 0.1 s, not exact)
//   track.states  (T,)  one state per step; valid == false where the agent was not observed
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace up::storage {

// Agent classes that matter for pairs (ref/uniplanner.md §1: only vehicles make pairs).
enum class RecordedAgentType : int { kVehicle = 0, kPedestrian = 1, kCyclist = 2, kOther = 3 };

struct RecordedState {
  double x = 0, y = 0;    // box centre, world metres
  double heading = 0;     // rad, counter-clockwise from world +x
  double vx = 0, vy = 0;  // world-frame velocity, m/s
  bool valid = false;
};

struct RecordedTrack {
  int64_t id = 0;  // the dataset's track id (unique within the recorded log)
  RecordedAgentType type = RecordedAgentType::kOther;
  bool is_ego = false;
  std::vector<RecordedState> states;  // (T,)
};

struct RecordedLog {
  std::string name;                   // "<file>#<record or scene index>", for messages
  std::vector<double> timestamps_s;   // (T,)
  std::vector<RecordedTrack> tracks;  // each with T states
};

}  // namespace up::storage
