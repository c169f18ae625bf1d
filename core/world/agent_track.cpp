#include "core/world/agent_track.h"

#include "core/geometry/angle.h"

#include <algorithm>
#include <stdexcept>

namespace up::world {

bool AgentTrack::valid_over(int first, int last) const {
  if (first < 0 || last >= static_cast<int>(states.size())) return false;
  for (int t = first; t <= last; ++t)
    if (!states[static_cast<size_t>(t)].valid) return false;
  return true;
}

bool can_be_ego(const WorldLog& log, const AgentTrack& track) {
  if (track.type != AgentType::kVehicle || track.length > 6.0 || !track.valid_over(0, log.steps() - 1)) return false;
  return std::none_of(track.lanes.begin(), track.lanes.end(), [](int lane) { return lane < 0; });
}

void downsample(WorldLog& log, int factor) {
  if (factor < 1) throw std::invalid_argument("downsample: factor must be >= 1");
  for (AgentTrack& track : log.tracks) {
    size_t kept = 0;
    for (size_t i = 0; i < track.states.size(); i += static_cast<size_t>(factor), ++kept) {
      track.states[kept] = track.states[i];
      if (!track.lanes.empty()) track.lanes[kept] = track.lanes[i];
    }
    track.states.resize(kept);
    if (!track.lanes.empty()) track.lanes.resize(kept);
  }
  log.dt *= factor;
}

void derive_motion(AgentTrack& track, double dt) {
  auto& s = track.states;
  const int n = static_cast<int>(s.size());
  auto valid = [&](int i) { return i >= 0 && i < n && s[static_cast<size_t>(i)].valid; };
  for (int i = 0; i < n; ++i) {
    if (!valid(i)) continue;
    const int lo = valid(i - 1) ? i - 1 : i, hi = valid(i + 1) ? i + 1 : i;
    AgentState& c = s[static_cast<size_t>(i)];
    if (hi == lo) {
      c.ax = c.ay = c.yaw_rate = 0;
      continue;
    }
    const AgentState& a = s[static_cast<size_t>(lo)];
    const AgentState& b = s[static_cast<size_t>(hi)];
    const double span = (hi - lo) * dt;
    c.ax = (b.vx - a.vx) / span;
    c.ay = (b.vy - a.vy) / span;
    c.yaw_rate = wrap_angle(b.heading - a.heading) / span;
  }
}

}  // namespace up::world
