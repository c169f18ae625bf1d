#include "core/nn/multihead_attention.h"

#include "core/nn/softmax.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace up {

namespace {

using RowMatrixMap = Eigen::Map<RowMatrix>;

// The (L, S) attention-weight matrix of batch element b, head h inside a (B, H, L, S) tensor.
RowMatrixMap head_weights(Tensor& weights, int64_t b, int64_t h) {
  const int64_t heads = weights.dim(1), length = weights.dim(2), keys = weights.dim(3);
  return RowMatrixMap(weights.data() + (b * heads + h) * length * keys, length, keys);
}

Eigen::Map<const RowMatrix> head_weights(const Tensor& weights, int64_t b, int64_t h) {
  const int64_t heads = weights.dim(1), length = weights.dim(2), keys = weights.dim(3);
  return Eigen::Map<const RowMatrix>(weights.data() + (b * heads + h) * length * keys, length, keys);
}

using KeyRow = Eigen::Array<float, 1, Eigen::Dynamic>;

// (S) 1 for a key batch element b uses, 0 for an ignored one.
KeyRow kept_keys(const Mask& key_padding_mask, int64_t b, int64_t keys) {
  KeyRow keep(keys);
  for (int64_t s = 0; s < keys; ++s) keep[s] = key_padding_mask.ignored(b * keys + s) ? 0.0f : 1.0f;
  return keep;
}

// Softmax over each row of scores with ignored keys (keep = 0) given weight exactly 0. When
// every key is ignored the whole matrix becomes 0 (the documented fully-masked choice).
void masked_softmax_rows(RowMatrixMap scores, const KeyRow& keep) {
  if (keep.sum() == 0.0f) {
    scores.setZero();
    return;
  }
  const auto use = keep > 0.5f;
  for (Eigen::Index r = 0; r < scores.rows(); ++r) {
    auto row = scores.row(r).array();
    const float max = use.select(row, -std::numeric_limits<float>::infinity()).maxCoeff();
    row = use.select(row - max, 0.0f).exp() * keep;  // exp of ≤ 0 only: no overflow
    row /= row.sum();
  }
}

}  // namespace

MultiheadAttention::MultiheadAttention(ParameterStore& store, const std::string& prefix,
                                       MultiheadAttentionConfig config, Rng& rng)
    : name_(prefix), config_(config) {
  const int64_t d = config.embed_dim;
  if (d <= 0 || config.num_heads <= 0 || d % config.num_heads != 0)
    throw std::invalid_argument(prefix + ": embed_dim " + std::to_string(d) +
                                " must be a positive multiple of num_heads " + std::to_string(config.num_heads));
  in_proj_weight_ = store.declare(prefix + ".in_proj_weight", {3 * d, d});
  in_proj_bias_ = store.declare(prefix + ".in_proj_bias", {3 * d});
  const float xavier = std::sqrt(6.0f / static_cast<float>(d + 3 * d));
  for (float& w : in_proj_weight_.value_vector()) w = rng.uniform(-xavier, xavier);
  out_proj_ = Linear(store, prefix + ".out_proj", {.in_features = d, .out_features = d}, rng);
  out_proj_.bias().value_vector().setZero();
  dropout_ = Dropout(prefix + ".dropout", {.p = config.dropout});
}

void MultiheadAttention::check_inputs(const Tensor& query, const Tensor& key, const Tensor& value,
                                      const Mask& key_padding_mask) const {
  const int64_t d = config_.embed_dim;
  check_shape(query, {-1, -1, d}, name_, "query");
  check_shape(key, {query.dim(0), -1, d}, name_, "key");
  check_shape(value, key.shape(), name_, "value");
  if (!key_padding_mask.empty())
    check_mask_shape(key_padding_mask, {key.dim(0), key.dim(1)}, name_ + " key_padding_mask");
}

Tensor MultiheadAttention::project(const Tensor& x, int part) const {
  const int64_t d = config_.embed_dim;
  Tensor projected = Tensor::uninitialized(x.shape());
  // projected = b_part + x W_part^T (the GEMM accumulates onto the broadcast bias)
  projected.matrix().rowwise() = in_proj_bias_.value_vector().segment(part * d, d).transpose();
  projected.matrix().noalias() += x.matrix() * in_proj_weight_.value_matrix().middleRows(part * d, d).transpose();
  return projected;
}

Tensor MultiheadAttention::forward(const Tensor& query, const Tensor& key, const Tensor& value,
                                   const Mask& key_padding_mask, const DropoutStep& step,
                                   MultiheadAttentionCache* cache) const {
  check_inputs(query, key, value, key_padding_mask);
  const int64_t batch = query.dim(0), length = query.dim(1), keys = key.dim(1);
  const int64_t heads = config_.num_heads, e = config_.embed_dim / heads;
  const float scale = 1.0f / std::sqrt(static_cast<float>(e));
  Tensor q = project(query, 0), k = project(key, 1), v = project(value, 2);
  const ConstMatrixMap qm = std::as_const(q).matrix();  // (B·L, D)
  const ConstMatrixMap km = std::as_const(k).matrix();  // (B·S, D)
  const ConstMatrixMap vm = std::as_const(v).matrix();  // (B·S, D)
  // (B, H, L, S) every head written, kept for backward; without a cache one (L, S) head at a time
  const Shape weights_shape = {batch, heads, length, keys};
  Tensor weights = Tensor::uninitialized(cache ? weights_shape : Shape{1, 1, length, keys});
  Tensor context = Tensor::uninitialized({batch, length, config_.embed_dim});  // (B, L, D) all heads
  MatrixMap cm = context.matrix();
  const DropoutCache dropout_cache = dropout_.plan(step, weights_shape);
  RowMatrix dropped(dropout_cache.active ? length : 0, keys);  // (L, S) dropout(P_h), when active
  for (int64_t b = 0; b < batch; ++b) {
    const bool masked = !key_padding_mask.empty();
    const KeyRow keep = masked ? kept_keys(key_padding_mask, b, keys) : KeyRow();
    for (int64_t h = 0; h < heads; ++h) {
      RowMatrixMap p = cache ? head_weights(weights, b, h) : head_weights(weights, 0, 0);
      // scores = q_h k_h^T / sqrt(E); P = softmax(scores)
      p.noalias() = scale * qm.block(b * length, h * e, length, e) * km.block(b * keys, h * e, keys, e).transpose();
      if (masked) masked_softmax_rows(p, keep);
      else softmax_rows_inplace(p);
      // context_h = dropout(P) v_h
      auto context_h = cm.block(b * length, h * e, length, e);
      const auto v_h = vm.block(b * keys, h * e, keys, e);
      if (dropout_cache.active) {
        dropped = p;
        dropout_.apply_to_range(dropped.data(), (b * heads + h) * length * keys, length * keys, dropout_cache);
        context_h.noalias() = dropped * v_h;
      } else {
        context_h.noalias() = p * v_h;
      }
    }
  }

  Tensor y = out_proj_.forward(std::move(context), cache ? &cache->out_proj : nullptr);
  if (cache) {
    cache->key_is_query = &key == &query;
    cache->value_is_key = &value == &key;
    cache->query = query;
    cache->key = cache->key_is_query ? Tensor() : key;
    cache->value = cache->value_is_key ? Tensor() : value;
    cache->q = std::move(q);
    cache->k = std::move(k);
    cache->v = std::move(v);
    cache->weights = std::move(weights);
    cache->dropout = dropout_cache;
  }
  return y;
}

Tensor MultiheadAttention::project_backward(const Tensor& d_projected, const Tensor& x, int part,
                                            bool need_input_grad) const {
  const int64_t d = config_.embed_dim;
  const ConstMatrixMap g = d_projected.matrix();  // (rows, D)
  // dW_part += dproj^T x ; db_part += Σ_rows dproj
  if (in_proj_weight_.requires_grad())
    in_proj_weight_.grad_matrix().middleRows(part * d, d).noalias() += g.transpose() * x.matrix();
  if (in_proj_bias_.requires_grad()) in_proj_bias_.grad_vector().segment(part * d, d) += g.colwise().sum().transpose();
  if (!need_input_grad) return Tensor();
  // dx = dproj W_part
  Tensor dx = Tensor::uninitialized(x.shape());
  dx.matrix().noalias() = g * in_proj_weight_.value_matrix().middleRows(part * d, d);
  return dx;
}

MultiheadAttentionGrads MultiheadAttention::backward(const Tensor& dy, const MultiheadAttentionCache& cache,
                                                     bool need_input_grad) const {
  check_shape(dy, cache.query.shape(), name_, "dy");
  const Tensor& key_input = cache.key_is_query ? cache.query : cache.key;
  const Tensor& value_input = cache.value_is_key ? key_input : cache.value;
  const int64_t batch = cache.query.dim(0), length = cache.query.dim(1), keys = key_input.dim(1);
  const int64_t heads = config_.num_heads, e = config_.embed_dim / heads;
  const float scale = 1.0f / std::sqrt(static_cast<float>(e));
  const bool need_projection_grads =
      need_input_grad || in_proj_weight_.requires_grad() || in_proj_bias_.requires_grad();

  MultiheadAttentionGrads grads;
  Tensor d_context = out_proj_.backward(dy, cache.out_proj, need_projection_grads);
  if (!need_projection_grads) return grads;

  const ConstMatrixMap qm = cache.q.matrix(), km = cache.k.matrix(), vm = cache.v.matrix();
  const ConstMatrixMap dcm = std::as_const(d_context).matrix();  // (B·L, D)
  Tensor dq = Tensor::uninitialized(cache.q.shape());            // every head's columns written below
  Tensor dk = Tensor::uninitialized(cache.k.shape());
  Tensor dv = Tensor::uninitialized(cache.v.shape());
  MatrixMap dqm = dq.matrix(), dkm = dk.matrix(), dvm = dv.matrix();
  RowMatrix ds(length, keys);                                  // (L, S) d dropout(P_h), then dP_h, then dscores_h
  RowMatrix dropped(cache.dropout.active ? length : 0, keys);  // (L, S) dropout(P_h), when active
  for (int64_t b = 0; b < batch; ++b)
    for (int64_t h = 0; h < heads; ++h) {
      const auto p = head_weights(cache.weights, b, h);
      const int64_t first = (b * heads + h) * length * keys;  // the head's offset in (B, H, L, S)
      const auto d_context_h = dcm.block(b * length, h * e, length, e);
      const auto v_h = vm.block(b * keys, h * e, keys, e);
      // context_h = P̃ v_h :  dP̃ = dcontext_h v_h^T ;  dv_h = P̃^T dcontext_h
      ds.noalias() = d_context_h * v_h.transpose();
      auto dv_h = dvm.block(b * keys, h * e, keys, e);
      if (cache.dropout.active) {
        dropped = p;
        dropout_.apply_to_range(dropped.data(), first, length * keys, cache.dropout);
        dv_h.noalias() = dropped.transpose() * d_context_h;
        dropout_.apply_to_range(ds.data(), first, length * keys, cache.dropout);  // now dP
      } else {
        dv_h.noalias() = p.transpose() * d_context_h;
      }
      // P = softmax(scores): dscores = P ⊙ (dP − rowsum(dP ⊙ P)); 0 at ignored keys (P = 0)
      const Eigen::VectorXf dot = (ds.array() * p.array()).rowwise().sum();
      ds.array() = p.array() * (ds.array().colwise() - dot.array());
      // scores = scale q_h k_h^T :  dq_h = scale dscores k_h ;  dk_h = scale dscores^T q_h
      dqm.block(b * length, h * e, length, e).noalias() = scale * ds * km.block(b * keys, h * e, keys, e);
      dkm.block(b * keys, h * e, keys, e).noalias() = scale * ds.transpose() * qm.block(b * length, h * e, length, e);
    }
  grads.query = project_backward(dq, cache.query, 0, need_input_grad);
  grads.key = project_backward(dk, key_input, 1, need_input_grad);
  grads.value = project_backward(dv, value_input, 2, need_input_grad);
  if (in_proj_weight_.requires_grad()) in_proj_weight_.gradient_ready();
  if (in_proj_bias_.requires_grad()) in_proj_bias_.gradient_ready();
  return grads;
}

}  // namespace up
