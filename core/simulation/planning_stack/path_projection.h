// Points onto the reference path (gameformer_planner_loop.md §0 "Path (Frenet-like)", §3.1, §4 step 4):
// the nearest of the path's 1200 samples, found by brute force over every row (GF uses
// scipy cdist + argmin), with the FIRST minimum winning a tie; arc length s = 0.1 · index and the
// lateral offset l = ±(distance to that sample), positive to the left of the sample's heading.
// The path is not searched locally: it may come back near itself, and the first minimum must win.
#pragma once

#include "core/simulation/planning_stack/reference_path.h"

namespace up::sim {

struct FrenetPoint {
  int index = 0;    // nearest path sample
  double s = 0.0;   // m, 0.1 · index
  double l = 0.0;   // m, signed distance to the sample, left positive; 0 when the side test is 0
};

// Index of the sample nearest to (x, y) in the ego frame. Squared distances in double, so the
// argmin is cdist's except for two distances whose square roots round to the same double.
int nearest_path_sample(const ReferencePath& path, double x, double y);

// (x, y) in the ego frame -> (index, s, l). The sign of l is that of
// (y − y_i)·cos θ_i − (x − x_i)·sin θ_i, as in GF `transform_to_Frenet`.
FrenetPoint to_frenet(const ReferencePath& path, double x, double y);

}  // namespace up::sim
