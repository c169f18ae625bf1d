// Waymo Open Motion Dataset `scenario/` files: TFRecord files whose records are serialized
// waymo.open_dataset.Scenario protos (ref/datasets.md §2). Decoding uses protoc-generated code for
// the subset in waymo_scenario.proto; the result is a RecordedLog (every track, 91 steps in the
// training split at 10 Hz) plus the scenario's own indexes.
#pragma once

#include "storage/importers/recorded_log.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace up::storage {

struct WaymoScenario {
  RecordedLog log;  // tracks in file order; the SDC has is_ego set
  std::string scenario_id;
  int current_time_index = 0;          // 10 in the training split
  int sdc_track_index = -1;            // index into log.tracks
  std::vector<int> tracks_to_predict;  // indexes into log.tracks
};

// Decodes one record. `where` names it in errors ("<file>: record <i>: <field>: <reason>"):
// a malformed protobuf, a track whose state count differs from the timestamps, an index out of range.
WaymoScenario decode_waymo_scenario(std::span<const uint8_t> record, const std::string& where);

// Reads every record of a TFRecord file in order and hands each decoded scenario to `visit`.
// Returns the number of records.
int64_t read_waymo_file(const std::filesystem::path& path, const std::function<void(const WaymoScenario&)>& visit);

}  // namespace up::storage
