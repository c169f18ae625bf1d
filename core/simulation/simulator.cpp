#include "core/simulation/simulator.h"

#include "core/simulation/agents/idm_agents.h"

#include <optional>

namespace up::sim {

AgentMode parse_agent_mode(const std::string& text) {
  if (text == "non-reactive") return AgentMode::kNonReactive;
  if (text == "reactive") return AgentMode::kReactive;
  throw std::invalid_argument("--agents must be non-reactive or reactive, got '" + text + "'");
}

const char* agent_mode_name(AgentMode mode) { return mode == AgentMode::kReactive ? "reactive" : "non-reactive"; }

namespace {

std::vector<ObservedAgent> logged_agents(const Scenario& scenario, int frame) {
  std::vector<ObservedAgent> agents;
  for (const AgentTrack& track : scenario.agents) {
    const AgentState& s = track.states[static_cast<size_t>(frame)];
    if (s.present) agents.push_back({track.id, track.type, s.box, s.velocity});
  }
  return agents;
}

std::vector<TrafficLight> lights_at(const Scenario& scenario, int frame) {
  return scenario.traffic_lights.empty() ? std::vector<TrafficLight>{}
                                         : scenario.traffic_lights[static_cast<size_t>(frame)];
}

}  // namespace

SimulationFrame logged_frame(const Scenario& scenario, int frame) {
  return {scenario.expert[static_cast<size_t>(frame)], logged_agents(scenario, frame), lights_at(scenario, frame)};
}

SimulationLog simulate_scenario(const Scenario& scenario, Planner& planner, const SimulationConfig& config) {
  validate_scenario(scenario);
  const int start = scenario.start_frame();
  std::vector<SimulationFrame> history;
  for (int f = 0; f <= start; ++f) history.push_back(logged_frame(scenario, f));

  std::optional<IdmAgents> idm_agents;
  if (config.agents == AgentMode::kReactive) idm_agents.emplace(scenario, history.back().ego);

  SimulationLog log;
  log.scenario = scenario.name;
  log.planner = planner.name();
  const auto fail = [&](int step, const std::string& why) {
    throw ScenarioError("scenario " + scenario.name + ", step " + std::to_string(step) + ", planner " + planner.name() +
                        ": " + why);
  };
  try {
    planner.initialize(scenario);
  } catch (const std::exception& e) {
    fail(0, std::string("initialize failed: ") + e.what());
  }
  for (int step = 0; step < scenario.simulation_steps; ++step) {
    const int frame = start + step;
    PlannedTrajectory plan;
    try {
      plan = planner.plan(PlannerInput{scenario, frame, history});
      validate_plan(plan, config.min_plan_duration);
    } catch (const std::exception& e) {
      fail(step, e.what());
    }
    const EgoState& ego = history.back().ego;
    SimulationFrame next;
    next.ego = advance_ego(ego, plan, scenario.dt, config.vehicle, config.controller);
    if (idm_agents) {
      idm_agents->step(ego, config.vehicle, frame + 1);
      next.agents = idm_agents->observe();
    } else {
      next.agents = logged_agents(scenario, frame + 1);
    }
    next.lights = lights_at(scenario, frame + 1);
    if (config.keep_plans) log.plans.push_back(std::move(plan));
    history.push_back(std::move(next));
  }
  log.frames.assign(history.begin() + start, history.end());
  return log;
}

}  // namespace up::sim
