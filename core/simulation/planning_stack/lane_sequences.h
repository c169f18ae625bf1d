// From the ego's position to the candidate polylines of GameFormer-Planner's path planner
// (ref/gameformer_planner_loop.md §2.1-2.4): the starting roadblock, the seed lanes near the ego,
// every route-only lane sequence reaching about 120 m, and each sequence as one polyline trimmed
// at the point nearest the ego. All in the global frame.
#pragma once

#include "core/simulation/planning_stack/route_lanes.h"

#include <optional>
#include <vector>

namespace up::sim {

inline constexpr double kMaxStartDistance = 5.0;     // m from the rear axle to the nearest route lane
inline constexpr double kSeedDistance = 4.0;         // m: lanes this close to the rear axle seed the search
inline constexpr double kSearchDepth = 120.0;        // m (MAX_LEN)
inline constexpr double kMinCandidateLength = 24.0;  // m: 0.2 · MAX_LEN

struct StartingBlock {
  int block = 0;          // index into RouteLanes::blocks()
  double distance = 0.0;  // m from the rear axle to its nearest lane strip
};

// The route block holding the lane nearest the rear axle; blocks are visited in route order and
// the first that contains the point wins (§2.1). nullopt when every lane is more than 5 m away.
std::optional<StartingBlock> find_starting_block(const RouteLanes& route, Vec2 rear_axle);

// The block's lanes within 4 m of the rear axle, or the single closest one when none is (§2.2).
std::vector<int> seed_lanes(const RouteLanes& route, int block, Vec2 rear_axle);

// Every lane sequence from `seed` through successors on the route, each reaching `depth` metres
// past the seed's end (0.25 m per baseline point, the seed itself not counted) or a dead end (§2.3).
std::vector<std::vector<int>> lane_sequences(const RouteLanes& route, int seed, double depth = kSearchDepth);

struct CandidatePolyline {
  std::vector<int> lanes;        // the lane sequence
  std::vector<Vec2> points;      // (M,) from the point nearest the ego onwards
  std::vector<double> headings;  // (M,) direction to the next point, the last repeats the previous
  double distance = 0.0;         // m from the rear axle to its nearest point (the "lane" cost)
  double length = 0.0;           // 0.25 m · M (a point count, as GameFormer-Planner measures it)
};

// The sequences as polylines (§2.4): joined, near-duplicate points dropped, trimmed, at least 3
// points; those at least min(24 m, the longest) long, nearest first (a stable sort).
std::vector<CandidatePolyline> candidate_polylines(const RouteLanes& route,
                                                   const std::vector<std::vector<int>>& sequences, Vec2 rear_axle);

}  // namespace up::sim
