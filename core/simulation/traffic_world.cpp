#include "core/simulation/traffic_world.h"

#include "core/simulation/lane_path.h"
#include "core/simulation/path_lead.h"

#include <algorithm>
#include <cmath>

namespace up::sim {
namespace {

AgentState pedestrian_state(const PedestrianActor& p, double time) {
  const Vec2 d = p.to - p.from;
  const double length = norm(d), heading = std::atan2(d.y, d.x);
  const double walked = std::clamp((time - p.start_time) * p.speed, 0.0, length);
  const bool walking = walked > 0.0 && walked < length;
  const Vec2 at = p.from + (walked / length) * d;
  return {{{at.x, at.y, heading}, 0.6, 0.6}, walking ? (p.speed / length) * d : Vec2{}, true};
}

AgentState vehicle_state(const VehicleActor& v) {
  const Pose p = v.path.pose_at(v.s);
  return {{p, v.length, v.width}, {v.velocity * std::cos(p.heading), v.velocity * std::sin(p.heading)}, true};
}

}  // namespace

VehicleActor actor_on_lanes(const RoadMap& map, const std::vector<int>& lanes, Vec2 start, double velocity) {
  const LanePath lane_path(map, lanes);
  VehicleActor actor;
  actor.path = lane_path.path();
  actor.lanes = lanes;
  for (size_t k = 0; k < lanes.size(); ++k) {
    const int light = map.lane(lanes[k]).traffic_light;
    if (light >= 0) actor.stop_lines.push_back({lane_path.lane_start(k), light});
  }
  actor.s = actor.path.project(start).s;
  actor.velocity = velocity;
  return actor;
}

Scenario simulate_world(WorldSpec spec, const VehicleParameters& ego_vehicle) {
  Scenario scenario = std::move(spec.scenario);
  const double dt = scenario.dt;
  const int frames = spec.num_frames;
  std::vector<VehicleActor>& vehicles = spec.vehicles;
  vehicles[0].length = ego_vehicle.length();
  vehicles[0].width = ego_vehicle.width;
  // log[i][f]: vehicle i at frame f.
  std::vector<std::vector<AgentState>> log(vehicles.size(), std::vector<AgentState>(static_cast<size_t>(frames)));
  std::vector<std::vector<double>> accel(vehicles.size(), std::vector<double>(static_cast<size_t>(frames), 0.0));
  for (int f = 0; f < frames; ++f) {
    const double time = f * dt;
    std::vector<PathObstacle> obstacles;
    for (size_t i = 0; i < vehicles.size(); ++i) {
      log[i][static_cast<size_t>(f)] = vehicle_state(vehicles[i]);
      obstacles.push_back({log[i][static_cast<size_t>(f)].box, log[i][static_cast<size_t>(f)].velocity, static_cast<int>(i)});
    }
    for (const PedestrianActor& p : spec.pedestrians) {
      const AgentState s = pedestrian_state(p, time);
      obstacles.push_back({s.box, s.velocity, -1, AgentType::pedestrian});
    }
    for (const OrientedBox& box : spec.static_objects) obstacles.push_back({box, {}, -1, AgentType::static_object});
    for (size_t i = 0; i < vehicles.size(); ++i) {
      const VehicleActor& v = vehicles[i];
      std::vector<PathObstacle> relevant;
      for (const PathObstacle& o : obstacles)
        if (o.id != static_cast<int>(i)) relevant.push_back(o);
      for (const auto& [s, light] : v.stop_lines)
        if (scenario.traffic_lights[static_cast<size_t>(f)][static_cast<size_t>(light)] == TrafficLight::red)
          relevant.push_back({stop_line_box(v.path, s, 3.0), {}, -2});
      if (v.hold_s && time < v.hold_until) relevant.push_back({stop_line_box(v.path, *v.hold_s, 3.0), {}, -3});
      const Corridor corridor{&v.path, v.s + 0.5 * v.length, 0.5 * v.width, 50.0};
      const Lead lead = find_lead(corridor, relevant);
      const double gap = lead.found ? lead.gap : v.path.length() - corridor.front_s;
      accel[i][static_cast<size_t>(f)] = idm_acceleration(v.velocity, gap, lead.found ? lead.velocity : 0.0, v.idm);
    }
    for (size_t i = 0; i < vehicles.size(); ++i) {
      VehicleActor& v = vehicles[i];
      v.s += dt * v.velocity;
      v.velocity = std::max(0.0, v.velocity + dt * accel[i][static_cast<size_t>(f)]);
    }
  }
  // The expert: rear-axle states with speed, acceleration, yaw rate and steering angle.
  scenario.expert.resize(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    const OrientedBox& box = log[0][static_cast<size_t>(f)].box;
    EgoState& e = scenario.expert[static_cast<size_t>(f)];
    e.rear_axle = rear_axle_pose(box.center, ego_vehicle);
    e.velocity = norm(log[0][static_cast<size_t>(f)].velocity);
    e.acceleration = accel[0][static_cast<size_t>(f)];
    const int next = std::min(f + 1, frames - 1), prev = next - 1;
    e.yaw_rate = wrap_angle(log[0][static_cast<size_t>(next)].box.center.heading -
                            log[0][static_cast<size_t>(prev)].box.center.heading) / dt;
    e.steering_angle = e.velocity > 0.1 ? std::atan(ego_vehicle.wheel_base * e.yaw_rate / e.velocity) : 0.0;
  }
  scenario.agents.clear();
  for (size_t i = 1; i < vehicles.size(); ++i)
    scenario.agents.push_back({static_cast<int>(i), AgentType::vehicle, std::move(log[i]), vehicles[i].lanes});
  int id = static_cast<int>(vehicles.size());
  for (const PedestrianActor& p : spec.pedestrians) {
    AgentTrack track{id++, AgentType::pedestrian, {}, {}};
    for (int f = 0; f < frames; ++f) track.states.push_back(pedestrian_state(p, f * dt));
    scenario.agents.push_back(std::move(track));
  }
  for (const OrientedBox& box : spec.static_objects)
    scenario.agents.push_back({id++, AgentType::static_object, std::vector<AgentState>(static_cast<size_t>(frames), {box, {}, true}), {}});
  validate_scenario(scenario);
  return scenario;
}

}  // namespace up::sim
