#include "storage/importers/waymo_reader.h"

#include "storage/importers/tfrecord_reader.h"
#include "storage/importers/waymo_scenario.pb.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace up::storage {
namespace {

namespace wod = waymo::open_dataset;

RecordedAgentType agent_type_of(wod::Track::ObjectType type) {
  switch (type) {
    case wod::Track::TYPE_VEHICLE: return RecordedAgentType::kVehicle;
    case wod::Track::TYPE_PEDESTRIAN: return RecordedAgentType::kPedestrian;
    case wod::Track::TYPE_CYCLIST: return RecordedAgentType::kCyclist;
    default: return RecordedAgentType::kOther;
  }
}

// Invalid states often carry only center_z (ref/datasets.md §2.6): absent fields read as 0 and only
// `valid` is trusted. A valid state must have finite pose and velocity.
RecordedState state_of(const wod::ObjectState& s, const std::string& where) {
  RecordedState r;
  r.valid = s.valid();
  if (!r.valid) return r;
  r.x = s.center_x();
  r.y = s.center_y();
  r.heading = s.heading();
  r.vx = s.velocity_x();
  r.vy = s.velocity_y();
  if (!std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.heading) || !std::isfinite(r.vx) ||
      !std::isfinite(r.vy))
    throw std::runtime_error(where + ": non-finite value in a valid state");
  return r;
}

RecordedTrack track_of(const wod::Track& t, size_t steps, const std::string& where) {
  if (static_cast<size_t>(t.states_size()) != steps)
    throw std::runtime_error(where + ": states: " + std::to_string(t.states_size()) + " states for " +
                             std::to_string(steps) + " timestamps");
  RecordedTrack track;
  track.id = t.id();
  track.type = agent_type_of(t.object_type());
  track.states.reserve(steps);
  for (int j = 0; j < t.states_size(); ++j)
    track.states.push_back(state_of(t.states(j), where + ": states[" + std::to_string(j) + "]"));
  return track;
}

void check_index(int index, size_t count, const std::string& where) {
  if (index < 0 || static_cast<size_t>(index) >= count)
    throw std::runtime_error(where + ": index " + std::to_string(index) + " out of range for " + std::to_string(count) +
                             " tracks");
}

}  // namespace

WaymoScenario decode_waymo_scenario(std::span<const uint8_t> record, const std::string& where) {
  if (record.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error(where + ": record of " + std::to_string(record.size()) +
                             " bytes exceeds protobuf's 2 GiB limit");
  wod::Scenario proto;
  if (!proto.ParseFromArray(record.data(), static_cast<int>(record.size())))
    throw std::runtime_error(where + ": not a valid Scenario protobuf (" + std::to_string(record.size()) + " bytes)");
  WaymoScenario out;
  out.scenario_id = proto.scenario_id();
  out.current_time_index = proto.current_time_index();
  out.log.name = where + " (scenario " + out.scenario_id + ")";
  out.log.timestamps_s.assign(proto.timestamps_seconds().begin(), proto.timestamps_seconds().end());
  for (size_t j = 0; j < out.log.timestamps_s.size(); ++j)
    if (!std::isfinite(out.log.timestamps_s[j]))
      throw std::runtime_error(where + ": timestamps_seconds[" + std::to_string(j) + "]: not finite");
  const size_t steps = out.log.timestamps_s.size();
  out.log.tracks.reserve(static_cast<size_t>(proto.tracks_size()));
  for (int i = 0; i < proto.tracks_size(); ++i)
    out.log.tracks.push_back(track_of(proto.tracks(i), steps, where + ": tracks[" + std::to_string(i) + "]"));
  if (proto.has_sdc_track_index()) {
    out.sdc_track_index = proto.sdc_track_index();
    check_index(out.sdc_track_index, out.log.tracks.size(), where + ": sdc_track_index");
    out.log.tracks[static_cast<size_t>(out.sdc_track_index)].is_ego = true;
  }
  for (int i = 0; i < proto.tracks_to_predict_size(); ++i) {
    const int index = proto.tracks_to_predict(i).track_index();
    check_index(index, out.log.tracks.size(), where + ": tracks_to_predict[" + std::to_string(i) + "]");
    out.tracks_to_predict.push_back(index);
  }
  return out;
}

int64_t read_waymo_file(const std::filesystem::path& path, const std::function<void(const WaymoScenario&)>& visit) {
  TfRecordReader reader(path);
  std::vector<uint8_t> record;
  while (reader.next(record))
    visit(decode_waymo_scenario(record, reader.source() + ": record " + std::to_string(reader.record_index())));
  return reader.record_index() + 1;
}

}  // namespace up::storage
