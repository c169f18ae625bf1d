// Points onto the reference path (ref/gameformer_planner_loop.md §0 "Path (Frenet-like)", §3.1, §4 step 4):
// the nearest of the path's 1200 samples, as GF's brute-force scipy cdist + argmin finds it, with
// the FIRST minimum winning a tie; arc length s = 0.1 · index and the lateral offset
// l = ±(distance to that sample), positive to the left of the sample's heading.
//
// The search is exact but not brute force: the samples are grouped in blocks of 20 with their
// bounding boxes, and a block is skipped only when its box is strictly farther than the best
// sample found so far. The best is the smallest (squared distance, index) pair, so the order in
// which blocks are visited cannot change the answer, and a path that comes back near itself is
// handled like any other. About 10x fewer distances than brute force on a typical path.
#pragma once

#include "core/simulation/planning_stack/reference_path.h"

#include <array>

namespace up::sim {

struct FrenetPoint {
  int index = 0;   // nearest path sample
  double s = 0.0;  // m, 0.1 · index
  double l = 0.0;  // m, signed distance to the sample, left positive; 0 when the side test is 0
};

class PathProjector {
 public:
  // Keeps a reference to the path: it must outlive the projector.
  explicit PathProjector(const ReferencePath& path);

  // Index of the sample nearest to (x, y) in the ego frame. Squared distances in double, so the
  // argmin is cdist's except for two distances whose square roots round to the same double.
  int nearest_sample(double x, double y) const;

  // (x, y) in the ego frame -> (index, s, l). The sign of l is that of
  // (y − y_i)·cos θ_i − (x − x_i)·sin θ_i, as in GF `transform_to_Frenet`.
  FrenetPoint to_frenet(double x, double y) const;

  const ReferencePath& path() const { return path_; }

 private:
  static constexpr int kBlock = 20;
  static constexpr int kBlocks = kPathSamples / kBlock;
  struct Box {
    double min_x, max_x, min_y, max_y;
  };
  const ReferencePath& path_;
  std::array<double, kPathSamples> x_{}, y_{};
  std::array<Box, kBlocks> boxes_{};
};

}  // namespace up::sim
