// A chain of lanes joined into one path, remembering where each lane starts, so a follower at arc
// length s knows its lane (for the speed limit and traffic lights).
#pragma once

#include "core/simulation/scenario/road_map.h"

#include <vector>

namespace up::sim {

class LanePath {
 public:
  LanePath(const RoadMap& map, std::vector<int> lanes);  // lanes must be non-empty

  const Polyline& path() const { return path_; }
  const std::vector<int>& lanes() const { return lanes_; }
  double lane_start(size_t index) const { return starts_[index]; }
  size_t lane_index_at(double s) const;  // index into lanes() of the lane holding arc length s

 private:
  std::vector<int> lanes_;
  std::vector<double> starts_;  // (lanes,) arc length where each lane begins
  Polyline path_;
};

}  // namespace up::sim
