#include "core/simulation/planning_stack/path_cost.h"

#include "core/simulation/planning_stack/buffered_path.h"
#include "core/simulation/planning_stack/reference_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace up::sim {
namespace {

constexpr size_t kNearPoints = 100;       // Q100: about 25 m
constexpr size_t kTargetPoints = 50;      // Q50
constexpr double kLengthTolerance = 5.0;  // m between the path's and the longest candidate's length
constexpr double kClearance = 5.0;        // m from the first 50 points to every moving vehicle
constexpr double kStayInLaneFactor = 5.0;

std::vector<Vec2> first(const std::vector<Vec2>& points, size_t n) {
  return {points.begin(), points.begin() + static_cast<std::ptrdiff_t>(std::min(n, points.size()))};
}

// numpy.gradient of one coordinate, unit spacing: (n,) for n >= 2.
std::vector<double> gradient(const std::vector<double>& v) {
  const size_t n = v.size();
  std::vector<double> g(n);
  g[0] = v[1] - v[0];
  g[n - 1] = v[n - 1] - v[n - 2];
  for (size_t i = 1; i + 1 < n; ++i) g[i] = 0.5 * (v[i + 1] - v[i - 1]);
  return g;
}

bool out_of_bounds(const BufferedPath& near, const std::vector<int>& lanes, const RouteLanes& route) {
  for (int id : lanes) {
    const RouteLane& lane = route.lane(id);
    if (!lane.has_left_neighbor && near.intersects_line(lane.left_boundary)) return true;
    if (!lane.has_right_neighbor && near.intersects_line(lane.right_boundary)) return true;
  }
  return false;
}

}  // namespace

double PathCost::total() const {
  return PathCostWeights::kObstacle * obstacle + PathCostWeights::kOutOfBounds * out_of_bounds +
         PathCostWeights::kLane * lane + PathCostWeights::kCurvature * curvature + PathCostWeights::kTarget * target;
}

double max_curvature(const std::vector<Vec2>& points) {
  if (points.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> x, y;
  for (const Vec2& p : points) {
    x.push_back(p.x);
    y.push_back(p.y);
  }
  const std::vector<double> dx = gradient(x), dy = gradient(y), ddx = gradient(dx), ddy = gradient(dy);
  double best = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < points.size(); ++i) {
    const double k = std::abs(dx[i] * ddy[i] - ddx[i] * dy[i]) / std::pow(dx[i] * dx[i] + dy[i] * dy[i], 1.5);
    if (std::isnan(k)) return k;  // numpy's max propagates NaN
    best = std::max(best, k);
  }
  return best;
}

PathCost path_cost(const std::vector<Vec2>& points, const std::vector<int>& lanes, double distance, double length,
                   const PathCostContext& context) {
  const double half_width = 0.5 * kEgoWidth;
  const std::vector<Vec2> near_points = first(points, kNearPoints);
  PathCost cost;
  cost.curvature = max_curvature(near_points);
  if (std::isnan(cost.curvature)) return cost;  // repeated points: a NaN total, never chosen
  const BufferedPath near(near_points, half_width);
  const BufferedPath target_part(first(points, kTargetPoints), half_width);
  cost.lane = context.stay_in_lane ? kStayInLaneFactor * distance : distance;
  bool clear = true;
  for (const OrientedBox& box : context.obstacles->moving_vehicles)
    if (target_part.distance(box) < kClearance) clear = false;
  cost.target = std::abs(length - context.longest_length) <= kLengthTolerance && clear ? 1.0 : 0.0;
  cost.obstacle = std::any_of(context.obstacles->static_boxes.begin(), context.obstacles->static_boxes.end(),
                              [&](const OrientedBox& box) { return near.intersects(box); })
                      ? 1.0
                      : 0.0;
  cost.out_of_bounds = out_of_bounds(near, lanes, *context.route) ? 1.0 : 0.0;
  return cost;
}

}  // namespace up::sim
