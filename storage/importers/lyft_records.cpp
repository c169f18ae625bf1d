#include "storage/importers/lyft_records.h"

#include <cstring>

namespace up::storage {
namespace {

constexpr size_t kSceneBytes = 96, kFrameBytes = 136, kAgentBytes = 116;

template <typename T>
void copy_at(const uint8_t* record, size_t offset, T& out) {
  std::memcpy(&out, record + offset, sizeof(T));
}

// 16 UTF-32LE code units, NUL-padded; L5 hosts are ASCII, other code points become '?'.
std::string utf32_text(const uint8_t* p, int units) {
  std::string s;
  for (int i = 0; i < units; ++i) {
    uint32_t c;
    std::memcpy(&c, p + 4 * i, 4);
    if (c == 0) break;
    s.push_back(c < 128 ? static_cast<char>(c) : '?');
  }
  return s;
}

template <typename Record, size_t kBytes, typename Decode>
std::vector<Record> decode_all(std::span<const uint8_t> bytes, Decode decode) {
  std::vector<Record> out(bytes.size() / kBytes);
  for (size_t i = 0; i < out.size(); ++i) decode(bytes.data() + i * kBytes, out[i]);
  return out;
}

}  // namespace

std::span<const ZarrField> lyft_scene_dtype() {
  static const std::vector<ZarrField> fields = {
      {"frame_index_interval", "<i8", {2}}, {"host", "<U16", {}}, {"start_time", "<i8", {}}, {"end_time", "<i8", {}}};
  return fields;
}

std::span<const ZarrField> lyft_frame_dtype() {
  static const std::vector<ZarrField> fields = {{"timestamp", "<i8", {}},
                                                {"agent_index_interval", "<i8", {2}},
                                                {"traffic_light_faces_index_interval", "<i8", {2}},
                                                {"ego_translation", "<f8", {3}},
                                                {"ego_rotation", "<f8", {3, 3}}};
  return fields;
}

std::span<const ZarrField> lyft_agent_dtype() {
  static const std::vector<ZarrField> fields = {
      {"centroid", "<f8", {2}}, {"extent", "<f4", {3}},  {"yaw", "<f4", {}},
      {"velocity", "<f4", {2}}, {"track_id", "<u8", {}}, {"label_probabilities", "<f4", {kLyftLabelCount}}};
  return fields;
}

std::vector<LyftScene> decode_lyft_scenes(std::span<const uint8_t> bytes) {
  return decode_all<LyftScene, kSceneBytes>(bytes, [](const uint8_t* r, LyftScene& s) {
    copy_at(r, 0, s.frame_begin);
    copy_at(r, 8, s.frame_end);
    s.host = utf32_text(r + 16, 16);
    copy_at(r, 80, s.start_time_ns);
    copy_at(r, 88, s.end_time_ns);
  });
}

std::vector<LyftFrame> decode_lyft_frames(std::span<const uint8_t> bytes) {
  return decode_all<LyftFrame, kFrameBytes>(bytes, [](const uint8_t* r, LyftFrame& f) {
    copy_at(r, 0, f.timestamp_ns);
    copy_at(r, 8, f.agent_begin);
    copy_at(r, 16, f.agent_end);
    copy_at(r, 24, f.traffic_light_begin);
    copy_at(r, 32, f.traffic_light_end);
    copy_at(r, 40, f.ego_translation);
    copy_at(r, 64, f.ego_rotation);
  });
}

std::vector<LyftAgent> decode_lyft_agents(std::span<const uint8_t> bytes) {
  return decode_all<LyftAgent, kAgentBytes>(bytes, [](const uint8_t* r, LyftAgent& a) {
    copy_at(r, 0, a.centroid);
    copy_at(r, 16, a.extent);
    copy_at(r, 28, a.yaw);
    copy_at(r, 32, a.velocity);
    copy_at(r, 40, a.track_id);
    copy_at(r, 48, a.label_probabilities);
  });
}

}  // namespace up::storage
