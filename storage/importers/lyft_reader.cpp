#include "storage/importers/lyft_reader.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace up::storage {
namespace {

constexpr int64_t kEgoTrackId = 0;  // L5 track ids start at 1

RecordedAgentType type_of_label(int label) {
  switch (label) {
    case 3:
    case 4:
    case 6:
    case 7:
    case 8:
    case 9: return RecordedAgentType::kVehicle;
    case 10:
    case 11:
    case 12:
    case 13: return RecordedAgentType::kCyclist;
    case 14: return RecordedAgentType::kPedestrian;
    default: return RecordedAgentType::kOther;
  }
}

std::string record_where(const std::filesystem::path& array, int64_t index) {
  return array.string() + ": record " + std::to_string(index);
}

void check_interval(int64_t begin, int64_t end, int64_t limit, const std::string& where, const char* field,
                    const char* target) {
  if (begin < 0 || end < begin || end > limit)
    throw std::runtime_error(where + ": " + field + " [" + std::to_string(begin) + ", " + std::to_string(end) +
                             ") outside " + target + " (" + std::to_string(limit) + " records)");
}

bool finite_all(std::initializer_list<double> values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

// Ego velocity from positions: central differences, one-sided at the first and last frame.
void differentiate_ego(RecordedTrack& ego, const std::vector<double>& t) {
  const size_t n = ego.states.size();
  for (size_t k = 0; k < n && n > 1; ++k) {
    const size_t a = k == 0 ? 0 : k - 1, b = k + 1 == n ? n - 1 : k + 1;
    const double dt = t[b] - t[a];
    ego.states[k].vx = dt > 0 ? (ego.states[b].x - ego.states[a].x) / dt : 0.0;
    ego.states[k].vy = dt > 0 ? (ego.states[b].y - ego.states[a].y) / dt : 0.0;
  }
}

}  // namespace

LyftZarr::LyftZarr(const std::filesystem::path& dir)
    : dir_(dir), frames_(dir / "frames", lyft_frame_dtype()), agents_(dir / "agents", lyft_agent_dtype()) {
  ZarrArray scenes(dir / "scenes", lyft_scene_dtype());
  scenes_ = decode_lyft_scenes(scenes.read(0, scenes.size()));
  for (size_t i = 0; i < scenes_.size(); ++i)
    check_interval(scenes_[i].frame_begin, scenes_[i].frame_end, frames_.size(),
                   record_where(scenes.dir(), static_cast<int64_t>(i)), "frame_index_interval", "frames");
}

std::vector<LyftFrame> LyftZarr::frames(int64_t begin, int64_t end) {
  std::vector<LyftFrame> frames = decode_lyft_frames(frames_.read(begin, end));
  for (size_t i = 0; i < frames.size(); ++i) {
    const LyftFrame& f = frames[i];
    const std::string where = record_where(frames_.dir(), begin + static_cast<int64_t>(i));
    check_interval(f.agent_begin, f.agent_end, agents_.size(), where, "agent_index_interval", "agents");
    const auto& p = f.ego_translation;
    const auto& r = f.ego_rotation;
    if (!finite_all({p[0], p[1], r[0], r[3]})) throw std::runtime_error(where + ": ego pose is not finite");
    if (i > 0 && f.timestamp_ns <= frames[i - 1].timestamp_ns)
      throw std::runtime_error(where + ": timestamp " + std::to_string(f.timestamp_ns) + " does not increase");
  }
  return frames;
}

std::vector<LyftAgent> LyftZarr::agents(int64_t begin, int64_t end) {
  return decode_lyft_agents(agents_.read(begin, end));
}

RecordedLog LyftZarr::recorded_scene(int64_t scene_index) {
  const LyftScene& scene = scenes_.at(static_cast<size_t>(scene_index));
  const std::vector<LyftFrame> frames = this->frames(scene.frame_begin, scene.frame_end);
  const size_t steps = frames.size();
  RecordedLog log;
  log.name = dir_.string() + ": scene " + std::to_string(scene_index) + " (" + scene.host + ")";
  RecordedTrack ego{kEgoTrackId, RecordedAgentType::kVehicle, true, std::vector<RecordedState>(steps)};
  int64_t first_agent = agents_.size(), last_agent = 0;
  for (size_t k = 0; k < steps; ++k) {
    const LyftFrame& f = frames[k];
    log.timestamps_s.push_back(static_cast<double>(f.timestamp_ns - frames[0].timestamp_ns) * 1e-9);
    ego.states[k] = {
        f.ego_translation[0], f.ego_translation[1], std::atan2(f.ego_rotation[3], f.ego_rotation[0]), 0, 0, true};
    if (f.agent_end > f.agent_begin) {
      first_agent = std::min(first_agent, f.agent_begin);
      last_agent = std::max(last_agent, f.agent_end);
    }
  }
  differentiate_ego(ego, log.timestamps_s);
  log.tracks.push_back(std::move(ego));
  if (last_agent <= first_agent) return log;

  const std::vector<LyftAgent> agents = this->agents(first_agent, last_agent);
  std::map<uint64_t, RecordedTrack> by_id;
  std::map<uint64_t, std::array<double, kLyftLabelCount>> label_sums;
  for (size_t k = 0; k < steps; ++k)
    for (int64_t a = frames[k].agent_begin; a < frames[k].agent_end; ++a) {
      const LyftAgent& agent = agents[static_cast<size_t>(a - first_agent)];
      if (!finite_all({agent.centroid[0], agent.centroid[1], agent.yaw, agent.velocity[0], agent.velocity[1]}))
        throw std::runtime_error(record_where(agents_.dir(), a) + ": centroid, yaw or velocity is not finite");
      RecordedTrack& track = by_id[agent.track_id];
      if (track.states.empty()) {
        track.id = static_cast<int64_t>(agent.track_id);
        track.states.resize(steps);
      }
      track.states[k] = {agent.centroid[0], agent.centroid[1], agent.yaw, agent.velocity[0], agent.velocity[1], true};
      auto& sums = label_sums[agent.track_id];
      for (int l = 0; l < kLyftLabelCount; ++l)
        sums[static_cast<size_t>(l)] += agent.label_probabilities[static_cast<size_t>(l)];
    }
  for (auto& [id, track] : by_id) {
    const auto& sums = label_sums[id];
    track.type = type_of_label(static_cast<int>(std::max_element(sums.begin(), sums.end()) - sums.begin()));
    log.tracks.push_back(std::move(track));
  }
  return log;
}

int64_t read_lyft_zarr(const std::filesystem::path& dir, const std::function<void(const RecordedLog&)>& visit) {
  LyftZarr zarr(dir);
  const int64_t n = static_cast<int64_t>(zarr.scenes().size());
  for (int64_t i = 0; i < n; ++i) visit(zarr.recorded_scene(i));
  return n;
}

}  // namespace up::storage
