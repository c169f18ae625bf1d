// The ego's trajectory pair of a nuPlan scene (ref/uniplanner.md §1, [choice]): history = rows 1..20 of
// ego_agent_past as (x, y, ψ, v = hypot(vx, vy), ω = wrap(ψ_k − ψ_{k−1}) / 0.1 s), future =
// ego_agent_future. The scene is already in the ego frame at t0, so no transform is needed.
#pragma once

#include "core/data/scene.h"
#include "core/data/trajectory_pair.h"

namespace up {

TrajectoryPair ego_pair_from_scene(const Scene& scene);

}  // namespace up
