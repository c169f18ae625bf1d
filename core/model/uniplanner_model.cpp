#include "core/model/uniplanner_model.h"

#include "core/model/gftm_history.h"
#include "core/tensor/tensor_ops.h"

#include <stdexcept>

namespace up::model {

std::string_view mode_name(Mode mode) {
  switch (mode) {
    case Mode::kMain: return "main";
    case Mode::kHftdn: return "hftdn";
    case Mode::kInference: return "inference";
  }
  return "unknown";
}

GftmConfig gftm_config(const UniPlannerConfig& config) { return {.hidden = config.d, .future_steps = config.future}; }

UniPlannerModel::UniPlannerModel(const UniPlannerConfig& config, uint64_t seed) : config_(config) {
  config_.validate();
  Rng rng(seed);
  if (config.use_gftm) {
    gftm_ = std::make_unique<Gftm>(store_, gftm_config(config), rng);
    gftm_head_ = std::make_unique<GftmHead>(store_, gftm_config(config), rng);
    if (config.use_s2d) s2d_ = std::make_unique<S2d>(store_, "s2d", config.d, config.s2d_threshold, rng);
  }
  encoder_ = std::make_unique<SceneEncoder>(store_, "encoder", config_, rng);
  decoder_ = std::make_unique<PredictionDecoder>(store_, "decoder", config_, rng);
  planner_ = std::make_unique<NeuralPlanner>(store_, "planner", config_, rng);
  if (config.use_hftdn) hftdn_ = std::make_unique<HftdnGuide>(store_, "hftdn", config_, rng);
  set_mode(Mode::kInference);
}

void UniPlannerModel::set_mode(Mode mode) {
  mode_ = mode;
  store_.set_frozen("", true);
  switch (mode) {
    case Mode::kMain:
      for (const char* module : {"s2d", "encoder", "decoder", "planner"}) store_.set_frozen(module, false);
      break;
    case Mode::kHftdn: store_.set_frozen("hftdn", false); break;
    case Mode::kInference: break;
  }
}

ModelOutputs UniPlannerModel::forward(const ModelInputs& inputs, Mode mode, const DropoutStep& step,
                                      ModelCache* cache) const {
  if (inputs.scene == nullptr) throw std::invalid_argument("UniPlannerModel::forward: no scene batch");
  const SceneBatch& scene = *inputs.scene;
  ModelOutputs out;
  Tensor prior;
  if (config_.use_gftm) {
    prior = gftm_->forward(gftm_history_from_ego_past(scene.ego_agent_past), nullptr);  // frozen: no cache
    if (s2d_ && mode == Mode::kMain) prior = s2d_->forward(prior, cache ? &cache->s2d : nullptr, &out.s2d_mask);
  }
  SceneEncoding encoded =
      encoder_->forward({&scene.ego_agent_past, &scene.neighbor_agents_past, &scene.lanes, &scene.crosswalks}, prior,
                        step, cache ? &cache->encoder : nullptr);
  DecoderOutput decoded = decoder_->forward(encoded.encoding, encoded.mask, encoded.current_states, step,
                                            cache ? &cache->decoder : nullptr);
  Tensor guide;
  const bool use_hftdn = hftdn_ && (mode == Mode::kHftdn || mode == Mode::kInference);
  if (use_hftdn) {
    if (inputs.candidates == nullptr)
      throw std::invalid_argument("UniPlannerModel: mode " + std::string(mode_name(mode)) +
                                  " runs HFTDN and needs the retrieved candidates (B, K, F, 3)");
    guide = hftdn_->forward(*inputs.candidates, decoded.env_encoding, step, cache ? &cache->hftdn : nullptr);
  }
  const Tensor ego_state = slice(encoded.current_states, 1, 0, 1).reshaped({-1, 5});
  out.plan = planner_->forward(decoded.env_encoding, scene.route_lanes, ego_state, guide, step,
                               cache ? &cache->planner : nullptr);
  out.levels = std::move(decoded.levels);
  return out;
}

StepResult UniPlannerModel::losses(const ModelInputs& inputs, Mode mode, ModelOutputs outputs,
                                   ModelCache* cache) const {
  const SceneBatch& scene = *inputs.scene;
  const Tensor neighbors_future = slice(scene.neighbor_agents_future, 1, 0, config_.predicted_neighbors);
  StepResult r;
  r.loss_plan = planner_loss_forward(outputs.plan, scene.ego_agent_future, cache ? &cache->planner_loss : nullptr);
  PredictionLossResult prediction = prediction_loss_forward(outputs.levels, scene.ego_agent_future, neighbors_future,
                                                            cache ? &cache->prediction_loss : nullptr);
  r.loss_gmm = prediction.gmm_nll;
  r.loss_score = prediction.score_ce;
  r.loss = mode == Mode::kMain ? r.loss_plan + r.loss_gmm + r.loss_score : r.loss_plan;
  if (!outputs.s2d_mask.empty()) r.s2d_masked_share = masked_share(outputs.s2d_mask);
  const Tensor predicted = slice(prediction.best_mode_mu, 1, 1, config_.predicted_neighbors + 1);
  r.metrics = open_loop_metrics(outputs.plan, scene.ego_agent_future, predicted, neighbors_future);
  r.outputs = std::move(outputs);
  return r;
}

StepResult UniPlannerModel::train_step(const ModelInputs& inputs, const DropoutStep& step) {
  if (mode_ != Mode::kMain && mode_ != Mode::kHftdn)
    throw std::logic_error("UniPlannerModel::train_step: mode " + std::string(mode_name(mode_)) +
                           " trains on scenes only in main or hftdn (phase I trains a GftmPretrainingModel)");
  ModelCache cache;
  StepResult result = losses(inputs, mode_, forward(inputs, mode_, step, &cache), &cache);
  backward(cache);
  return result;
}

void UniPlannerModel::backward(ModelCache& cache) {
  Tensor dplan = planner_loss_backward(1.0f, cache.planner_loss);
  if (mode_ == Mode::kHftdn) {
    NeuralPlannerGrads g = planner_->backward(dplan, cache.planner, false, true);
    hftdn_->backward(g.guide, cache.hftdn);
    return;
  }
  NeuralPlannerGrads g = planner_->backward(dplan, cache.planner, true, false);
  const std::vector<DecodedLevel> dlevels = prediction_loss_backward(1.0f, cache.prediction_loss);
  const Tensor dencoding = decoder_->backward(dlevels, g.env_encoding, cache.decoder);
  const Tensor dprior = encoder_->backward(dencoding, cache.encoder);
  if (s2d_) s2d_->backward(dprior, cache.s2d);
}

StepResult UniPlannerModel::evaluate(const ModelInputs& inputs) {
  return losses(inputs, Mode::kInference, forward(inputs, Mode::kInference, DropoutStep{}, nullptr), nullptr);
}

}  // namespace up::model
