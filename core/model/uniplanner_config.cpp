#include "core/model/uniplanner_config.h"

#include <stdexcept>

namespace up::model {

int64_t UniPlannerConfig::encoder_tokens() const {
  return agents() + lanes * (lane_points / segment) + crosswalks * (crosswalk_points / segment) + (use_gftm ? 1 : 0);
}

void UniPlannerConfig::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("UniPlannerConfig: " + what); };
  if (d <= 0 || d % 4 != 0) fail("d must be a positive multiple of 4, got " + std::to_string(d));
  if (d % 2 != 0) fail("d must be even for the positional encoding");
  if (heads <= 0 || d % heads != 0)
    fail("heads must divide d, got heads=" + std::to_string(heads) + " d=" + std::to_string(d));
  if (predicted_neighbors > neighbors)
    fail("predicted_neighbors (" + std::to_string(predicted_neighbors) + ") > neighbors (" + std::to_string(neighbors) +
         ")");
  if (history < 2) fail("history must be at least 2 frames");
  if (segment <= 0) fail("segment must be positive");
  for (auto [name, points] : {std::pair{"lane_points", lane_points}, std::pair{"crosswalk_points", crosswalk_points},
                              std::pair{"route_points", route_points}})
    if (points <= 0 || points % segment != 0)
      fail(std::string(name) + " (" + std::to_string(points) + ") must be a multiple of segment (" +
           std::to_string(segment) + ")");
  if (groups <= 0 || candidates % groups != 0)
    fail("groups (" + std::to_string(groups) + ") must divide candidates (" + std::to_string(candidates) + ")");
  if (use_s2d && !use_gftm) fail("use_s2d needs use_gftm (S2D masks the GFTM prior)");
  if (modes <= 0 || future <= 0 || encoder_layers < 0 || decoder_levels < 0)
    fail("modes and future must be positive, layer counts non-negative");
}

UniPlannerConfig paper_config() { return UniPlannerConfig{}; }

UniPlannerConfig tiny_config() {
  UniPlannerConfig c;
  c.d = 8;
  c.heads = 2;
  c.ffn = 16;
  c.encoder_layers = 2;
  c.decoder_levels = 1;
  c.neighbors = 3;
  c.predicted_neighbors = 2;
  c.modes = 3;
  c.history = 6;
  c.future = 8;
  c.lanes = 3;
  c.lane_points = 20;
  c.crosswalks = 2;
  c.crosswalk_points = 10;
  c.route_lanes = 2;
  c.route_points = 20;
  c.segment = 10;
  c.candidates = 6;
  c.groups = 2;
  c.dropout = 0.0f;
  c.s2d_threshold = 0.5f;
  return c;
}

UniPlannerConfig config_preset(std::string_view name) {
  if (name == "paper") return paper_config();
  if (name == "tiny") return tiny_config();
  throw std::invalid_argument("unknown model config preset '" + std::string(name) + "' (known: paper, tiny)");
}

}  // namespace up::model
