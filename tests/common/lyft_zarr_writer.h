// A small Lyft Level 5 zarr written by the test itself, in the layout the real files have
// (ref/datasets.md §3): DIR/{scenes,frames,agents}/ zarr v2 arrays of the packed records of
// storage/importers/lyft_records.h, blosc-LZ4 chunks with byte shuffle, the last chunk padded to
// full size. Bad-input tests damage a copy of this instead of the real file, so they run on every
// machine; the real file (../shared/datasets) still checks that this layout is the real one.
//
// The scene of `write_straight_drive_zarr`: 130 frames at exactly 10 Hz; the ego drives straight
// at kEgoSpeed along heading kEgoHeading from (100, 200); a car (track 7) keeps 12 m ahead of it in
// every frame and a pedestrian (track 9) stands still in frames 0-59. Agent chunks hold 64 records,
// so the 190 agent records span three chunks.
#pragma once

#include "storage/atomic_file.h"
#include "storage/file_bytes.h"
#include "storage/importers/lyft_records.h"

#include <blosc.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace up::testing {

inline constexpr int kStraightDriveFrames = 130;
inline constexpr int kStraightDriveFrameChunk = 10000;  // as in the real file: one chunk
inline constexpr int kStraightDriveAgentChunk = 64;
inline constexpr int kStraightDriveAgentRecords = kStraightDriveFrames + 60;  // car every frame + pedestrian in 0-59
inline constexpr double kEgoSpeed = 8.0;                                      // m/s
inline constexpr double kEgoHeading = 0.5;                                    // rad, world

// Packs one record field by field at its offset; `record` is (record_bytes,) bytes.
template <typename T>
void put_at(std::vector<uint8_t>& record, size_t offset, const T& value) {
  std::memcpy(record.data() + offset, &value, sizeof(T));
}

// .zarray text for a 1-D structured array of `records` records, `chunk` per chunk.
inline std::string zarray_json(std::span<const storage::ZarrField> dtype, int64_t records, int64_t chunk) {
  nlohmann::json fields = nlohmann::json::array();
  for (const storage::ZarrField& f : dtype) {
    nlohmann::json field = {f.name, f.typestr};
    if (!f.shape.empty()) field.push_back(f.shape);
    fields.push_back(field);
  }
  return nlohmann::json{
      {"chunks", {chunk}},
      {"compressor", {{"blocksize", 0}, {"clevel", 5}, {"cname", "lz4"}, {"id", "blosc"}, {"shuffle", 1}}},
      {"dtype", fields},
      {"fill_value", nullptr},
      {"filters", nullptr},
      {"order", "C"},
      {"shape", {records}},
      {"zarr_format", 2}}
      .dump(4);
}

// Writes DIR/.zarray and the blosc chunks of `packed` (records × record_bytes bytes).
inline void write_zarr_array(const std::filesystem::path& dir, std::span<const storage::ZarrField> dtype,
                             const std::vector<uint8_t>& packed, int64_t record_bytes, int64_t chunk) {
  std::filesystem::create_directories(dir);
  const int64_t records = static_cast<int64_t>(packed.size()) / record_bytes;
  const std::string meta = zarray_json(dtype, records, chunk);
  storage::write_file_atomically(dir / ".zarray",
                                 std::span(reinterpret_cast<const uint8_t*>(meta.data()), meta.size()));
  const size_t chunk_bytes = static_cast<size_t>(chunk * record_bytes);
  for (int64_t c = 0; c * chunk < records; ++c) {
    std::vector<uint8_t> raw(chunk_bytes, 0);  // the last chunk is zero-padded to full size
    const size_t begin = static_cast<size_t>(c) * chunk_bytes;
    std::memcpy(raw.data(), packed.data() + begin, std::min(chunk_bytes, packed.size() - begin));
    std::vector<uint8_t> compressed(chunk_bytes + BLOSC_MAX_OVERHEAD);
    const int n = blosc_compress_ctx(5, 1, static_cast<size_t>(record_bytes), raw.size(), raw.data(), compressed.data(),
                                     compressed.size(), "lz4", 0, 1);
    ASSERT_GT(n, 0) << "blosc_compress_ctx failed for " << dir;
    compressed.resize(static_cast<size_t>(n));
    storage::write_file_atomically(dir / std::to_string(c), compressed);
  }
}

// Appends one 96-byte scene record: frames [0, frames), host "host-test", 10 Hz times.
inline void pack_scene(std::vector<uint8_t>& out, int64_t frames, int64_t start_ns) {
  std::vector<uint8_t> r(96, 0);
  put_at(r, 0, int64_t{0});
  put_at(r, 8, frames);
  const std::string host = "host-test";
  for (size_t i = 0; i < host.size(); ++i) put_at(r, 16 + 4 * i, static_cast<uint32_t>(host[i]));  // UTF-32LE
  put_at(r, 80, start_ns);
  put_at(r, 88, start_ns + (frames - 1) * 100'000'000);
  out.insert(out.end(), r.begin(), r.end());
}

// Appends one 136-byte frame record with the ego at `xy` heading kEgoHeading.
inline void pack_frame(std::vector<uint8_t>& out, int64_t timestamp_ns, int64_t agent_begin, int64_t agent_end,
                       double x, double y) {
  std::vector<uint8_t> r(136, 0);
  put_at(r, 0, timestamp_ns);
  put_at(r, 8, agent_begin);
  put_at(r, 16, agent_end);
  const double c = std::cos(kEgoHeading), s = std::sin(kEgoHeading);
  const double translation[3] = {x, y, 0.0};
  const double rotation[9] = {c, -s, 0, s, c, 0, 0, 0, 1};  // (3, 3) row-major, ego → world
  put_at(r, 40, translation);
  put_at(r, 64, rotation);
  out.insert(out.end(), r.begin(), r.end());
}

// Appends one 116-byte agent record; `label` gets probability 1 (3 = CAR, 14 = PEDESTRIAN).
inline void pack_agent(std::vector<uint8_t>& out, double x, double y, float yaw, float vx, float vy, uint64_t track_id,
                       int label) {
  std::vector<uint8_t> r(116, 0);
  const double centroid[2] = {x, y};
  const float extent[3] = {label == 14 ? 0.5f : 4.5f, label == 14 ? 0.5f : 1.9f, 1.7f};
  const float velocity[2] = {vx, vy};
  float labels[storage::kLyftLabelCount] = {};
  labels[label] = 1.0f;
  put_at(r, 0, centroid);
  put_at(r, 16, extent);
  put_at(r, 28, yaw);
  put_at(r, 32, velocity);
  put_at(r, 40, track_id);
  put_at(r, 48, labels);
  out.insert(out.end(), r.begin(), r.end());
}

// Writes the straight-drive scene described at the top of this file into `dir`.
inline void write_straight_drive_zarr(const std::filesystem::path& dir) {
  const double c = std::cos(kEgoHeading), s = std::sin(kEgoHeading);
  const int64_t start_ns = 1'600'000'000'000'000'000;
  std::vector<uint8_t> scenes, frames, agents;
  pack_scene(scenes, kStraightDriveFrames, start_ns);
  int64_t agent_count = 0;
  for (int k = 0; k < kStraightDriveFrames; ++k) {
    const double along = kEgoSpeed * 0.1 * k;
    const double ego_x = 100 + along * c, ego_y = 200 + along * s;
    const int64_t begin = agent_count;
    pack_agent(agents, ego_x + 12 * c, ego_y + 12 * s, static_cast<float>(kEgoHeading),
               static_cast<float>(kEgoSpeed * c), static_cast<float>(kEgoSpeed * s), 7, 3);
    ++agent_count;
    if (k < 60) {
      pack_agent(agents, 130, 190, 0.0f, 0.0f, 0.0f, 9, 14);
      ++agent_count;
    }
    pack_frame(frames, start_ns + 100'000'000LL * k, begin, agent_count, ego_x, ego_y);
  }
  write_zarr_array(dir / "scenes", storage::lyft_scene_dtype(), scenes, 96, kStraightDriveFrameChunk);
  write_zarr_array(dir / "frames", storage::lyft_frame_dtype(), frames, 136, kStraightDriveFrameChunk);
  write_zarr_array(dir / "agents", storage::lyft_agent_dtype(), agents, 116, kStraightDriveAgentChunk);
}

}  // namespace up::testing
