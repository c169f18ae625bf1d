// Loading the learned planner for closed-loop runs from any checkpoint the trainer writes
// (RUN_DIR/final.ckpt, RUN_DIR/checkpoints/<phase>-final.ckpt or a step checkpoint). The network's
// sizes and ablation switches come from the configuration stored in the checkpoint; the phase
// decides whether HFTDN runs:
//   main   the phase II network (HFTDN not trained yet, so not run)
//   hftdn  the whole network, HFTDN fed by the run's dictionary
//   gftm   refused (a GFTM pre-training checkpoint holds no planner)
// The dictionary is `dictionary_path` when given, else RUN_DIR/dictionary.bin of the run the
// checkpoint sits in (next to final.ckpt, or one level above checkpoints/).
#pragma once

#include "core/dictionary/dictionary_retrieval.h"
#include "core/model/uniplanner_model.h"
#include "core/simulation/planners/learned_planner.h"
#include "core/simulation/planners/stack_planner.h"
#include "phases/run_config.h"

#include <memory>
#include <optional>
#include <string>

namespace up::phases {

// "uniplanner": the network with GameFormer-Planner's planning stack; "uniplanner_raw": its bare plan.
enum class LearnedPlannerKind { kStack, kRaw };
// The kind of a --planner name; nullopt when it names no learned planner.
std::optional<LearnedPlannerKind> learned_planner_kind(const std::string& name);
const char* learned_planner_name(LearnedPlannerKind kind);

class LoadedLearnedPlanner {
 public:
  // Throws std::runtime_error naming the checkpoint (or dictionary) file and what is wrong.
  explicit LoadedLearnedPlanner(const std::string& checkpoint_path, const std::string& dictionary_path = "");

  const RunConfig& run_config() const { return config_; }
  const model::UniPlannerModel& model() const { return *model_; }
  std::unique_ptr<sim::Planner> make_planner(LearnedPlannerKind kind) const;

 private:
  RunConfig config_;
  std::unique_ptr<model::UniPlannerModel> model_;
  std::unique_ptr<DictionaryRetriever> retriever_;
};

}  // namespace up::phases
