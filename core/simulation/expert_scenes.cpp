#include "core/simulation/expert_scenes.h"

#include "core/simulation/planners/planner_observation.h"
#include "core/simulation/simulator.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace up::sim {

std::vector<int> expert_scene_frames(const Scenario& scenario, int samples) {
  if (samples < 1)
    throw std::invalid_argument("expert scenes: samples per scenario must be >= 1, got " + std::to_string(samples));
  const int first = scenario.start_frame();
  const int last = std::min(scenario.end_frame(), scenario.num_frames() - 1 - kSceneFutureSteps);
  if (last < first)
    throw std::invalid_argument("scenario " + scenario.name + ": " + std::to_string(scenario.num_frames()) +
                                " log frames, a scene at t0 = " + std::to_string(first) + " needs " +
                                std::to_string(first + kSceneFutureSteps + 1));
  std::vector<int> frames;
  for (int i = 0; i < samples; ++i) frames.push_back(samples == 1 ? first : first + (last - first) * i / (samples - 1));
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

std::vector<Scene> expert_scenes(const Scenario& scenario, int samples) {
  validate_scenario(scenario);
  const std::vector<int> frames = expert_scene_frames(scenario, samples);
  std::vector<SimulationFrame> log;  // (num_frames,) every logged frame
  for (int f = 0; f < scenario.num_frames(); ++f) log.push_back(logged_frame(scenario, f));
  ObservationBuilder observations(scenario);
  std::vector<Scene> scenes;
  for (int frame : frames) {
    const std::vector<SimulationFrame> history(log.begin(), log.begin() + frame + 1);
    const std::span<const SimulationFrame> future(log.data() + frame + 1, kSceneFutureSteps);
    Scene scene = observations.build(PlannerInput{scenario, frame, history}, future);
    scene.token = scenario.name + "_f" + std::to_string(frame);
    scenes.push_back(std::move(scene));
  }
  return scenes;
}

}  // namespace up::sim
