// A Lyft Level 5 prediction dataset zarr (ref/datasets.md §3): DIR/{scenes,frames,agents}/ zarr v2
// arrays of the packed records in lyft_records.h. A scene becomes one RecordedLog:
//   - time: frame timestamps (ns) relative to the scene's first frame, about 10 Hz;
//   - ego (first track, id 0, a vehicle): ego_translation, yaw = atan2(R[1][0], R[0][0]), velocity
//     by central differences of positions over the timestamps (one-sided at the ends);
//   - agents: grouped by track_id across the scene's frames (sorted by id), a state per frame
//     where the agent appears; type from the argmax of the label probabilities summed over the
//     track (trajdata's sets: vehicle {CAR, VAN, BUS, TRUCK, EMERGENCY, OTHER_VEHICLE},
//     cyclist {BICYCLE, MOTORCYCLE, CYCLIST, MOTORCYCLIST}, pedestrian {PEDESTRIAN}).
// Errors name the array file and the record: "x.zarr/frames: record 7: agent_index_interval ...".
#pragma once

#include "storage/importers/lyft_records.h"
#include "storage/importers/recorded_log.h"

#include <filesystem>
#include <functional>

namespace up::storage {

class LyftZarr {
 public:
  explicit LyftZarr(const std::filesystem::path& dir);

  const std::vector<LyftScene>& scenes() const { return scenes_; }
  std::vector<LyftFrame> frames(int64_t begin, int64_t end);  // checked against the agents array
  std::vector<LyftAgent> agents(int64_t begin, int64_t end);
  RecordedLog recorded_scene(int64_t scene_index);

 private:
  std::filesystem::path dir_;
  ZarrArray frames_, agents_;
  std::vector<LyftScene> scenes_;  // all of them (a scene is 96 bytes)
};

// Reads every scene in order and hands it to `visit`; returns the number of scenes.
int64_t read_lyft_zarr(const std::filesystem::path& dir, const std::function<void(const RecordedLog&)>& visit);

}  // namespace up::storage
