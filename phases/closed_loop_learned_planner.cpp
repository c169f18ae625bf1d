#include "phases/closed_loop_learned_planner.h"

#include "phases/phase_runner.h"
#include "phases/run_directory.h"
#include "phases/uniplanner_pipeline.h"
#include "storage/checkpoint.h"
#include "storage/dictionary_file.h"

#include <filesystem>

namespace up::phases {

LoadedLearnedPlanner::LoadedLearnedPlanner(const std::string& checkpoint_path, const std::string& dictionary_path) {
  if (!std::filesystem::is_regular_file(checkpoint_path))
    throw std::runtime_error(checkpoint_path + ": no such checkpoint file (--checkpoint)");
  const storage::CheckpointState state = storage::read_checkpoint(checkpoint_path);
  const Phase phase = phase_from_name(state.phase, checkpoint_path);
  if (phase == Phase::kGftm)
    throw std::runtime_error(checkpoint_path + ": a '" + state.phase +
                             "' checkpoint holds no planner; pass a main or hftdn checkpoint (or RUN_DIR/final.ckpt)");
  try {
    config_ = run_config_from_canonical_text(state.config_text, checkpoint_path);
  } catch (const std::invalid_argument& e) {  // the stored text is the file's content: bad input
    throw std::runtime_error(e.what());
  }
  model::UniPlannerConfig network = network_config(config_);
  network.use_hftdn = network.use_hftdn && phase == Phase::kHftdn;
  model_ = std::make_unique<model::UniPlannerModel>(network, config_.seed);
  model_->set_mode(model::Mode::kInference);
  storage::restore_parameters(model_->parameters(), state.parameters, checkpoint_path, false);
  if (!network.use_hftdn) return;
  const std::string path =
      dictionary_path.empty() ? RunDirectory::dictionary_next_to(checkpoint_path) : dictionary_path;
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error(checkpoint_path + ": the network has HFTDN but its dictionary " + path +
                             " does not exist (pass --dictionary)");
  retriever_ = std::make_unique<DictionaryRetriever>(storage::read_dictionary_file(path));
}

std::optional<LearnedPlannerKind> learned_planner_kind(const std::string& name) {
  if (name == "uniplanner") return LearnedPlannerKind::kStack;
  if (name == "uniplanner_raw") return LearnedPlannerKind::kRaw;
  return std::nullopt;
}

const char* learned_planner_name(LearnedPlannerKind kind) {
  return kind == LearnedPlannerKind::kStack ? "uniplanner" : "uniplanner_raw";
}

std::unique_ptr<sim::Planner> LoadedLearnedPlanner::make_planner(LearnedPlannerKind kind) const {
  const sim::LearnedPlannerNetwork network{model_.get(), retriever_.get(),
                                           up::RetrievalConfig{.top_k = static_cast<int>(config_.retrieval.top_k),
                                                               .alpha = static_cast<float>(config_.retrieval.alpha)}};
  if (kind == LearnedPlannerKind::kRaw) return std::make_unique<sim::LearnedPlanner>(network);
  return std::make_unique<sim::StackPlanner>(std::make_unique<sim::NetworkPlanSource>(network));
}

}  // namespace up::phases
