// A picture of one closed-loop run as a self-contained SVG string (the caller writes the file):
// lanes and crosswalks, the expert's path (dashed), every agent's box at t0 and its trail, the
// ego's executed path with its box every second, and the plans it returned at every second, as in
// the paper's Figures 9-10. Two runs of one scenario can be overlaid in one picture.
#pragma once

#include "core/simulation/scenario/simulation_log.h"

#include <string>
#include <vector>

namespace up::sim {

struct RenderedRun {
  const SimulationLog* log = nullptr;
  std::string colour = "#d62728";
  std::string label;
};

std::string render_svg(const Scenario& scenario, const std::vector<RenderedRun>& runs,
                       const VehicleParameters& vehicle = {});

}  // namespace up::sim
