#include "phases/coordinator.h"

#include "dist/agreed_step.h"
#include "phases/run_directory.h"
#include "storage/atomic_file.h"
#include "storage/file_bytes.h"
#include "storage/sha256.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace up::phases {
namespace {

// The configuration keys each stage's own result depends on (besides the stages below it).
std::vector<std::string> stage_keys(Stage stage) {
  switch (stage) {
    case Stage::kGftm: return {"seed", "data", "model", "gftm"};
    case Stage::kMain: return {"seed", "data", "model", "ablation.gftm", "ablation.s2d", "s2d", "main"};
    case Stage::kDictionary: return {"seed", "data", "dictionary"};
    case Stage::kHftdn: return {"seed", "data", "retrieval", "hftdn"};
  }
  throw std::logic_error("stage_keys: not a stage");
}

const ParameterInfo* find_info(const ParameterStore& store, std::string_view name) {
  for (const ParameterInfo& info : store.infos())
    if (info.name == name) return &info;
  return nullptr;
}

// The parameters of `store` that are frozen, as they are now: what must come out unchanged.
std::vector<storage::CheckpointTensor> frozen_snapshot(const ParameterStore& store) {
  std::vector<storage::CheckpointTensor> frozen;
  for (storage::CheckpointTensor& tensor : storage::snapshot_parameters(store))
    if (tensor.frozen) frozen.push_back(std::move(tensor));
  return frozen;
}

void verify_frozen_unchanged(const std::vector<storage::CheckpointTensor>& before, const ParameterStore& store,
                             std::string_view phase) {
  const std::vector<storage::CheckpointTensor> after = frozen_snapshot(store);
  if (storage::parameters_sha256(before) != storage::parameters_sha256(after))
    throw std::runtime_error("[" + std::string(phase) +
                             "] frozen parameters changed during the phase: " + "gradient isolation is broken");
}

// Hands the parameters of earlier phases' final checkpoints (oldest first) to `store`: every
// parameter that the new network has and keeps frozen (GFTM into II; everything but HFTDN into
// III) is copied. A parameter that a later checkpoint stores frozen must be bit-identical to the
// earlier checkpoint that produced it: the GFTM of phase III is phase I's output. Parameters the
// new phase trains keep their fresh initialisation.
struct HandedParameter {
  storage::CheckpointTensor tensor;
  std::string source;  // the checkpoint that produced it
};

std::vector<HandedParameter> hand_over(const std::vector<std::string>& paths, ParameterStore& store,
                                       std::string_view phase) {
  std::vector<HandedParameter> handed;
  for (const std::string& path : paths) {
    const storage::CheckpointState upstream = storage::read_checkpoint(path);
    for (const storage::CheckpointTensor& tensor : upstream.parameters) {
      const ParameterInfo* info = find_info(store, tensor.name);
      if (!info || !info->frozen) continue;  // e.g. HFTDN, which phase III trains afresh
      if (info->shape != tensor.shape)
        throw std::runtime_error(path + ": parameter '" + info->name + "' has shape " + shape_string(tensor.shape) +
                                 ", phase " + std::string(phase) + " expects " + shape_string(info->shape));
      auto earlier =
          std::find_if(handed.begin(), handed.end(), [&](const auto& h) { return h.tensor.name == tensor.name; });
      if (earlier == handed.end()) {
        handed.push_back({tensor, path});
        handed.back().tensor.frozen = true;
      } else if (!tensor.frozen) {  // trained in that later phase: it produced these values
        earlier->tensor.values = tensor.values;
        earlier->source = path;
      } else if (tensor.values != earlier->tensor.values) {
        throw std::runtime_error(path + ": frozen parameter '" + tensor.name + "' is not bit-identical to " +
                                 earlier->source + ", which produced it");
      }
      std::copy(tensor.values.begin(), tensor.values.end(), store.values().begin() + info->offset);
    }
  }
  if (!paths.empty() && handed.empty())
    throw std::runtime_error("[" + std::string(phase) + "] nothing to take over from " + paths.back() +
                             ": the phase freezes none of its parameters");
  return handed;
}

// The handed-over parameters must be bit-identical in the store at the end of the phase.
void verify_handed_over(const std::vector<HandedParameter>& handed, const ParameterStore& store,
                        std::string_view phase) {
  for (const auto& [tensor, source] : handed) {
    const ParameterInfo* info = find_info(store, tensor.name);
    const float* values = store.values().data() + info->offset;
    if (!info->frozen || !std::equal(tensor.values.begin(), tensor.values.end(), values))
      throw std::runtime_error("[" + std::string(phase) + "] frozen parameter '" + tensor.name +
                               "' is not bit-identical to " + source + ", which produced it");
  }
}

dist::DataParallelConfig data_parallel_config(const DistributedConfig& config) {
  dist::DataParallelConfig data_parallel;
  data_parallel.sync.bucket_bytes = config.bucket_bytes;
  data_parallel.sync.overlap = config.overlap;
  data_parallel.on_non_finite = config.non_finite;
  data_parallel.step_timeout_seconds = config.step_timeout_seconds;
  data_parallel.checksum_every_steps = config.checksum_every_steps;
  return data_parallel;
}

class Pipeline {
 public:
  Pipeline(const RunConfig& config, PipelineSteps& steps, const dist::Communicator& comm)
      : config_(config),
        steps_(steps),
        comm_(comm),
        run_dir_(config.run_dir),
        config_text_(canonical_config_text(config)) {}

  RunReport run() {
    dist::run_on_root_agreed(comm_, "creating the run directory", [&] {
      run_dir_.create();
      storage::write_file_atomically(run_dir_.config_text(), config_text_);
      spdlog::info("run directory {} (configuration sha256 {})", run_dir_.root(),
                   storage::sha256_hex(config_text_).substr(0, 16));
    });
    dist::run_agreed(comm_, "preparing the data", [&] { steps_.prepare_data(config_, comm_.is_root()); });

    if (config_.ablation.gftm) {
      if (!train(Phase::kGftm, {})) return report_;
    } else {
      report_.phases.push_back({std::string(stage_name(Stage::kGftm)), "off (ablation)", {}});
    }
    std::vector<std::string> upstream;
    if (config_.ablation.gftm) upstream.push_back(run_dir_.final_checkpoint(Phase::kGftm));
    if (!train(Phase::kMain, upstream)) return report_;
    if (config_.ablation.hftdn) {
      build_dictionary();
      upstream.push_back(run_dir_.final_checkpoint(Phase::kMain));
      if (!train(Phase::kHftdn, upstream)) return report_;
    } else {
      report_.phases.push_back({std::string(stage_name(Stage::kDictionary)), "off (ablation)", {}});
      report_.phases.push_back({std::string(stage_name(Stage::kHftdn)), "off (ablation)", {}});
    }
    finish();
    return report_;
  }

 private:
  // Returns false when the phase was stopped by a signal.
  bool train(Phase phase, const std::vector<std::string>& upstream) {
    const std::string name(phase_name(phase));
    std::unique_ptr<PhaseModel> model = steps_.make_model(phase, config_, run_dir_.dictionary());
    const std::vector<HandedParameter> handed = hand_over(upstream, model->store(), name);
    const std::vector<storage::CheckpointTensor> frozen_before = frozen_snapshot(model->store());
    PhaseRunSettings settings{phase,
                              schedule_of(config_, phase),
                              stage_fingerprint(config_, stage_of(phase)),
                              config_text_,
                              config_.seed,
                              config_.checkpoint,
                              config_.logging.progress_every_steps,
                              data_parallel_config(config_.dist)};
    if (comm_.is_root())
      spdlog::info("[{}] phase starts: {} parameters, {} trainable", name, model->store().numel(),
                   model->store().trainable_numel());
    const PhaseResult result = run_phase(*model, settings, run_dir_, comm_);
    if (result.outcome == PhaseOutcome::kStopped) return false;
    verify_handed_over(handed, model->store(), name);
    verify_frozen_unchanged(frozen_before, model->store(), name);
    report_.phases.push_back(
        {name, result.outcome == PhaseOutcome::kSkipped ? "skipped (done)" : "trained", result.metrics});
    report_.final_checkpoint = result.final_checkpoint;
    return true;
  }

  void build_dictionary() {
    const std::string fingerprint = stage_fingerprint(config_, Stage::kDictionary);
    // Rank 0's view decides, so that every rank takes the same (collective) branch.
    int done_flag = 0;
    dist::run_on_root_agreed(comm_, "reading the dictionary fingerprint", [&] {
      done_flag = std::filesystem::exists(run_dir_.dictionary()) &&
                  std::filesystem::exists(run_dir_.dictionary_fingerprint()) &&
                  storage::read_file_text(run_dir_.dictionary_fingerprint()) == fingerprint;
    });
    comm_.broadcast(std::span(&done_flag, 1));
    const bool done = done_flag != 0;
    if (!done) {
      if (comm_.is_root()) spdlog::info("[dictionary] building from the auxiliary pairs on {} ranks", comm_.size());
      steps_.build_dictionary(config_, run_dir_.dictionary(), comm_);
      dist::run_on_root_agreed(comm_, "writing the dictionary fingerprint",
                               [&] { storage::write_file_atomically(run_dir_.dictionary_fingerprint(), fingerprint); });
    } else if (comm_.is_root()) {
      spdlog::info("[dictionary] already built with this configuration: skipped");
    }
    report_.phases.push_back({std::string(stage_name(Stage::kDictionary)), done ? "skipped (done)" : "built", {}});
  }

  void finish() {
    report_.finished = true;
    const std::string final_path = run_dir_.run_final_checkpoint();
    dist::run_on_root_agreed(comm_, "writing the final checkpoint", [&] {
      storage::write_checkpoint(final_path, storage::read_checkpoint(report_.final_checkpoint));
      storage::write_file_atomically(run_dir_.results(), results_table(report_));
    });
    report_.final_checkpoint = final_path;
  }

  const RunConfig& config_;
  PipelineSteps& steps_;
  const dist::Communicator& comm_;
  RunDirectory run_dir_;
  std::string config_text_;
  RunReport report_;
};

std::string format_metric(const std::vector<storage::NamedValue>& metrics, std::string_view name) {
  const double value = metric_value(metrics, name);
  if (std::isnan(value)) return "-";
  std::ostringstream out;
  out.precision(4);
  out << std::fixed << value;
  return out.str();
}

}  // namespace

std::string stage_fingerprint(const RunConfig& config, Stage stage) {
  std::string text =
      "stage=" + std::string(stage_name(stage)) + "\n" + canonical_config_text(config, stage_keys(stage));
  if (stage == Stage::kMain && config.ablation.gftm) text += "gftm=" + stage_fingerprint(config, Stage::kGftm) + "\n";
  if (stage == Stage::kHftdn)
    text += "main=" + stage_fingerprint(config, Stage::kMain) +
            "\ndictionary=" + stage_fingerprint(config, Stage::kDictionary) + "\n";
  return storage::sha256_hex(text);
}

RunReport run_pipeline(const RunConfig& config, PipelineSteps& steps, const dist::Communicator& comm) {
  return Pipeline(config, steps, comm).run();
}

std::string results_table(const RunReport& report) {
  std::string table =
      "| phase | outcome | final loss | held-out loss | ADE (m) | FDE (m) | AHE (rad) | FHE (rad) |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const PhaseReport& phase : report.phases) {
    table += "| " + phase.phase + " | " + phase.outcome + " | " + format_metric(phase.metrics, "final_loss");
    for (const char* name : {"heldout_loss", "heldout_ade", "heldout_fde", "heldout_ahe", "heldout_fhe"})
      table += " | " + format_metric(phase.metrics, name);
    table += " |\n";
  }
  return table;
}

}  // namespace up::phases
