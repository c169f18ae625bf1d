// GameFormer-Planner's route path planner (ref/gameformer_planner_loop.md §2) on our map and route:
// at each planning step, the lattice paths from the ego's rear axle along every route lane sequence
// (lane_sequences.h, lattice_paths.h), the cheapest by path_cost.h, smoothed (path_smoothing.h) and
// turned into the ReferencePath in the ego frame with its speed-limit and red-light columns. Stateless
// between steps; built once per scenario. When it cannot plan it says why (the planner falls back).
#pragma once

#include "core/simulation/planning_stack/path_cost.h"
#include "core/simulation/planning_stack/path_smoothing.h"
#include "core/simulation/planning_stack/reference_path.h"
#include "core/simulation/scenario/simulation_log.h"

#include <memory>
#include <vector>

namespace up::sim {

enum class PathFailure {
  kNone,
  kOffRoute,      // the rear axle is more than 5 m from every route lane
  kNoCandidate,   // no lane sequence gives a polyline of 3 points or more
  kNoFiniteCost,  // every lattice path's cost is NaN
  kSmoothing,     // the spline has fewer than 2 knots or repeated ones
};
const char* path_failure_name(PathFailure failure);

inline constexpr double kObstacleRadius = 30.0;                       // m from the ego's footprint
inline constexpr double kStaticSpeed = 0.01;                          // m/s: slower vehicles are static obstacles
inline constexpr double kDefaultSpeedLimit = 13.0;                    // m/s when the lane has none
inline constexpr double kMinSpeedLimit = 3.0, kMaxSpeedLimit = 15.0;  // m/s
inline constexpr double kCurveCurvature = 0.1;    // 1/m: from the first sharper sample on, v_max = 3 m/s
inline constexpr double kCurveSpeed = 3.0;        // m/s
inline constexpr size_t kMinRedLightPoints = 80;  // (Q) shorter red connectors are ignored
inline constexpr double kRedLightReach = 0.5;     // m from a red connector's points

struct RoutePath {
  std::unique_ptr<ReferencePath> reference;  // null when planning failed
  PathFailure failure = PathFailure::kNone;
  // What was chosen (global frame), for tests and pictures.
  std::vector<int> lanes;    // the winning lattice path's lane sequence
  std::vector<Vec2> points;  // the winning lattice path before smoothing
  PathCost cost;
  bool stay_in_lane = false;
  size_t smoothed_samples = 0;  // samples before padding to 1200
};

class RoutePathPlanner {
 public:
  // Keeps a reference to the scenario's map. Throws std::invalid_argument naming the scenario when
  // a route lane is not on the map.
  explicit RoutePathPlanner(const Scenario& scenario, const VehicleParameters& vehicle = {});

  RoutePath plan(const SimulationFrame& now) const;

  const RouteLanes& route() const { return route_; }

 private:
  PathObstacles obstacles(const SimulationFrame& now) const;
  bool stay_in_lane(const SimulationFrame& now, int starting_block) const;
  void fill_reference(const std::vector<PathSample>& samples, const SimulationFrame& now, int starting_block,
                      ReferencePath& reference) const;
  RouteLanes route_;
  VehicleParameters vehicle_;
};

}  // namespace up::sim
