#include "core/simulation/planning_stack/lattice_paths.h"

#include <cmath>

namespace up::sim {
namespace {

constexpr double kControlOffset = 3.0;  // the control points sit |end - start| / 3 from the ends

}  // namespace

std::vector<int> lattice_target_indices(size_t points) {
  if (points > 81) return {20, 40, 60, 80};
  if (points > 61) return {20, 40, 60};
  if (points > 41) return {20, 40};
  if (points > 21) return {20};
  return {1};
}

std::vector<Vec2> bezier_connector(const Pose& start, Vec2 end, double end_heading, int samples) {
  const Vec2 p0 = start.position();
  const double reach = norm(end - p0) / kControlOffset;
  const Vec2 p1 = p0 + reach * Vec2{std::cos(start.heading), std::sin(start.heading)};
  const Vec2 p2 = end - reach * Vec2{std::cos(end_heading), std::sin(end_heading)};
  std::vector<Vec2> points;
  points.reserve(static_cast<size_t>(samples));
  for (int i = 0; i < samples; ++i) {
    const double t = samples == 1 ? 0.0 : static_cast<double>(i) / (samples - 1), m = 1.0 - t;
    points.push_back((m * m * m) * p0 + (3 * m * m * t) * p1 + (3 * m * t * t) * p2 + (t * t * t) * end);
  }
  return points;
}

std::vector<LatticePath> lattice_paths(const CandidatePolyline& candidate, int candidate_index, const Pose& rear_axle) {
  std::vector<LatticePath> paths;
  std::vector<Vec2> previous = candidate.points;  // overwritten by each new path (Q)
  for (int target : lattice_target_indices(candidate.points.size())) {
    const size_t t = static_cast<size_t>(target);
    LatticePath path{candidate_index, bezier_connector(rear_axle, candidate.points[t], candidate.headings[t], target)};
    if (t + 1 < previous.size())
      path.points.insert(path.points.end(), previous.begin() + static_cast<std::ptrdiff_t>(t + 1), previous.end());
    previous = path.points;
    paths.push_back(std::move(path));
  }
  return paths;
}

}  // namespace up::sim
