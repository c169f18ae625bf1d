// One primary-dataset sample in GameFormer-Planner's preprocessed form (ref/gameformer.md §1.2), and a
// batch of them as stacked tensors.
//
// Every coordinate is in the ego frame at t0: origin at the ego rear axle, x forward, y left,
// headings relative to the ego heading. Rows in time run oldest → newest; row 20 of a past is t0.
//
//   key                      per-sample shape  columns
//   ego_agent_past           (21, 7)           x, y, heading, vx, vy, ax, ay   (v, a in the ego's own
//                                              body frame per frame: longitudinal, lateral)
//   ego_agent_future         (80, 3)           x, y, heading                   (t0+1 .. t0+80)
//   neighbor_agents_past     (20, 21, 11)      x, y, heading, vx, vy, yaw_rate, length, width,
//                                              is_vehicle, is_pedestrian, is_bicycle (box centres,
//                                              velocities rotated into the ego frame); empty slot = 0
//   neighbor_agents_future   (20, 80, 3)       x, y, heading; a missing frame is all zero
//   lanes                    (40, 50, 7)       x, y, heading, tl_green, tl_yellow, tl_red, tl_unknown
//   crosswalks               (5, 30, 3)        x, y, heading (polygon exterior ring)
//   route_lanes              (10, 50, 3)       x, y, heading
//
// The .npz also carries map_name and token (strings). A SceneBatch has the same keys with a
// leading batch axis B. scene_tensor_fields() lists the keys once, so readers, writers, stacking
// and validation all loop over one table instead of repeating seven names.
#pragma once

#include "core/tensor/tensor.h"

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace up {

inline constexpr int kScenePastFrames = 21;   // 20 past + t0, 10 Hz
inline constexpr int kEgoPastFeatures = 7;    // x, y, heading, vx, vy, ax, ay
inline constexpr int kSceneFutureSteps = 80;  // 8 s at 10 Hz
inline constexpr int kPoseFeatures = 3;       // x, y, heading
inline constexpr int kSceneNeighbors = 20;    // encoded neighbours (10 closest are supervised)
inline constexpr int kNeighborFeatures = 11;
inline constexpr int kSceneLanes = 40;
inline constexpr int kLanePoints = 50;
inline constexpr int kLaneFeatures = 7;
inline constexpr int kSceneCrosswalks = 5;
inline constexpr int kCrosswalkPoints = 30;
inline constexpr int kSceneRouteLanes = 10;
inline constexpr int kRoutePoints = 50;

// Column indices of the per-point and per-agent features, named once.
namespace ego_col {
enum : int { kX, kY, kHeading, kVx, kVy, kAx, kAy };
}
namespace neighbor_col {
enum : int { kX, kY, kHeading, kVx, kVy, kYawRate, kLength, kWidth, kIsVehicle, kIsPedestrian, kIsBicycle };
}
namespace lane_col {
enum : int { kX, kY, kHeading, kGreen, kYellow, kRed, kUnknown };
}

struct Scene {
  std::string map_name;           // e.g. "synthetic_town_3"
  std::string token;              // unique sample id (16 hex characters in nuPlan)
  Tensor ego_agent_past;          // (21, 7)
  Tensor ego_agent_future;        // (80, 3)
  Tensor neighbor_agents_past;    // (20, 21, 11)
  Tensor neighbor_agents_future;  // (20, 80, 3)
  Tensor lanes;                   // (40, 50, 7)
  Tensor crosswalks;              // (5, 30, 3)
  Tensor route_lanes;             // (10, 50, 3)

  static Scene zeros();  // every tensor allocated at its shape and zero-filled
};

struct SceneBatch {
  Tensor ego_agent_past;          // (B, 21, 7)
  Tensor ego_agent_future;        // (B, 80, 3)
  Tensor neighbor_agents_past;    // (B, 20, 21, 11)
  Tensor neighbor_agents_future;  // (B, 20, 80, 3)
  Tensor lanes;                   // (B, 40, 50, 7)
  Tensor crosswalks;              // (B, 5, 30, 3)
  Tensor route_lanes;             // (B, 10, 50, 3)

  int64_t size() const { return ego_agent_past.empty() ? 0 : ego_agent_past.dim(0); }
  static SceneBatch zeros(int64_t batch);
};

// The table of tensor keys: npz name, per-sample shape, and where the tensor lives in a Scene and
// in a SceneBatch.
struct SceneTensorField {
  std::string_view key;
  Shape sample_shape;
  Tensor Scene::*in_scene;
  Tensor SceneBatch::*in_batch;
};
const std::vector<SceneTensorField>& scene_tensor_fields();

// Throws std::invalid_argument "<where>: <key>: expected shape .., got .." or
// "<where>: <key>: non-finite value at flat index i".
void validate_scene(const Scene& scene, std::string_view where);

// Stacks samples into a batch; every scene must be valid (validate_scene naming its index).
SceneBatch stack_scenes(std::span<const Scene> scenes);
// Writes one (valid) scene into row b of an allocated batch; the inverse is scene_from_batch.
void copy_scene_into_batch(const Scene& scene, int64_t b, SceneBatch& batch);
Scene scene_from_batch(const SceneBatch& batch, int64_t b);

}  // namespace up
