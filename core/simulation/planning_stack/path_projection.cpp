#include "core/simulation/planning_stack/path_projection.h"

#include <cmath>

namespace up::sim {

int nearest_path_sample(const ReferencePath& path, double x, double y) {
  int best = 0;
  double best_squared = INFINITY;
  for (int i = 0; i < kPathSamples; ++i) {
    const double dx = x - path.samples(i, static_cast<int>(PathColumn::kX));
    const double dy = y - path.samples(i, static_cast<int>(PathColumn::kY));
    const double squared = dx * dx + dy * dy;
    if (squared < best_squared) {  // strict: the first minimum wins
      best_squared = squared;
      best = i;
    }
  }
  return best;
}

FrenetPoint to_frenet(const ReferencePath& path, double x, double y) {
  FrenetPoint point;
  point.index = nearest_path_sample(path, x, y);
  point.s = kPathSpacing * point.index;
  const double dx = x - path.samples(point.index, static_cast<int>(PathColumn::kX));
  const double dy = y - path.samples(point.index, static_cast<int>(PathColumn::kY));
  const double heading = path.samples(point.index, static_cast<int>(PathColumn::kHeading));
  const double side = dy * std::cos(heading) - dx * std::sin(heading);
  const double sign = side > 0.0 ? 1.0 : (side < 0.0 ? -1.0 : 0.0);
  point.l = sign * std::sqrt(dx * dx + dy * dy);
  return point;
}

}  // namespace up::sim
