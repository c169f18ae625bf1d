#include "core/simulation/planning_stack/lane_sequences.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace up::sim {
namespace {

constexpr double kDuplicateDistance = 0.1;  // m: check_path drops a point this close to its predecessor

// §2.4 steps 1-2: the lanes' baselines joined; point i is dropped when it lies within 0.1 m of
// point i - 1 of the joined list (the dropped one included, as check_path compares originals).
std::vector<Vec2> joined_baselines(const RouteLanes& route, const std::vector<int>& lanes) {
  std::vector<Vec2> all;
  for (int id : lanes) {
    const std::vector<Vec2>& b = route.lane(id).baseline;
    all.insert(all.end(), b.begin(), b.end());
  }
  std::vector<Vec2> kept;
  for (size_t i = 0; i < all.size(); ++i)
    if (i == 0 || norm(all[i] - all[i - 1]) >= kDuplicateDistance) kept.push_back(all[i]);
  return kept;
}

std::vector<double> segment_headings(const std::vector<Vec2>& points) {
  std::vector<double> headings(points.size());
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const Vec2 d = points[i + 1] - points[i];
    headings[i] = std::atan2(d.y, d.x);
  }
  if (points.size() >= 2) headings.back() = headings[points.size() - 2];
  return headings;
}

}  // namespace

std::optional<StartingBlock> find_starting_block(const RouteLanes& route, Vec2 rear_axle) {
  std::optional<StartingBlock> best;
  for (size_t b = 0; b < route.blocks().size(); ++b) {
    for (int id : route.blocks()[b]) {
      const double d = route.distance_to_lane(rear_axle, id);
      if (!best || d < best->distance) best = StartingBlock{static_cast<int>(b), d};
    }
    if (best && std::abs(best->distance) <= 1e-8) break;  // np.isclose(min, 0)
  }
  if (!best || best->distance > kMaxStartDistance) return std::nullopt;
  return best;
}

std::vector<int> seed_lanes(const RouteLanes& route, int block, Vec2 rear_axle) {
  std::vector<int> seeds;
  int closest = -1;
  double closest_distance = std::numeric_limits<double>::infinity();
  for (int id : route.blocks()[static_cast<size_t>(block)]) {
    const double d = route.distance_to_lane(rear_axle, id);
    if (d < kSeedDistance) seeds.push_back(id);
    if (d < closest_distance) {
      closest_distance = d;
      closest = id;
    }
  }
  if (seeds.empty() && closest >= 0) seeds.push_back(closest);
  return seeds;
}

std::vector<std::vector<int>> lane_sequences(const RouteLanes& route, int seed, double depth) {
  if (depth <= 0.0) return {{seed}};
  std::vector<std::vector<int>> sequences;
  for (int child : route.lane(seed).successors) {
    if (!route.on_route(child)) continue;
    const double child_length = kBaselineSpacing * static_cast<double>(route.lane(child).baseline.size());
    for (std::vector<int>& tail : lane_sequences(route, child, depth - child_length)) {
      tail.insert(tail.begin(), seed);
      sequences.push_back(std::move(tail));
    }
  }
  if (sequences.empty()) sequences.push_back({seed});
  return sequences;
}

std::vector<CandidatePolyline> candidate_polylines(const RouteLanes& route,
                                                   const std::vector<std::vector<int>>& sequences, Vec2 rear_axle) {
  std::vector<CandidatePolyline> candidates;
  for (const std::vector<int>& lanes : sequences) {
    std::vector<Vec2> points = joined_baselines(route, lanes);
    size_t nearest = 0;
    double nearest_distance = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < points.size(); ++i) {
      const double d = norm(points[i] - rear_axle);
      if (d < nearest_distance) {
        nearest_distance = d;
        nearest = i;
      }
    }
    points.erase(points.begin(), points.begin() + static_cast<std::ptrdiff_t>(nearest));
    if (points.size() < 3) continue;
    CandidatePolyline c;
    c.lanes = lanes;
    c.headings = segment_headings(points);
    c.distance = nearest_distance;
    c.length = kBaselineSpacing * static_cast<double>(points.size());
    c.points = std::move(points);
    candidates.push_back(std::move(c));
  }
  if (candidates.empty()) return candidates;
  double longest = 0.0;
  for (const CandidatePolyline& c : candidates) longest = std::max(longest, c.length);
  const double min_length = std::min(kMinCandidateLength, longest);
  std::erase_if(candidates, [&](const CandidatePolyline& c) { return c.length < min_length; });
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const CandidatePolyline& a, const CandidatePolyline& b) { return a.distance < b.distance; });
  return candidates;
}

}  // namespace up::sim
