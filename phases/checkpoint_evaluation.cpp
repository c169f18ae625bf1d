#include "phases/checkpoint_evaluation.h"

#include "dist/agreed_step.h"
#include "phases/phase_runner.h"
#include "phases/run_directory.h"
#include "phases/synthetic_data.h"
#include "phases/uniplanner_pipeline.h"

#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace up::phases {
namespace {

// (column title, metric name) in table order.
constexpr std::pair<const char*, const char*> kColumns[] = {
    {"scenes", "heldout_examples"},    {"loss", "heldout_loss"},         {"ADE (m)", "heldout_ade"},
    {"FDE (m)", "heldout_fde"},        {"AHE (rad)", "heldout_ahe"},     {"FHE (rad)", "heldout_fhe"},
    {"minADE (m)", "heldout_min_ade"}, {"minFDE (m)", "heldout_min_fde"}};

RunConfig stored_config(const storage::CheckpointState& state, const CheckpointEvaluationRequest& request) {
  RunConfig config = run_config_from_canonical_text(state.config_text, request.checkpoint);
  for (const std::string& assignment : request.overrides) apply_override(config, assignment);
  validate_config(config);
  return config;
}

Phase planner_phase(const storage::CheckpointState& state, const std::string& path) {
  const Phase phase = phase_from_name(state.phase, path);
  if (phase == Phase::kGftm)
    throw std::invalid_argument(
        path + ": a '" + state.phase +
        "' checkpoint has no planner to evaluate (give a main or hftdn checkpoint, or final.ckpt)");
  return phase;
}

std::string scene_directory(const CheckpointEvaluationRequest& request, const RunConfig& config) {
  const std::filesystem::path root(request.data.empty() ? config.data.dir : request.data);
  const std::filesystem::path heldout = root / "scenes" / "heldout";
  return (std::filesystem::is_directory(heldout) ? heldout : root).string();
}

std::string format_value(double value) {
  std::ostringstream out;
  out.precision(4);
  out << std::fixed << value;
  return out.str();
}

}  // namespace

CheckpointEvaluation evaluate_checkpoint(const CheckpointEvaluationRequest& request, const dist::Communicator& comm) {
  const storage::CheckpointState state = storage::read_checkpoint(request.checkpoint);
  const RunConfig config = stored_config(state, request);
  const Phase phase = planner_phase(state, request.checkpoint);
  CheckpointEvaluation evaluation{state.phase, scene_directory(request, config), {}};
  const std::string dictionary =
      request.dictionary.empty() ? RunDirectory(config.run_dir).dictionary() : request.dictionary;
  std::unique_ptr<PhaseModel> model = make_evaluation_model(
      phase, config,
      HeldoutExamples::from_scene_files(scene_files(evaluation.scene_directory, comm.rank(), comm.size())), dictionary);
  storage::restore_parameters(model->store(), state.parameters, request.checkpoint, false);
  std::vector<int64_t> mine(static_cast<size_t>(model->heldout_size()));
  for (size_t i = 0; i < mine.size(); ++i) mine[i] = static_cast<int64_t>(i);
  MetricSums sums;  // this rank's share; a bad scene on any rank stops every rank
  dist::run_agreed(comm, "evaluating the held-out scenes", [&] { sums = model->evaluate(mine); });
  evaluation.metrics = reduce_metric_sums(sums, comm);
  return evaluation;
}

std::string evaluation_table(const CheckpointEvaluation& evaluation) {
  std::ostringstream header, rule, row;
  header << "| checkpoint phase |";
  rule << "|---|";
  row << "| " << evaluation.phase << " |";
  for (const auto& [title, name] : kColumns) {
    header << " " << title << " |";
    rule << "---|";
    const double value = metric_value(evaluation.metrics, name);
    row << " "
        << (std::string_view(name) == "heldout_examples" ? std::to_string(static_cast<int64_t>(value))
                                                         : format_value(value))
        << " |";
  }
  return header.str() + "\n" + rule.str() + "\n" + row.str() + "\n";
}

std::string evaluation_csv(const CheckpointEvaluation& evaluation) {
  std::ostringstream header, row;
  header << "phase";
  row << evaluation.phase;
  for (const auto& [title, name] : kColumns) {
    header << "," << std::string_view(name).substr(8);  // the metric name without "heldout_"
    row << "," << format_value(metric_value(evaluation.metrics, name));
  }
  return header.str() + "\n" + row.str() + "\n";
}

}  // namespace up::phases
