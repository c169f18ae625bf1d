// Training scenes from closed-loop scenarios: at a few logged times of a scenario, the Scene the
// learned planner would be given there (ObservationBuilder, i.e. data's build_scene — the one code
// path of the simulator) with the logged 8 s future as the label: the expert ego's future and the
// neighbours' logged futures. A network trained on these has seen the simulator's map and traffic.
#pragma once

#include "core/data/scene.h"
#include "core/simulation/scenario/scenario.h"

#include <vector>

namespace up::sim {

// The `samples` frames at which scenes are taken: evenly spaced from t0 (start_frame) to the last
// frame that still has 8 s of log after it (or end_frame, whichever is earlier), both included.
// Throws std::invalid_argument if samples < 1 or the log is shorter than t0 + 8 s.
std::vector<int> expert_scene_frames(const Scenario& scenario, int samples);

// One Scene per frame of expert_scene_frames; token = "<scenario name>_f<frame>".
std::vector<Scene> expert_scenes(const Scenario& scenario, int samples);

}  // namespace up::sim
