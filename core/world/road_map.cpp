#include "core/world/road_map.h"

#include "core/geometry/angle.h"

#include <cmath>
#include <limits>

namespace up::world {

LightState TrafficSignal::state_at(double time_s) const {
  const double cycle = green_s + yellow_s + red_s;
  double t = std::fmod(time_s + offset_s, cycle);
  if (t < 0) t += cycle;
  if (t < green_s) return LightState::kGreen;
  if (t < green_s + yellow_s) return LightState::kYellow;
  return LightState::kRed;
}

LightState RoadMap::light_of_lane(int lane, double time_s) const {
  const int signal = lanes[static_cast<size_t>(lane)].signal;
  return signal < 0 ? LightState::kUnknown : signals[static_cast<size_t>(signal)].state_at(time_s);
}

std::vector<int> RoadMap::lanes_near(const Vec2& p, double radius) const {
  std::vector<int> out;
  for (const Lane& lane : lanes)
    if (lane.centerline.distance_to(p) <= radius) out.push_back(lane.id);
  return out;
}

int RoadMap::match_lane(const Vec2& p, double heading) const {
  int best = -1;
  double best_distance = std::numeric_limits<double>::max();
  for (const Lane& lane : lanes) {
    double s = 0, lateral = 0;
    lane.centerline.project(p, s, lateral);
    if (std::abs(wrap_angle(lane.centerline.heading_at(s) - heading)) > M_PI / 6) continue;
    if (std::abs(lateral) < best_distance) {
      best_distance = std::abs(lateral);
      best = lane.id;
    }
  }
  return best;
}

void translate_map(RoadMap& map, const Vec2& offset) {
  for (Lane& lane : map.lanes) lane.centerline.translate(offset);
  for (Crosswalk& cw : map.crosswalks) {
    for (Vec2& p : cw.ring) p += offset;
    cw.walk_path.translate(offset);
  }
}

}  // namespace up::world
