#include "core/model/prediction_decoder.h"

#include "core/tensor/tensor_ops.h"

#include <cmath>
#include <cstring>
#include <numeric>

namespace up::model {

Tensor repeat_rows(const Tensor& x, int64_t copies) {
  const int64_t B = x.dim(0), row = x.numel() / B;
  Shape shape = x.shape();
  shape[0] = B * copies;
  Tensor y(shape);
  for (int64_t b = 0; b < B; ++b)
    for (int64_t c = 0; c < copies; ++c)
      std::memcpy(y.data() + (b * copies + c) * row, x.data() + b * row, sizeof(float) * row);
  return y;
}

Tensor repeat_rows_backward(const Tensor& dy, int64_t copies) {
  const int64_t B = dy.dim(0) / copies, row = dy.numel() / dy.dim(0);
  Shape shape = dy.shape();
  shape[0] = B;
  Tensor dx(shape);
  for (int64_t b = 0; b < B; ++b)
    for (int64_t c = 0; c < copies; ++c)
      Eigen::Map<Eigen::VectorXf>(dx.data() + b * row, row) +=
          Eigen::Map<const Eigen::VectorXf>(dy.data() + (b * copies + c) * row, row);
  return dx;
}

// ---------------------------------------------------------------------------------------------
FutureEncoder::FutureEncoder(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng)
    : linear_0_(store, prefix + ".mlp.0", {.in_features = 5, .out_features = config.d / 4}, rng),
      linear_2_(store, prefix + ".mlp.2", {.in_features = config.d / 4, .out_features = config.d}, rng) {}

Tensor FutureEncoder::forward(const Tensor& trajectory, const Tensor& current, FutureEncoderCache* cache) const {
  const int64_t B = trajectory.dim(0), N = trajectory.dim(1), M = trajectory.dim(2), F = trajectory.dim(3);
  const int64_t A = current.dim(1);
  // features [x, y, θ, vx, vy] per step, θ = atan2(dy, max(dx, 1e-6)), v = Δxy / 0.1
  Tensor features({B * N * M, F, 5});
  for (int64_t b = 0; b < B; ++b)
    for (int64_t n = 0; n < N; ++n)
      for (int64_t m = 0; m < M; ++m) {
        const int64_t row = (b * N + n) * M + m;
        const float* traj = trajectory.data() + row * F * 4;
        float px = current[(b * A + n) * 5], py = current[(b * A + n) * 5 + 1];
        for (int64_t t = 0; t < F; ++t) {
          const float x = traj[t * 4], y = traj[t * 4 + 1];
          const float dx = x - px, dy = y - py;
          float* f = features.data() + (row * F + t) * 5;
          f[0] = x;
          f[1] = y;
          f[2] = std::atan2(dy, std::max(dx, 1e-6f));
          f[3] = dx / 0.1f;
          f[4] = dy / 0.1f;
          px = x;
          py = y;
        }
      }
  const bool keep = cache != nullptr;
  Tensor h = linear_0_.forward(features, keep ? &cache->linear_0 : nullptr);
  h = activation_forward(Activation::kRelu, std::move(h), keep ? &cache->relu : nullptr);
  h = linear_2_.forward(std::move(h), keep ? &cache->linear_2 : nullptr);  // (B·N·M, F, d)
  Tensor pooled = max_pool_forward(h, 1, Mask(), keep ? &cache->time_max : nullptr);
  return std::move(pooled).reshaped({B, N, M, -1});
}

void FutureEncoder::backward(const Tensor& dy, const FutureEncoderCache& cache) const {
  Tensor dh = max_pool_backward(dy.reshaped({-1, dy.dim(-1)}), cache.time_max);
  dh = linear_2_.backward(dh, cache.linear_2, true);
  dh = activation_backward(Activation::kRelu, dh, cache.relu);
  linear_0_.backward(dh, cache.linear_0, false);
}

// ---------------------------------------------------------------------------------------------
PredictionDecoder::PredictionDecoder(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config,
                                     Rng& rng)
    : config_(config),
      mode_embedding_(store, prefix + ".initial_predictor.multi_modal_query_embedding",
                      {.num_embeddings = config.modes, .dim = config.d}, rng),
      agent_embedding_(store, prefix + ".initial_predictor.agent_query_embedding",
                       {.num_embeddings = config.decoded_agents(), .dim = config.d}, rng),
      initial_query_encoder_(store, prefix + ".initial_predictor.query_encoder", config, rng),
      initial_predictor_(store, prefix + ".initial_predictor.predictor", config, rng) {
  for (int64_t k = 0; k < config.decoder_levels; ++k) {
    const std::string stage = prefix + ".interaction_stage." + std::to_string(k);
    if (k == 0) future_encoder_ = FutureEncoder(store, stage + ".future_encoder", config, rng);
    stages_.push_back({SelfTransformer(store, stage + ".interaction_encoder", config, rng),
                       CrossTransformer(store, stage + ".query_encoder", config, rng),
                       GmmPredictor(store, stage + ".decoder", config, rng)});
  }
}

DecodedLevel PredictionDecoder::predict(const GmmPredictor& predictor, const Tensor& content, const Tensor& current,
                                        const DropoutStep& step, GmmPredictorCache* cache) const {
  const int64_t N = config_.decoded_agents(), M = config_.modes, F = config_.future;
  const int64_t B = content.dim(0) / N, A = current.dim(1);
  GmmPrediction p = predictor.forward(content, step, cache);
  DecodedLevel level{std::move(p.trajectory).reshaped({B, N, M, F, 4}), std::move(p.score).reshaped({B, N, M})};
  for (int64_t b = 0; b < B; ++b)
    for (int64_t n = 0; n < N; ++n) {
      const float cx = current[(b * A + n) * 5], cy = current[(b * A + n) * 5 + 1];
      float* traj = level.trajectory.data() + (b * N + n) * M * F * 4;
      for (int64_t i = 0; i < M * F; ++i) {
        traj[i * 4] += cx;
        traj[i * 4 + 1] += cy;
      }
    }
  return level;
}

DecoderOutput PredictionDecoder::forward(const Tensor& encoding, const Mask& mask, const Tensor& current_states,
                                         const DropoutStep& step, DecoderCache* cache) const {
  const int64_t B = encoding.dim(0), S = encoding.dim(1), d = config_.d;
  const int64_t N = config_.decoded_agents(), M = config_.modes;
  const bool keep = cache != nullptr;
  if (keep) {
    cache->levels.assign(stages_.size() + 1, LevelCache{});
    cache->batch = B;
    cache->tokens = S;
  }
  DecoderOutput out;

  // Level 0: query (B·N, M, d) = encoding[b, i] + mode_emb[m] + agent_emb[i]
  LevelCache* c0 = keep ? &cache->levels[0] : nullptr;
  std::vector<int64_t> modes(static_cast<size_t>(M)), agents(static_cast<size_t>(N));
  std::iota(modes.begin(), modes.end(), 0);
  std::iota(agents.begin(), agents.end(), 0);
  const Tensor mode_emb = mode_embedding_.forward(modes, {M}, keep ? &c0->mode_embedding : nullptr);      // (M, d)
  const Tensor agent_emb = agent_embedding_.forward(agents, {N}, keep ? &c0->agent_embedding : nullptr);  // (N, d)
  Tensor query({B, N * M, d});
  for (int64_t b = 0; b < B; ++b)
    for (int64_t n = 0; n < N; ++n)
      for (int64_t m = 0; m < M; ++m) {
        float* q = query.data() + ((b * N + n) * M + m) * d;
        const float* e = encoding.data() + (b * S + n) * d;
        for (int64_t j = 0; j < d; ++j) q[j] = e[j] + mode_emb[m * d + j] + agent_emb[n * d + j];
      }
  // Every agent attends to the same keys under the same mask, so the N agents' queries form one
  // (B, N·M, d) sequence: identical arithmetic to one call per agent, with K and V projected once.
  Tensor content = initial_query_encoder_.forward(query, encoding, mask, step, keep ? &c0->query_encoder : nullptr)
                       .reshaped({B * N, M, d});
  out.levels.push_back(predict(initial_predictor_, content, current_states, step, keep ? &c0->predictor : nullptr));

  // Levels k >= 1
  for (size_t k = 0; k < stages_.size(); ++k) {
    const InteractionStage& stage = stages_[k];
    LevelCache* ck = keep ? &cache->levels[k + 1] : nullptr;
    const DecodedLevel& previous = out.levels.back();
    Tensor futures = future_encoder_.forward(previous.trajectory, current_states,
                                             keep ? &ck->future_encoder : nullptr);  // (B, N, M, d)
    const Tensor weights = softmax_forward(previous.score, keep ? &ck->previous_score_softmax : nullptr);
    Tensor pooled({B, N, d});  // mean_m(futures · softmax(score))
    for (int64_t bn = 0; bn < B * N; ++bn)
      for (int64_t m = 0; m < M; ++m) {
        const float w = weights[bn * M + m] / static_cast<float>(M);
        for (int64_t j = 0; j < d; ++j) pooled[bn * d + j] += futures[(bn * M + m) * d + j] * w;
      }
    Mask agent_mask({B, N});
    for (int64_t b = 0; b < B; ++b)
      for (int64_t n = 0; n < N; ++n) agent_mask.set(b * N + n, mask.ignored(b * S + n));
    Tensor interaction = stage.interaction_encoder.forward(pooled, agent_mask, step,
                                                           keep ? &ck->interaction_encoder : nullptr);  // (B, N, d)
    Tensor keys = repeat_rows(concat({&interaction, &encoding}, 1), N);  // (B·N, N+S, d)
    Mask key_mask({B * N, N + S});
    for (int64_t b = 0; b < B; ++b)
      for (int64_t i = 0; i < N; ++i) {
        const int64_t row = (b * N + i) * (N + S);
        for (int64_t n = 0; n < N; ++n) key_mask.set(row + n, n == i || mask.ignored(b * S + n));
        for (int64_t s = 0; s < S; ++s) key_mask.set(row + N + s, mask.ignored(b * S + s));
      }
    Tensor level_query = add(content, futures.reshaped({B * N, M, d}));
    content = stage.query_encoder.forward(level_query, keys, key_mask, step, keep ? &ck->query_encoder : nullptr);
    out.levels.push_back(predict(stage.decoder, content, current_states, step, keep ? &ck->predictor : nullptr));
    if (keep) ck->futures = std::move(futures);
  }
  // env_encoding = content[:, 0] (B, M, d)
  out.env_encoding = Tensor({B, M, d});
  for (int64_t b = 0; b < B; ++b)
    std::memcpy(out.env_encoding.data() + b * M * d, content.data() + b * N * M * d, sizeof(float) * M * d);
  return out;
}

Tensor PredictionDecoder::backward(const std::vector<DecodedLevel>& dlevels, const Tensor& denv,
                                   DecoderCache& cache) const {
  const int64_t B = cache.batch, S = cache.tokens, d = config_.d;
  const int64_t N = config_.decoded_agents(), M = config_.modes, F = config_.future;
  const size_t K = stages_.size();
  auto or_zeros = [](const Tensor& t, const Shape& shape) { return t.empty() ? Tensor(shape) : t; };

  Tensor dcontent({B * N, M, d});  // dL/dcontent_k of the level being back-propagated
  if (!denv.empty())
    for (int64_t b = 0; b < B; ++b)
      std::memcpy(dcontent.data() + b * N * M * d, denv.data() + b * M * d, sizeof(float) * M * d);
  std::vector<Tensor> dscores(K + 1);
  for (size_t k = 0; k <= K; ++k) dscores[k] = or_zeros(dlevels[k].score, {B, N, M});
  Tensor dencoding({B, S, d});

  for (size_t k = K + 1; k-- > 0;) {
    LevelCache& c = cache.levels[k];
    const GmmPredictor& predictor = k == 0 ? initial_predictor_ : stages_[k - 1].decoder;
    const Tensor dtraj = or_zeros(dlevels[k].trajectory, {B, N, M, F, 4});
    add_into(dcontent,
             predictor.backward(dtraj.reshaped({B * N, M, F * 4}), dscores[k].reshaped({B * N, M, 1}), c.predictor));
    if (k == 0) {
      CrossTransformerGrads g = initial_query_encoder_.backward(dcontent.reshaped({B, N * M, d}), c.query_encoder);
      add_into(dencoding, g.key_value);
      Tensor dmode({M, d}), dagent({N, d});
      for (int64_t b = 0; b < B; ++b)
        for (int64_t n = 0; n < N; ++n)
          for (int64_t m = 0; m < M; ++m) {
            const float* dq = g.query.data() + ((b * N + n) * M + m) * d;  // (B, N·M, d)
            float* de = dencoding.data() + (b * S + n) * d;
            for (int64_t j = 0; j < d; ++j) {
              de[j] += dq[j];
              dmode[m * d + j] += dq[j];
              dagent[n * d + j] += dq[j];
            }
          }
      mode_embedding_.backward(dmode, c.mode_embedding);
      agent_embedding_.backward(dagent, c.agent_embedding);
      break;
    }
    const InteractionStage& stage = stages_[k - 1];
    CrossTransformerGrads g = stage.query_encoder.backward(dcontent, c.query_encoder);
    // query = content_{k-1} + futures
    dcontent = g.query;
    Tensor dfutures = g.query.reshaped({B, N, M, d});
    Tensor dkeys = repeat_rows_backward(g.key_value, N);  // (B, N+S, d)
    std::vector<Tensor> dparts = concat_backward(dkeys, {N, S}, 1);
    add_into(dencoding, dparts[1]);
    Tensor dpooled = stage.interaction_encoder.backward(dparts[0], c.interaction_encoder);  // (B, N, d)
    // pooled[bn] = Σ_m futures[bn, m] · w[bn, m] / M
    const Tensor& weights = c.previous_score_softmax.output;
    Tensor dweights({B, N, M});
    for (int64_t bn = 0; bn < B * N; ++bn)
      for (int64_t m = 0; m < M; ++m) {
        const float w = weights[bn * M + m] / static_cast<float>(M);
        float dot = 0.0f;
        for (int64_t j = 0; j < d; ++j) {
          dfutures[(bn * M + m) * d + j] += dpooled[bn * d + j] * w;
          dot += dpooled[bn * d + j] * c.futures[(bn * M + m) * d + j];
        }
        dweights[bn * M + m] = dot / static_cast<float>(M);
      }
    add_into(dscores[k - 1], softmax_backward(dweights, c.previous_score_softmax));
    future_encoder_.backward(dfutures, c.future_encoder);
  }
  return dencoding;
}

}  // namespace up::model
