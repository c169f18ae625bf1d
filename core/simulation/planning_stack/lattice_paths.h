// GameFormer-Planner's lattice (ref/gameformer_planner_loop.md §2.5): from each candidate polyline,
// up to four paths that leave the ego's rear-axle pose on a cubic Bézier curve and join the
// polyline 20, 40, 60 or 80 points (5-20 m) ahead, then follow it. Global frame.
#pragma once

#include "core/simulation/planning_stack/lane_sequences.h"

#include <vector>

namespace up::sim {

struct LatticePath {
  int candidate = 0;         // index of the candidate polyline it joins
  std::vector<Vec2> points;  // the Bézier points, then the polyline's tail
};

// {20, 40, 60, 80} cut to the candidate's point count M (M > 81 all four ... M > 21 {20}, else {1}).
std::vector<int> lattice_target_indices(size_t points);

// `samples` points of the cubic Bézier from `start` to (end, end_heading), both ends included;
// the inner control points lie a third of the chord along each heading. samples = 1: the start.
std::vector<Vec2> bezier_connector(const Pose& start, Vec2 end, double end_heading, int samples);

// The candidate's lattice paths, one per target index. Keeps GameFormer-Planner's quirk (Q): each
// path is built from the previous one, so path j's tail starts j points later than its target's.
std::vector<LatticePath> lattice_paths(const CandidatePolyline& candidate, int candidate_index, const Pose& rear_axle);

}  // namespace up::sim
