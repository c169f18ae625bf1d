// The synthetic map the closed-loop scenarios run on: a four-way signalised intersection of two
// roads with two lanes per direction (right-hand traffic). Each approach has an incoming and an
// outgoing arm; inside the junction, lane connectors go straight (both lanes), turn left (from the
// inner lane) and turn right (from the outer lane). East-west connectors share traffic light 0,
// north-south ones light 1. A crosswalk spans every incoming arm just before the junction.
#pragma once

#include "core/simulation/road_map.h"

namespace up::sim {

enum class Heading { east = 0, north = 1, west = 2, south = 3 };
enum class Turn { straight, left, right };

struct IntersectionSpec {
  double lane_width = 3.5;
  double junction_half_size = 16.0;  // the connectors live in [-h, h]^2
  double arm_length = 250.0;
  double speed_limit = 13.4;          // m/s on every lane
};

class IntersectionMap {
 public:
  explicit IntersectionMap(const IntersectionSpec& spec);

  const RoadMap& map() const { return map_; }
  const IntersectionSpec& spec() const { return spec_; }
  // Lane ids; lane_index 0 = inner (next to the centre line), 1 = outer.
  int incoming(Heading travel, int lane_index) const;
  int outgoing(Heading travel, int lane_index) const;
  int connector(Heading travel, int lane_index, Turn turn) const;  // throws when that turn does not exist
  // incoming -> connector -> outgoing.
  std::vector<int> route(Heading travel, int lane_index, Turn turn) const;
  Heading exit_heading(Heading travel, Turn turn) const;
  // Point on an incoming lane `distance` metres before the junction edge.
  Vec2 before_junction(Heading travel, int lane_index, double distance) const;

 private:
  IntersectionSpec spec_;
  RoadMap map_;
  int incoming_[4][2]{};
  int outgoing_[4][2]{};
  int connector_[4][2][3]{};  // -1 when absent
};

}  // namespace up::sim
