#include "core/simulation/scenario_catalog.h"

#include "core/random.h"
#include "core/simulation/intersection_map.h"
#include "core/simulation/traffic_world.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <stdexcept>

namespace up::sim {
namespace {

constexpr int kFrames = 251;  // 2 s history + 15 s simulated + 8 s so the last plan is full
constexpr double kDt = 0.1;

// Traffic lights (frames, 2): east-west green during [ew_green_from, ew_green_until), north-south
// green exactly when east-west is red.
std::vector<std::vector<TrafficLight>> light_schedule(double ew_green_from, double ew_green_until) {
  std::vector<std::vector<TrafficLight>> lights(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    const double t = f * kDt;
    const bool ew_green = t >= ew_green_from && t < ew_green_until;
    lights[static_cast<size_t>(f)] = {ew_green ? TrafficLight::green : TrafficLight::red,
                                      ew_green ? TrafficLight::red : TrafficLight::green};
  }
  return lights;
}

struct Builder {
  Rng rng;
  IntersectionMap world;
  WorldSpec spec;

  Builder(const std::string& type, uint64_t seed, double speed_limit = 13.4)
      : rng(seed, 17), world(IntersectionSpec{3.5, 16.0, 250.0, speed_limit}) {
    spec.scenario.type = type;
    spec.scenario.seed = seed;
    spec.scenario.map = world.map();
    spec.num_frames = kFrames;
    set_lights(0.0, 1e9);
  }
  void set_lights(double green_from, double green_until) { spec.scenario.traffic_lights = light_schedule(green_from, green_until); }

  // A vehicle on lanes `route`, `distance` m before the junction on its incoming lane (negative = inside/after).
  VehicleActor& vehicle(Heading travel, int lane, Turn turn, double distance, double speed, double target) {
    const std::vector<int> route = world.route(travel, lane, turn);
    spec.vehicles.push_back(actor_on_lanes(world.map(), route, world.before_junction(travel, lane, distance), speed));
    spec.vehicles.back().idm.target_velocity = target;
    return spec.vehicles.back();
  }
  // The ego: actor 0, and the route.
  VehicleActor& ego(Heading travel, int lane, Turn turn, double distance, double speed, double target) {
    if (!spec.vehicles.empty()) throw std::logic_error("the ego must be the first vehicle");
    VehicleActor& e = vehicle(travel, lane, turn, distance, speed, target);
    spec.scenario.route_lanes = world.route(travel, lane, turn);
    return e;
  }
  double uniform(double low, double high) { return rng.uniform(static_cast<float>(low), static_cast<float>(high)); }
};

using TypeBuilder = std::function<void(Builder&)>;

void starting_left_turn(Builder& b) {
  b.set_lights(b.uniform(2.5, 4.0), 1e9);
  b.ego(Heading::east, 0, Turn::left, b.uniform(1.0, 4.0), 0.0, 8.0);
  b.vehicle(Heading::west, 1, Turn::straight, b.uniform(60.0, 90.0), 6.0, 10.0);  // oncoming, outer lane
  b.vehicle(Heading::north, 0, Turn::straight, b.uniform(3.0, 8.0), 0.0, 10.0);   // cross traffic, held by red
}

void starting_right_turn(Builder& b) {
  b.ego(Heading::east, 1, Turn::right, b.uniform(3.0, 10.0), b.uniform(0.0, 2.0), 4.0);
  b.vehicle(Heading::east, 0, Turn::straight, b.uniform(-5.0, 15.0), 6.0, 10.0);
}

void starting_straight_traffic_light_intersection_traversal(Builder& b) {
  b.set_lights(b.uniform(3.0, 6.0), 1e9);
  const double gap = b.uniform(2.0, 10.0);
  b.ego(Heading::east, 0, Turn::straight, gap + 9.0, 0.0, 11.0);
  b.vehicle(Heading::east, 0, Turn::straight, 2.0, 0.0, 11.0);  // first in the queue
  b.vehicle(Heading::north, 1, Turn::straight, b.uniform(-10.0, 10.0), 8.0, 10.0);
}

void stopping_with_lead(Builder& b) {
  b.set_lights(0.0, b.uniform(2.5, 4.0));
  const double ego_distance = b.uniform(45.0, 60.0);
  b.ego(Heading::east, 0, Turn::straight, ego_distance, 9.0, 11.0);
  b.vehicle(Heading::east, 0, Turn::straight, ego_distance - b.uniform(18.0, 26.0), 9.0, 11.0);
}

void high_lateral_acceleration(Builder& b) {
  const bool left = b.rng.uniform() < 0.5;
  // Lateral acceleration v^2 / R near 3 m/s^2: left turns have R ~ 18 m, right turns R ~ 11 m.
  b.ego(Heading::east, left ? 0 : 1, left ? Turn::left : Turn::right, b.uniform(25.0, 40.0), left ? 7.0 : 5.0,
        left ? b.uniform(6.0, 6.8) : b.uniform(4.3, 4.8));
  b.vehicle(Heading::west, 1, Turn::straight, b.uniform(80.0, 120.0), 8.0, 10.0);
}

void high_magnitude_speed(Builder& b) {
  const double speed = b.uniform(17.0, 19.5);
  b.ego(Heading::east, 0, Turn::straight, 230.0, speed, speed);
  b.vehicle(Heading::east, 1, Turn::straight, 230.0 - b.uniform(20.0, 40.0), speed - 2.0, speed - 2.0);
  b.vehicle(Heading::west, 0, Turn::straight, b.uniform(0.0, 100.0), speed, speed);
}

void low_magnitude_speed(Builder& b) {
  const double slow = b.uniform(1.5, 3.0);
  const double ego_distance = b.uniform(60.0, 90.0);
  b.ego(Heading::east, 0, Turn::straight, ego_distance, slow, 11.0);
  b.vehicle(Heading::east, 0, Turn::straight, ego_distance - b.uniform(8.0, 12.0), slow, slow);
}

void waiting_for_pedestrian_to_cross(Builder& b) {
  b.ego(Heading::east, 0, Turn::straight, b.uniform(35.0, 45.0), 7.0, 9.0);
  const double x = -(b.world.spec().junction_half_size + 2.5);  // on the crosswalk
  b.spec.pedestrians.push_back({{x, -9.0}, {x, 9.0}, b.uniform(1.0, 1.4), b.uniform(1.5, 3.0)});
}

void behind_long_vehicle(Builder& b) {
  const double ego_distance = b.uniform(80.0, 110.0), speed = b.uniform(6.0, 9.0);
  b.ego(Heading::east, 0, Turn::straight, ego_distance, speed, 11.0);
  VehicleActor& truck = b.vehicle(Heading::east, 0, Turn::straight, ego_distance - b.uniform(18.0, 25.0), speed, speed);
  truck.length = 12.0;
  truck.width = 2.6;
}

void stationary_in_traffic(Builder& b) {
  b.set_lights(b.uniform(12.0, 14.0), 1e9);
  const double spacing = 7.0;
  b.ego(Heading::east, 0, Turn::straight, 2.5 + 3 * spacing, 0.0, 10.0);
  for (int k = 0; k < 3; ++k) b.vehicle(Heading::east, 0, Turn::straight, 2.5 + k * spacing, 0.0, 10.0);
  b.vehicle(Heading::east, 1, Turn::straight, 2.5, 0.0, 10.0);
  b.vehicle(Heading::north, 0, Turn::straight, b.uniform(20.0, 40.0), 8.0, 10.0);
  b.vehicle(Heading::south, 0, Turn::straight, b.uniform(20.0, 40.0), 8.0, 10.0);
}

void near_multiple_vehicles(Builder& b) {
  const double ego_distance = b.uniform(90.0, 120.0), speed = b.uniform(6.0, 8.0);
  b.ego(Heading::east, 0, Turn::straight, ego_distance, speed, 10.0);
  b.vehicle(Heading::east, 0, Turn::straight, ego_distance - b.uniform(14.0, 20.0), speed, speed);
  for (double offset : {-12.0, -2.0, 9.0, 20.0})
    b.vehicle(Heading::east, 1, Turn::straight, ego_distance + offset + b.uniform(-1.0, 1.0), speed, speed);
  for (double offset : {-30.0, 0.0, 30.0}) b.vehicle(Heading::west, 0, Turn::straight, 100.0 + offset, speed, speed);
}

void changing_lane(Builder& b) {
  const double start = b.uniform(120.0, 140.0), speed = b.uniform(7.0, 9.0);
  VehicleActor& e = b.ego(Heading::east, 0, Turn::straight, start, speed, 10.0);
  // The ego drives from the outer lane into the inner one over 40 m (a smoothstep in lateral offset).
  const double change_at = -(b.world.spec().junction_half_size + start) + b.uniform(10.0, 25.0);
  std::vector<Vec2> points;
  const double end = b.world.spec().junction_half_size + b.world.spec().arm_length;
  for (double x = -end; x <= end; x += 2.0) {
    const double w = std::clamp((x - change_at) / 40.0, 0.0, 1.0);
    points.push_back({x, -5.25 + (3.5 * (3 * w * w - 2 * w * w * w))});
  }
  e.path = Polyline(std::move(points));
  e.s = e.path.project(b.world.before_junction(Heading::east, 1, start)).s;
  b.vehicle(Heading::east, 1, Turn::straight, start - b.uniform(25.0, 35.0), speed - 3.0, speed - 3.0);
  b.vehicle(Heading::east, 0, Turn::straight, start + b.uniform(15.0, 25.0), speed, speed);
}

void following_lane_with_lead(Builder& b) {
  const double ego_distance = b.uniform(100.0, 130.0), speed = b.uniform(8.0, 11.0);
  b.ego(Heading::east, 0, Turn::straight, ego_distance, speed, 12.0);
  b.vehicle(Heading::east, 0, Turn::straight, ego_distance - b.uniform(15.0, 25.0), speed, speed);
  b.vehicle(Heading::west, 0, Turn::straight, b.uniform(40.0, 80.0), speed, speed);
}

const std::map<std::string, TypeBuilder>& builders() {
  static const std::map<std::string, TypeBuilder> table{
      {"starting_left_turn", starting_left_turn},
      {"starting_right_turn", starting_right_turn},
      {"starting_straight_traffic_light_intersection_traversal", starting_straight_traffic_light_intersection_traversal},
      {"stopping_with_lead", stopping_with_lead},
      {"high_lateral_acceleration", high_lateral_acceleration},
      {"high_magnitude_speed", high_magnitude_speed},
      {"low_magnitude_speed", low_magnitude_speed},
      {"waiting_for_pedestrian_to_cross", waiting_for_pedestrian_to_cross},
      {"behind_long_vehicle", behind_long_vehicle},
      {"stationary_in_traffic", stationary_in_traffic},
      {"near_multiple_vehicles", near_multiple_vehicles},
      {"changing_lane", changing_lane},
      {"following_lane_with_lead", following_lane_with_lead},
  };
  return table;
}

}  // namespace

const std::vector<std::string>& scenario_types() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [name, builder] : builders()) n.push_back(name);
    return n;
  }();
  return names;
}

Scenario make_scenario(const std::string& type, uint64_t seed) {
  const auto it = builders().find(type);
  if (it == builders().end()) throw std::invalid_argument("unknown scenario type '" + type + "'");
  Builder builder(type, seed, type == "high_magnitude_speed" ? 22.0 : 13.4);
  it->second(builder);
  builder.spec.scenario.name = scenario_name(type, seed);
  return simulate_world(std::move(builder.spec));
}

std::string scenario_name(const std::string& type, uint64_t seed) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(seed));
  return type + "_" + hex;
}

uint64_t sample_seed(uint64_t split_seed, size_t type_index, int index) {
  return splitmix64(split_seed ^ splitmix64(type_index * 1000003u + static_cast<uint64_t>(index)));
}

}  // namespace up::sim
