// The packed little-endian records of a Lyft Level 5 zarr (ref/datasets.md §3.2; offsets checked on
// the real file). Records are misaligned (96, 136, 116 bytes), so fields are copied out with memcpy.
//   scene (96 B)   frame_index_interval i8[2] @0, host U16 @16, start_time i8 @80, end_time i8 @88
//   frame (136 B)  timestamp i8 @0 (ns), agent_index_interval i8[2] @8,
//                  traffic_light_faces_index_interval i8[2] @24, ego_translation f8[3] @40,
//                  ego_rotation f8[3][3] @64 (row-major, ego → world)
//   agent (116 B)  centroid f8[2] @0, extent f4[3] @16, yaw f4 @28, velocity f4[2] @32,
//                  track_id u8 @40, label_probabilities f4[17] @48
#pragma once

#include "storage/importers/zarr_array.h"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace up::storage {

inline constexpr int kLyftLabelCount = 17;

struct LyftScene {
  int64_t frame_begin = 0, frame_end = 0;  // [begin, end) into frames
  std::string host;                        // e.g. "host-a101"
  int64_t start_time_ns = 0, end_time_ns = 0;
};

struct LyftFrame {
  int64_t timestamp_ns = 0;
  int64_t agent_begin = 0, agent_end = 0;  // [begin, end) into agents
  int64_t traffic_light_begin = 0, traffic_light_end = 0;
  std::array<double, 3> ego_translation{};  // world metres
  std::array<double, 9> ego_rotation{};     // (3, 3) row-major
};

struct LyftAgent {
  std::array<double, 2> centroid{};  // world metres
  std::array<float, 3> extent{};     // length, width, height
  float yaw = 0;                     // rad, world
  std::array<float, 2> velocity{};   // m/s, world
  uint64_t track_id = 0;             // unique within a scene
  std::array<float, kLyftLabelCount> label_probabilities{};
};

// The expected .zarray dtypes, field by field.
std::span<const ZarrField> lyft_scene_dtype();
std::span<const ZarrField> lyft_frame_dtype();
std::span<const ZarrField> lyft_agent_dtype();

// Decode `bytes` (n × record size) into records.
std::vector<LyftScene> decode_lyft_scenes(std::span<const uint8_t> bytes);
std::vector<LyftFrame> decode_lyft_frames(std::span<const uint8_t> bytes);
std::vector<LyftAgent> decode_lyft_agents(std::span<const uint8_t> bytes);

}  // namespace up::storage
