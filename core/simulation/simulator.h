// The closed-loop simulation of one scenario: at every 0.1 s step the planner gets the frames so
// far and returns a plan; the two-stage controller moves the ego; the agents are log-replayed
// (non-reactive) or IDM-driven (reactive).
#pragma once

#include "core/simulation/agents/two_stage_controller.h"
#include "core/simulation/planners/planner.h"

#include <stdexcept>
#include <string>

namespace up::sim {

enum class AgentMode { kNonReactive, kReactive };
AgentMode parse_agent_mode(const std::string& text);  // "non-reactive" | "reactive"
const char* agent_mode_name(AgentMode mode);

struct SimulationConfig {
  AgentMode agents = AgentMode::kNonReactive;
  double min_plan_duration = 8.0;  // s a plan must cover
  bool keep_plans = false;         // store every plan in the log (for --render)
  VehicleParameters vehicle{};
  ControllerConfig controller{};
};

// A planner failure inside one scenario: the message names the scenario, the step and the cause.
struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The logged frame `frame` of the scenario: the expert ego, the agents present, the lights.
SimulationFrame logged_frame(const Scenario& scenario, int frame);

// Throws ScenarioError when the planner throws or returns an invalid plan.
SimulationLog simulate_scenario(const Scenario& scenario, Planner& planner, const SimulationConfig& config);

}  // namespace up::sim
