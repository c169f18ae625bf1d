#include "core/model/gftm_history.h"

#include <cmath>

namespace up::model {

Tensor gftm_history_from_ego_past(const Tensor& ego_past, float dt) {
  check_shape(ego_past, {-1, -1, 7}, "gftm_history", "ego_agent_past");
  const int64_t B = ego_past.dim(0), H = ego_past.dim(1);
  Tensor history({B, H - 1, 5});
  for (int64_t b = 0; b < B; ++b) {
    for (int64_t t = 1; t < H; ++t) {
      const float* row = ego_past.data() + (b * H + t) * 7;
      const float previous_heading = row[2 - 7];
      const float dpsi = row[2] - previous_heading;
      float* out = history.data() + (b * (H - 1) + t - 1) * 5;
      out[0] = row[0];
      out[1] = row[1];
      out[2] = row[2];
      out[3] = std::hypot(row[3], row[4]);
      out[4] = std::atan2(std::sin(dpsi), std::cos(dpsi)) / dt;
    }
  }
  return history;
}

}  // namespace up::model
