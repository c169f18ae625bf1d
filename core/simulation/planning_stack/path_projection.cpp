#include "core/simulation/planning_stack/path_projection.h"

#include <algorithm>
#include <cmath>

namespace up::sim {

static_assert(kPathSamples % 20 == 0, "the path's blocks must tile it");

PathProjector::PathProjector(const ReferencePath& path) : path_(path) {
  for (int i = 0; i < kPathSamples; ++i) {
    x_[i] = path.samples(i, static_cast<int>(PathColumn::kX));
    y_[i] = path.samples(i, static_cast<int>(PathColumn::kY));
  }
  for (int b = 0; b < kBlocks; ++b) {
    const auto xs = x_.begin() + b * kBlock, ys = y_.begin() + b * kBlock;
    const auto [min_x, max_x] = std::minmax_element(xs, xs + kBlock);
    const auto [min_y, max_y] = std::minmax_element(ys, ys + kBlock);
    boxes_[b] = {*min_x, *max_x, *min_y, *max_y};
  }
}

int PathProjector::nearest_sample(double x, double y) const {
  // A lower bound on the squared distance to any sample of a block: rounding is monotonic, so
  // it never exceeds a sample's computed squared distance.
  const auto box_bound = [&](const Box& box) {
    const double dx = x < box.min_x ? box.min_x - x : (x > box.max_x ? x - box.max_x : 0.0);
    const double dy = y < box.min_y ? box.min_y - y : (y > box.max_y ? y - box.max_y : 0.0);
    return dx * dx + dy * dy;
  };
  double best_squared = INFINITY;
  int best = 0;
  const auto scan = [&](int block) {
    for (int i = block * kBlock; i < (block + 1) * kBlock; ++i) {
      const double dx = x - x_[i], dy = y - y_[i];
      const double squared = dx * dx + dy * dy;
      if (squared < best_squared || (squared == best_squared && i < best)) {
        best_squared = squared;
        best = i;
      }
    }
  };
  // Start from the block with the nearest box, so most others are skipped.
  std::array<double, kBlocks> bounds;
  for (int b = 0; b < kBlocks; ++b) bounds[b] = box_bound(boxes_[b]);
  const int first = static_cast<int>(std::min_element(bounds.begin(), bounds.end()) - bounds.begin());
  scan(first);
  for (int b = 0; b < kBlocks; ++b)
    if (b != first && !(bounds[b] > best_squared)) scan(b);
  return best;
}

FrenetPoint PathProjector::to_frenet(double x, double y) const {
  FrenetPoint point;
  point.index = nearest_sample(x, y);
  point.s = kPathSpacing * point.index;
  const double dx = x - x_[point.index], dy = y - y_[point.index];
  const double heading = path_.samples(point.index, static_cast<int>(PathColumn::kHeading));
  const double side = dy * std::cos(heading) - dx * std::sin(heading);
  const double sign = side > 0.0 ? 1.0 : (side < 0.0 ? -1.0 : 0.0);
  point.l = sign * std::sqrt(dx * dx + dy * dy);
  return point;
}

}  // namespace up::sim
