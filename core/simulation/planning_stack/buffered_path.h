// A path's swept corridor as GameFormer-Planner tests it: the polyline buffered by a half-width
// with square caps (shapely's buffer(w/2, cap_style=square), round joins), and the three tests
// its cost terms make on it (ref/gameformer_planner_loop.md §2.8): does it intersect a box, does it
// cross a line, how far is it from a box. The corridor is the union of the capsules of the
// segments (every point within the half-width of the polyline) and of one square cap at each end;
// the cap contains the capsule's half disc there, so the union is exactly the square-capped buffer.
#pragma once

#include "core/simulation/scenario/geometry.h"

#include <cstddef>
#include <vector>

namespace up::sim {

class BufferedPath {
 public:
  // points: at least 2, consecutive points distinct.
  BufferedPath(std::vector<Vec2> points, double half_width);

  bool intersects(const OrientedBox& box) const;
  bool intersects_line(const std::vector<Vec2>& line) const;  // a polyline (lane boundary)
  double distance(const OrientedBox& box) const;              // 0 when they intersect

 private:
  struct Chunk {                 // a run of consecutive segments and its bounding box grown by the half-width
    size_t first = 0, last = 0;  // segments [first, last)
    Vec2 low, high;
  };
  struct Cap {  // a square cap and its axis-aligned bounds
    OrientedBox box;
    Vec2 low, high;
  };
  double segment_box_distance(size_t segment, const OrientedBox& box) const;
  bool segment_hits_cap(Vec2 a, Vec2 b, const Cap& cap) const;
  std::vector<Vec2> points_;
  double half_width_;
  Cap start_cap_, end_cap_;
  Vec2 low_, high_;  // bounds of the whole corridor
  std::vector<Chunk> chunks_;
};

}  // namespace up::sim
