// The learned UniPlanner planner in the closed loop. At each step the simulator's frames become the
// GameFormer Scene through THE feature builder (ObservationBuilder), the network runs its
// inference-mode forward (no S2D mask, no dropout; HFTDN fed by the dictionary retrieval when the
// network has HFTDN), and its (80, 3) plan — rear-axle poses at now + 0.1 .. 8.0 s in the ego frame
// of now (rear axle, x forward) — is turned into the simulator's world frame, with now's pose first.
// The network and the retriever are loaded by phases/ (closed_loop_learned_planner.h); this class
// only holds references, so one loaded network serves every scenario of a rank.
#pragma once

#include "core/dictionary/dictionary_retrieval.h"
#include "core/model/uniplanner_model.h"
#include "core/simulation/planners/planner.h"
#include "core/simulation/planners/planner_observation.h"

#include <optional>

namespace up::sim {

struct LearnedPlannerNetwork {
  const model::UniPlannerModel* model = nullptr;     // in inference mode
  const DictionaryRetriever* retriever = nullptr;    // required when model->config().use_hftdn
  RetrievalConfig retrieval;                          // top-K and α of the run
};

class LearnedPlanner final : public Planner {
 public:
  // Throws std::invalid_argument when the network has HFTDN but no retriever is given.
  explicit LearnedPlanner(LearnedPlannerNetwork network);
  std::string name() const override { return "uniplanner"; }
  void initialize(const Scenario& scenario) override;
  PlannedTrajectory plan(const PlannerInput& input) override;

 private:
  LearnedPlannerNetwork network_;
  VehicleParameters vehicle_;
  std::optional<ObservationBuilder> observations_;
  RetrievalResult retrieval_;  // HFTDN's candidates of the last step; its buffers are reused by every step
};

// The plan (F, 3) in the frame of `now` (rear axle at the origin, x forward) as world poses,
// `now` first: (F + 1,) poses 0.1 s apart.
PlannedTrajectory plan_in_world_frame(const Tensor& plan, const Pose& now);

}  // namespace up::sim
