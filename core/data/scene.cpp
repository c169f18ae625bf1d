#include "core/data/scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace up {

const std::vector<SceneTensorField>& scene_tensor_fields() {
  static const std::vector<SceneTensorField> fields = {
      {"ego_agent_past", {kScenePastFrames, kEgoPastFeatures}, &Scene::ego_agent_past, &SceneBatch::ego_agent_past},
      {"ego_agent_future", {kSceneFutureSteps, kPoseFeatures}, &Scene::ego_agent_future, &SceneBatch::ego_agent_future},
      {"neighbor_agents_past",
       {kSceneNeighbors, kScenePastFrames, kNeighborFeatures},
       &Scene::neighbor_agents_past,
       &SceneBatch::neighbor_agents_past},
      {"neighbor_agents_future",
       {kSceneNeighbors, kSceneFutureSteps, kPoseFeatures},
       &Scene::neighbor_agents_future,
       &SceneBatch::neighbor_agents_future},
      {"lanes", {kSceneLanes, kLanePoints, kLaneFeatures}, &Scene::lanes, &SceneBatch::lanes},
      {"crosswalks", {kSceneCrosswalks, kCrosswalkPoints, kPoseFeatures}, &Scene::crosswalks, &SceneBatch::crosswalks},
      {"route_lanes", {kSceneRouteLanes, kRoutePoints, kPoseFeatures}, &Scene::route_lanes, &SceneBatch::route_lanes},
  };
  return fields;
}

Scene Scene::zeros() {
  Scene scene;
  for (const SceneTensorField& f : scene_tensor_fields()) scene.*f.in_scene = Tensor(f.sample_shape);
  return scene;
}

namespace {
Shape batched(int64_t batch, const Shape& sample_shape) {
  Shape shape{batch};
  shape.insert(shape.end(), sample_shape.begin(), sample_shape.end());
  return shape;
}
}  // namespace

SceneBatch SceneBatch::zeros(int64_t batch) {
  SceneBatch out;
  for (const SceneTensorField& f : scene_tensor_fields()) out.*f.in_batch = Tensor(batched(batch, f.sample_shape));
  return out;
}

void validate_scene(const Scene& scene, std::string_view where) {
  for (const SceneTensorField& f : scene_tensor_fields()) {
    const Tensor& t = scene.*f.in_scene;
    const std::string prefix = std::string(where) + ": " + std::string(f.key);
    if (t.shape() != f.sample_shape)
      throw std::invalid_argument(prefix + ": expected shape " + shape_string(f.sample_shape) + ", got " +
                                  shape_string(t.shape()));
    const float* data = t.data();
    const float* bad = std::find_if(data, data + t.numel(), [](float v) { return !std::isfinite(v); });
    if (bad != data + t.numel())
      throw std::invalid_argument(prefix + ": non-finite value at flat index " + std::to_string(bad - data));
  }
}

void copy_scene_into_batch(const Scene& scene, int64_t b, SceneBatch& batch) {
  if (b < 0 || b >= batch.size())
    throw std::out_of_range("copy_scene_into_batch: row " + std::to_string(b) + " of a batch of " +
                            std::to_string(batch.size()));
  for (const SceneTensorField& f : scene_tensor_fields()) {
    const Tensor& src = scene.*f.in_scene;
    Tensor& dst = batch.*f.in_batch;
    std::copy(src.data(), src.data() + src.numel(), dst.data() + b * src.numel());
  }
}

SceneBatch stack_scenes(std::span<const Scene> scenes) {
  SceneBatch batch = SceneBatch::zeros(static_cast<int64_t>(scenes.size()));
  for (size_t i = 0; i < scenes.size(); ++i) {
    validate_scene(scenes[i], "stack_scenes: scene " + std::to_string(i));
    copy_scene_into_batch(scenes[i], static_cast<int64_t>(i), batch);
  }
  return batch;
}

Scene scene_from_batch(const SceneBatch& batch, int64_t b) {
  if (b < 0 || b >= batch.size())
    throw std::out_of_range("scene_from_batch: row " + std::to_string(b) + " of a batch of " +
                            std::to_string(batch.size()));
  Scene scene = Scene::zeros();
  for (const SceneTensorField& f : scene_tensor_fields()) {
    Tensor& dst = scene.*f.in_scene;
    const Tensor& src = batch.*f.in_batch;
    std::copy(src.data() + b * dst.numel(), src.data() + (b + 1) * dst.numel(), dst.data());
  }
  return scene;
}

}  // namespace up
