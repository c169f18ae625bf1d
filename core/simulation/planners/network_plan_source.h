// The UniPlanner network as a plan source: the simulator's frames → the GameFormer Scene through THE
// feature builder (ObservationBuilder), the network's inference forward (no S2D mask, no dropout;
// HFTDN fed by the dictionary retrieval when the network has HFTDN) → its plan and its decoded
// level's predictions. The network and the retriever are loaded by phases/ (closed_loop_learned_planner.h);
// this class only holds references, so one loaded network serves every scenario of a rank.
#pragma once

#include "core/dictionary/dictionary_retrieval.h"
#include "core/model/uniplanner_model.h"
#include "core/simulation/planners/plan_source.h"
#include "core/simulation/planners/planner_observation.h"

#include <optional>

namespace up::sim {

struct LearnedPlannerNetwork {
  const model::UniPlannerModel* model = nullptr;   // in inference mode
  const DictionaryRetriever* retriever = nullptr;  // required when model->config().use_hftdn
  RetrievalConfig retrieval;                       // top-K and α of the run
};

class NetworkPlanSource final : public PlanSource {
 public:
  // Throws std::invalid_argument when there is no network, or it has HFTDN but no retriever is given.
  explicit NetworkPlanSource(LearnedPlannerNetwork network);
  void initialize(const Scenario& scenario) override;
  SourcePlan plan(const PlannerInput& input) override;

 private:
  LearnedPlannerNetwork network_;
  VehicleParameters vehicle_;
  std::optional<ObservationBuilder> observations_;
  RetrievalResult retrieval_;  // HFTDN's candidates of the last step; its buffers are reused by every step
};

}  // namespace up::sim
