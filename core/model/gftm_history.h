// The GFTM input of a nuPlan scene (ref/uniplanner.md §1): the (H-1, 5) history [x, y, ψ, v, ω] from
// ego_agent_past rows 1..H-1, v = hypot(vx, vy), ω = wrap(ψ_t − ψ_{t−1}) / 0.1 s.
//
//   ego_past (B, H, 7) -> history (B, H-1, 5)
// Data preparation: no gradient.
#pragma once

#include "core/tensor/tensor.h"

namespace up::model {

Tensor gftm_history_from_ego_past(const Tensor& ego_past, float dt = 0.1f);

}  // namespace up::model
