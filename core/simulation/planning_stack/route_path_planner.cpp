#include "core/simulation/planning_stack/route_path_planner.h"

#include "core/geometry/angle.h"
#include "core/simulation/planning_stack/lattice_paths.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace up::sim {
namespace {

constexpr double kStayInLaneSpeed = 3.0;  // m/s
constexpr size_t kStayInLaneEdges = 4;    // starting blocks with this many lanes

// Global → ego frame of the rear axle `origin` (§0 Frames).
Vec2 to_ego(Vec2 p, const Pose& origin) {
  const double c = std::cos(origin.heading), s = std::sin(origin.heading);
  const Vec2 d = p - origin.position();
  return {c * d.x + s * d.y, -s * d.x + c * d.y};
}

// Sets the red-light column of the first n rows within kRedLightReach of any of the connector's
// points (global frame), looking only at rows inside the points' bounds grown by the reach.
void mark_red_light(const std::vector<Vec2>& connector, const Pose& origin, size_t n, ReferencePath& reference) {
  std::vector<Vec2> points;
  Vec2 low{1e300, 1e300}, high{-1e300, -1e300};
  for (const Vec2& q : connector) {
    const Vec2 e = to_ego(q, origin);
    points.push_back(e);
    low = {std::min(low.x, e.x - kRedLightReach), std::min(low.y, e.y - kRedLightReach)};
    high = {std::max(high.x, e.x + kRedLightReach), std::max(high.y, e.y + kRedLightReach)};
  }
  auto& m = reference.samples;
  for (size_t i = 0; i < n; ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    const double x = m(r, static_cast<int>(PathColumn::kX)), y = m(r, static_cast<int>(PathColumn::kY));
    if (x < low.x || y < low.y || x > high.x || y > high.y) continue;
    for (const Vec2& e : points)
      if ((x - e.x) * (x - e.x) + (y - e.y) * (y - e.y) <= kRedLightReach * kRedLightReach) {
        m(r, static_cast<int>(PathColumn::kRedLight)) = 1.0f;
        break;
      }
  }
}

double speed_limit_of(const RouteLane& lane) {
  const double v = lane.speed_limit > 0.0 ? lane.speed_limit : kDefaultSpeedLimit;
  return std::clamp(v, kMinSpeedLimit, kMaxSpeedLimit);
}

}  // namespace

const char* path_failure_name(PathFailure failure) {
  switch (failure) {
    case PathFailure::kNone: return "none";
    case PathFailure::kOffRoute: return "off_route";
    case PathFailure::kNoCandidate: return "no_candidate";
    case PathFailure::kNoFiniteCost: return "no_finite_cost";
    case PathFailure::kSmoothing: return "smoothing";
  }
  return "unknown";
}

RoutePathPlanner::RoutePathPlanner(const Scenario& scenario, const VehicleParameters& vehicle)
    : route_([&] {
        try {
          return RouteLanes(scenario.map, scenario.route_lanes);
        } catch (const std::exception& e) {
          throw std::invalid_argument("scenario " + scenario.name + ": route_lanes: " + e.what());
        }
      }()),
      vehicle_(vehicle) {}

PathObstacles RoutePathPlanner::obstacles(const SimulationFrame& now) const {
  const OrientedBox ego = ego_box(now.ego.rear_axle, vehicle_);
  PathObstacles out;
  for (const ObservedAgent& agent : now.agents) {
    if (agent.type == AgentType::kPedestrian || agent.type == AgentType::kBicycle) continue;
    if (box_distance(ego, agent.box) > kObstacleRadius) continue;
    const bool moving = agent.type == AgentType::kVehicle && agent.speed() >= kStaticSpeed;
    (moving ? out.moving_vehicles : out.static_boxes).push_back(agent.box);
  }
  return out;
}

bool RoutePathPlanner::stay_in_lane(const SimulationFrame& now, int starting_block) const {
  if (!now.lights.empty()) return true;  // (Q) any light of the map, whatever its state or place
  return route_.blocks()[static_cast<size_t>(starting_block)].size() >= kStayInLaneEdges &&
         now.ego.velocity <= kStayInLaneSpeed;
}

RoutePath RoutePathPlanner::plan(const SimulationFrame& now) const {
  RoutePath result;
  const Pose& rear_axle = now.ego.rear_axle;
  const std::optional<StartingBlock> start = find_starting_block(route_, rear_axle.position());
  if (!start) {
    result.failure = PathFailure::kOffRoute;
    return result;
  }
  std::vector<std::vector<int>> sequences;
  for (int seed : seed_lanes(route_, start->block, rear_axle.position()))
    for (std::vector<int>& s : lane_sequences(route_, seed)) sequences.push_back(std::move(s));
  const std::vector<CandidatePolyline> candidates = candidate_polylines(route_, sequences, rear_axle.position());
  if (candidates.empty()) {
    result.failure = PathFailure::kNoCandidate;
    return result;
  }
  const PathObstacles obstacles_now = obstacles(now);
  PathCostContext context{&route_, &obstacles_now, stay_in_lane(now, start->block), 0.0};
  for (const CandidatePolyline& c : candidates) context.longest_length = std::max(context.longest_length, c.length);
  result.stay_in_lane = context.stay_in_lane;
  bool chosen = false;
  double best = 0.0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const CandidatePolyline& c = candidates[i];
    for (LatticePath& path : lattice_paths(c, static_cast<int>(i), rear_axle)) {
      const PathCost cost = path_cost(path.points, c.lanes, c.distance, c.length, context);
      const double total = cost.total();
      if (!(chosen ? total < best : !std::isnan(total))) continue;  // strictly lower wins; NaN never
      chosen = true;
      best = total;
      result.cost = cost;
      result.lanes = c.lanes;
      result.points = std::move(path.points);
    }
  }
  if (!chosen) {
    result.failure = PathFailure::kNoFiniteCost;
    return result;
  }
  const std::optional<std::vector<PathSample>> samples = smooth_path(result.points, kPathSamples);
  if (!samples) {
    result.failure = PathFailure::kSmoothing;
    return result;
  }
  result.smoothed_samples = samples->size();
  result.reference = std::make_unique<ReferencePath>();
  fill_reference(*samples, now, start->block, *result.reference);
  return result;
}

void RoutePathPlanner::fill_reference(const std::vector<PathSample>& samples, const SimulationFrame& now,
                                      int starting_block, ReferencePath& reference) const {
  const Pose& origin = now.ego.rear_axle;
  const size_t n = samples.size();
  auto& m = reference.samples;
  const double limit = speed_limit_of(route_.lane(route_.blocks()[static_cast<size_t>(starting_block)].front()));
  size_t first_curve = 0;  // numpy.argmax of |κ| > 0.1: 0 when none (and when the first sample is)
  for (size_t i = 0; i < n; ++i)
    if (std::abs(samples[i].curvature) > kCurveCurvature) {
      first_curve = i;
      break;
    }
  for (size_t i = 0; i < n; ++i) {
    const Vec2 p = to_ego({samples[i].x, samples[i].y}, origin);
    const auto r = static_cast<Eigen::Index>(i);
    m(r, static_cast<int>(PathColumn::kX)) = static_cast<float>(p.x);
    m(r, static_cast<int>(PathColumn::kY)) = static_cast<float>(p.y);
    m(r, static_cast<int>(PathColumn::kHeading)) = static_cast<float>(wrap_angle(samples[i].heading - origin.heading));
    m(r, static_cast<int>(PathColumn::kCurvature)) = static_cast<float>(samples[i].curvature);
    m(r, static_cast<int>(PathColumn::kSpeedLimit)) =
        static_cast<float>(first_curve > 0 && i >= first_curve ? kCurveSpeed : limit);
    m(r, static_cast<int>(PathColumn::kRedLight)) = 0.0f;
  }
  for (const std::vector<int>& block : route_.blocks())
    for (int id : block) {
      const RouteLane& lane = route_.lane(id);
      if (lane.traffic_light < 0 || lane.traffic_light >= static_cast<int>(now.lights.size())) continue;
      if (now.lights[static_cast<size_t>(lane.traffic_light)] != TrafficLight::kRed) continue;
      if (lane.baseline.size() < kMinRedLightPoints) continue;
      mark_red_light(lane.baseline, origin, n, reference);
    }
  const auto last = static_cast<Eigen::Index>(n) - 1;
  for (Eigen::Index r = last + 1; r < kPathSamples; ++r) m.row(r) = m.row(last);
}

}  // namespace up::sim
