// The phases and stages of the pipeline, what the coordinator trains in a phase, and the pipeline
// steps it sequences, as interfaces: the real ones (phases/uniplanner_pipeline.cpp) wrap core/
// models and data; tests plug in small models with known behaviour.
//
// Gradient contract for train_batch: the model zeroes nothing; it ACCUMULATES into its store's
// gradient block the gradient of the MEAN loss over the examples it was given, and returns that
// mean. The phase runner then averages gradients over ranks (every rank gets the same number of
// examples), so the update equals one over the whole global batch.
#pragma once

#include "core/tensor/parameter_store.h"
#include "dist/communicator.h"
#include "phases/run_config.h"
#include "storage/shard_loader.h"

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace up::phases {

// The three training phases, in pipeline order. A phase's value seeds its batch order and step
// seeds (phases/phase_runner.cpp), so the values are fixed.
enum class Phase { kGftm = 0, kMain = 1, kHftdn = 2 };

// "gftm", "main", "hftdn": the name in checkpoints (CheckpointState::phase) and run directories.
std::string_view phase_name(Phase phase);
// The phase a checkpoint names; throws std::runtime_error "<where>: unknown phase 'x' (...)".
Phase phase_from_name(std::string_view name, std::string_view where);
// The phase's optimiser schedule: config.gftm, config.main or config.hftdn.
const PhaseSchedule& schedule_of(const RunConfig& config, Phase phase);

// What has a fingerprint of its own (phases/coordinator.h): the phases and the dictionary build
// between phases II and III.
enum class Stage { kGftm, kMain, kDictionary, kHftdn };
Stage stage_of(Phase phase);
std::string_view stage_name(Stage stage);  // "gftm", "main", "dictionary", "hftdn"

// Open-loop metrics accumulate as sums over examples and are averaged after an all-reduce.
struct MetricSums {
  std::vector<std::string> names;  // e.g. {"loss", "ade", "fde", "ahe", "fhe"}
  std::vector<double> sums;        // (names) summed over the evaluated examples
  int64_t count = 0;               // examples evaluated
  // (names) each sum's denominator when it is not `count` (e.g. the predictor's minADE is a mean
  // over valid neighbours); empty: every sum is a mean over `count`.
  std::vector<double> weights;
};

class PhaseModel {
 public:
  virtual ~PhaseModel() = default;

  // Every parameter of the phase's network, with frozen flags already set for this phase.
  virtual ParameterStore& store() = 0;
  virtual int64_t heldout_size() const = 0;  // examples in the held-out set

  // The training examples come either from packed shards (train_shards() non-empty: the phase
  // runner streams this rank's share through a ShardLoader into train_records, see
  // phases/training_batches.h) or from memory (train_size() examples, drawn by index into
  // train_batch). A model implements one of the two pairs. Both train calls follow the contract
  // above; `step_seed` seeds anything random in the step (dropout), so a resumed step repeats.
  virtual std::vector<std::string> train_shards() const { return {}; }
  virtual double train_records(const storage::RecordBatch& /*batch*/, uint64_t /*step_seed*/) {
    throw std::logic_error("this phase model trains from examples in memory, not from shards");
  }
  virtual int64_t train_size() const { return 0; }
  virtual double train_batch(std::span<const int64_t> /*indices*/, uint64_t /*step_seed*/) {
    throw std::logic_error("this phase model trains from shards, not from examples in memory");
  }
  // Open-loop metrics over held-out examples `indices` (no gradients).
  virtual MetricSums evaluate(std::span<const int64_t> indices) = 0;
};

// The steps of the pipeline that are not gradient training.
class PipelineSteps {
 public:
  virtual ~PipelineSteps() = default;
  // Makes the data of config.data.dir exist (rank 0 generates it, the others wait).
  virtual void prepare_data(const RunConfig& config, bool is_root) = 0;
  // The network of `phase`, freshly initialised from config.seed, data loaded.
  // `dictionary_path` is the dictionary file (used by the HFTDN phase only).
  virtual std::unique_ptr<PhaseModel> make_model(Phase phase, const RunConfig& config,
                                                 const std::string& dictionary_path) = 0;
  // Builds the trajectory dictionary from the auxiliary pairs into `path` (atomically).
  // Collective: every rank calls it; rank 0 writes the file.
  virtual void build_dictionary(const RunConfig& config, const std::string& path, const dist::Communicator& comm) = 0;
};

}  // namespace up::phases
