#include "phases/uniplanner_pipeline.h"

#include "core/data/pair_batch.h"
#include "core/dictionary/dictionary_retrieval.h"
#include "core/dictionary/trajectory_dictionary.h"
#include "core/model/gftm_history.h"
#include "core/model/gftm_pretraining.h"
#include "core/model/uniplanner_model.h"
#include "dist/agreed_step.h"
#include "phases/dictionary_build.h"
#include "phases/synthetic_data.h"
#include "storage/dictionary_file.h"

#include <algorithm>
#include <optional>

namespace up::phases {
namespace {

constexpr int64_t kEvaluationChunk = 32;  // held-out examples per forward pass

// sums: loss, ADE, FDE, AHE, FHE (means over scenes), predictor minADE, minFDE (means over the
// valid neighbours, weighted by their count).
// The first `figures` evaluation figures, in add_metrics' order: all 7 for phases II and III, the
// first 5 for phase I (the GFTM head predicts no neighbours).
MetricSums empty_metric_sums(size_t figures) {
  const std::vector<std::string> names = {"loss", "ade", "fde", "ahe", "fhe", "min_ade", "min_fde"};
  return {{names.begin(), names.begin() + static_cast<std::ptrdiff_t>(figures)},
          std::vector<double>(figures, 0.0),
          0,
          std::vector<double>(figures, 0.0)};
}

void add_metrics(MetricSums& sums, double loss, const model::OpenLoopMetrics& metrics, int64_t count) {
  const double n = static_cast<double>(count);
  const double neighbors = static_cast<double>(metrics.valid_neighbors);
  const double values[] = {loss,
                           metrics.planner_ade,
                           metrics.planner_fde,
                           metrics.planner_ahe,
                           metrics.planner_fhe,
                           metrics.predictor_ade,
                           metrics.predictor_fde};
  const double weights[] = {n, n, n, n, n, neighbors, neighbors};
  for (size_t i = 0; i < sums.sums.size(); ++i) {
    sums.sums[i] += values[i] * weights[i];
    sums.weights[i] += weights[i];
  }
  sums.count += count;
}

// Phase I: GFTM pre-training on the auxiliary pairs, streamed from their training shard. The store
// holds the GFTM and its head only, initialised as the whole network initialises them.
class GftmPhaseModel : public PhaseModel {
 public:
  GftmPhaseModel(const RunConfig& config, std::string train_shard, HeldoutExamples heldout)
      : model_(make_model(store_, config)), train_shard_(std::move(train_shard)), heldout_(std::move(heldout)) {}
  ParameterStore& store() override { return store_; }
  int64_t heldout_size() const override { return heldout_.size(); }
  std::vector<std::string> train_shards() const override { return {train_shard_}; }

  double train_records(const storage::RecordBatch& records, uint64_t) override {
    const PairBatch batch = storage::pair_batch_from_records(records);
    return model_.forward_backward(batch.history, batch.future);
  }

  // L_Plan and the planner figures of the pre-training head's predicted futures on held-out pairs.
  MetricSums evaluate(std::span<const int64_t> indices) override {
    MetricSums sums = empty_metric_sums(5);
    for (size_t begin = 0; begin < indices.size(); begin += kEvaluationChunk) {
      const auto chunk = indices.subspan(begin, std::min<size_t>(kEvaluationChunk, indices.size() - begin));
      const PairBatch batch = storage::pair_batch_from_records(heldout_.records(chunk));
      const GftmEvaluation evaluation = model_.evaluate(batch.history, batch.future);
      add_metrics(sums, evaluation.loss, evaluation.metrics, static_cast<int64_t>(chunk.size()));
    }
    return sums;
  }

 private:
  static GftmPretrainingModel make_model(ParameterStore& store, const RunConfig& config) {
    Rng rng(config.seed);
    return GftmPretrainingModel(store, model::gftm_config(network_config(config)), rng);
  }

  ParameterStore store_;
  GftmPretrainingModel model_;
  std::string train_shard_;
  HeldoutExamples heldout_;
};

// The network's mode in a planner phase: the one mapping from pipeline phases to model modes.
model::Mode training_mode(Phase phase) {
  switch (phase) {
    case Phase::kMain: return model::Mode::kMain;
    case Phase::kHftdn: return model::Mode::kHftdn;
    case Phase::kGftm: break;
  }
  throw std::logic_error("phase gftm trains a GftmPretrainingModel, not the planner network");
}

// Phases II and III on the primary scenes, streamed from their training shard (none for a
// network built only for evaluation). Phase III retrieves each batch's candidates.
class PlannerPhaseModel : public PhaseModel {
 public:
  PlannerPhaseModel(Phase phase, const RunConfig& config, std::string train_shard, HeldoutExamples heldout,
                    const std::string& dictionary_path)
      : phase_(phase),
        config_(config),
        model_(network_config(config), config.seed),
        train_shard_(std::move(train_shard)),
        heldout_(std::move(heldout)) {
    model_.set_mode(training_mode(phase));
    if (phase == Phase::kHftdn) retriever_.emplace(storage::read_dictionary_file(dictionary_path));
  }
  ParameterStore& store() override { return model_.parameters(); }
  int64_t heldout_size() const override { return heldout_.size(); }
  std::vector<std::string> train_shards() const override {
    return train_shard_.empty() ? std::vector<std::string>{} : std::vector<std::string>{train_shard_};
  }

  double train_records(const storage::RecordBatch& records, uint64_t step_seed) override {
    const SceneBatch batch = storage::scene_batch_from_records(records);
    const Tensor* candidates = phase_ == Phase::kHftdn ? &retrieve(batch) : nullptr;
    const DropoutStep dropout{.seed = step_seed, .step = 0, .training = true};
    return model_.train_step({&batch, candidates}, dropout).loss;
  }

  MetricSums evaluate(std::span<const int64_t> indices) override {
    MetricSums sums = empty_metric_sums(7);
    const model::UniPlannerConfig& network = model_.config();
    for (size_t begin = 0; begin < indices.size(); begin += kEvaluationChunk) {
      const auto chunk = indices.subspan(begin, std::min<size_t>(kEvaluationChunk, indices.size() - begin));
      const SceneBatch batch = storage::scene_batch_from_records(heldout_.records(chunk));
      Tensor no_candidates;  // zeros when the network has HFTDN but phase III has not run yet
      const Tensor* candidates = nullptr;
      if (network.use_hftdn && phase_ == Phase::kHftdn) {
        candidates = &retrieve(batch);
      } else if (network.use_hftdn) {
        no_candidates = Tensor({static_cast<int64_t>(chunk.size()), network.candidates, network.future, 3});
        candidates = &no_candidates;
      }
      const model::StepResult result = model_.evaluate({&batch, candidates});
      add_metrics(sums, result.loss, result.metrics, static_cast<int64_t>(chunk.size()));
    }
    return sums;
  }

 private:
  // (B, K, 80, 3) the top-K futures of each scene's ego history, valid until the next call.
  const Tensor& retrieve(const SceneBatch& batch) {
    const Tensor histories = model::gftm_history_from_ego_past(batch.ego_agent_past);
    retriever_->retrieve_into(
        histories,
        {.top_k = static_cast<int>(config_.retrieval.top_k), .alpha = static_cast<float>(config_.retrieval.alpha)},
        &retrieval_);
    return retrieval_.futures;
  }

  Phase phase_;
  const RunConfig& config_;
  model::UniPlannerModel model_;
  std::string train_shard_;
  HeldoutExamples heldout_;
  std::optional<DictionaryRetriever> retriever_;  // phase III
  RetrievalResult retrieval_;                     // the last batch's candidates; buffers reused by every batch
};

}  // namespace

model::UniPlannerConfig network_config(const RunConfig& config) {
  model::UniPlannerConfig network = model::paper_config();
  network.d = config.model.d_model;
  network.heads = config.model.heads;
  network.ffn = config.model.ffn_dim;
  network.encoder_layers = config.model.encoder_layers;
  network.decoder_levels = config.model.decoder_levels;
  network.modes = config.model.modes;
  network.dropout = static_cast<float>(config.model.dropout);
  network.s2d_threshold = static_cast<float>(config.s2d.threshold);
  network.candidates = config.retrieval.top_k;
  network.groups = config.retrieval.groups;
  network.use_gftm = config.ablation.gftm;
  network.use_s2d = config.ablation.s2d;
  network.use_hftdn = config.ablation.hftdn;
  network.validate();
  return network;
}

std::unique_ptr<PhaseModel> make_evaluation_model(Phase phase, const RunConfig& config, HeldoutExamples heldout,
                                                  const std::string& dictionary_path) {
  if (phase == Phase::kGftm)
    throw std::invalid_argument("a GFTM pre-training network has no planner to evaluate on scenes");
  return std::make_unique<PlannerPhaseModel>(phase, config, std::string{}, std::move(heldout), dictionary_path);
}

void UniPlannerPipeline::prepare_data(const RunConfig& config, bool is_root) {
  if (!is_root) return;
  prepare_synthetic_data(config);
  pack_data_shards(config);
}

std::unique_ptr<PhaseModel> UniPlannerPipeline::make_model(Phase phase, const RunConfig& config,
                                                           const std::string& dictionary_path) {
  if (phase == Phase::kGftm)
    return std::make_unique<GftmPhaseModel>(
        config, training_shard(config, storage::ShardKind::kPair),
        HeldoutExamples::from_shard(split_shard(config, storage::ShardKind::kPair, "heldout")));
  return std::make_unique<PlannerPhaseModel>(
      phase, config, training_shard(config, storage::ShardKind::kScene),
      HeldoutExamples::from_shard(split_shard(config, storage::ShardKind::kScene, "heldout")), dictionary_path);
}

void UniPlannerPipeline::build_dictionary(const RunConfig& config, const std::string& path,
                                          const dist::Communicator& comm) {
  DictionaryBuildConfig build;
  std::copy(config.dictionary.bin_resolution.begin(), config.dictionary.bin_resolution.end(), build.resolution.begin());
  build.kmeans.n_clusters = static_cast<int>(config.dictionary.clusters);
  const DictionaryBuildInputs inputs{.pair_files = {training_shard(config, storage::ShardKind::kPair)}};
  const std::optional<TrajectoryDictionary> dictionary = build_dictionary_across_ranks(comm, inputs, build);
  dist::run_on_root_agreed(comm, "writing the dictionary", [&] { storage::write_dictionary_file(path, *dictionary); });
}

}  // namespace up::phases
