// The multi-layer, batch-first driver that core/nn/lstm.h and core/nn/gru.h share (CRTP): shape checks,
// the time-major / batch-first entry points, the layer loop forward and the top-down backward.
// A derived layer supplies only its per-layer math:
//   void forward_layer(const RecurrentLayerParams&, const Tensor& input (T, B, I_l),
//                      LayerCache& layer, Cache& scratch) const;
//   void backward_layer(const RecurrentLayerParams&, const Tensor& input, const LayerCache& layer,
//                       const Tensor& output_grad (T, B, H), Cache& scratch,
//                       Tensor* input_grad (T, B, I_l) or null) const;
// Cache needs: Tensor input (T, B, I); std::vector<LayerCache> layers, each with Tensor hidden
// (T, B, H); Tensor output_grad (T, B, H); Tensor between_layers[2] (T, B, H).
#pragma once

#include "core/nn/recurrent_parameters.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace up {

struct RecurrentConfig {
  int64_t input_size = 0;
  int64_t hidden_size = 0;
  int64_t num_layers = 1;
};

template <typename Derived, typename Cache>
class RecurrentLayer {
 public:
  // x (B, T, I) -> y (B, T, H), the last layer's h at every step. cache may be null (inference).
  Tensor forward(const Tensor& x, Cache* cache) const {
    Cache local;
    return swap_leading_axes(forward_time_major(x, cache ? *cache : local), name_);
  }

  // dy (B, T, H) -> dx (B, T, I), or an empty tensor when need_input_grad is false. Accumulates
  // the parameter gradients of trainable layers; does nothing at all when no layer is trainable
  // and no input gradient is wanted. The cache's scratch buffers are reused.
  Tensor backward(const Tensor& dy, Cache& cache, bool need_input_grad) const {
    const Tensor& top = top_hidden(cache);  // (T, B, H)
    check_shape(dy, {top.dim(1), top.dim(0), config_.hidden_size}, name_, "dy");
    if (!backward_needed() && !need_input_grad) return Tensor();
    swap_leading_axes_into(dy, cache.output_grad, name_);
    return backward_time_major(cache.output_grad, cache, need_input_grad);
  }

  // The same without the output layout copies, for callers that work time-major (GFTM pools
  // over time): x (B, T, I) -> the top layer's h (T, B, H), held by the cache;
  // dy (T, B, H) -> dx (B, T, I).
  const Tensor& forward_time_major(const Tensor& x, Cache& c) const {
    check_shape(x, {-1, -1, config_.input_size}, name_, "x");
    swap_leading_axes_into(x, c.input, name_);
    c.layers.resize(layers_.size());
    for (size_t l = 0; l < layers_.size(); ++l)
      derived().forward_layer(layers_[l], l == 0 ? c.input : c.layers[l - 1].hidden, c.layers[l], c);
    return c.layers.back().hidden;
  }

  Tensor backward_time_major(const Tensor& dy, Cache& cache, bool need_input_grad) const {
    check_shape(dy, top_hidden(cache).shape(), name_, "dy (time-major)");
    const Tensor* dx = backward_through_layers(
        layers_, dy, need_input_grad, cache.between_layers,
        [&](size_t l, const Tensor& output_grad, Tensor* input_grad) {
          const Tensor& input = l == 0 ? cache.input : cache.layers[l - 1].hidden;
          derived().backward_layer(layers_[l], input, cache.layers[l], output_grad, cache, input_grad);
          backward_time_steps_ += cache.input.dim(0);
        });
    return dx ? swap_leading_axes(*dx, name_) : Tensor();
  }

  const RecurrentConfig& config() const { return config_; }
  // Time steps back-propagated since construction (a frozen, input-grad-free layer adds none).
  int64_t backward_time_steps() const { return backward_time_steps_; }
  // True when some layer is trainable (a backward without input gradient would do work).
  bool backward_needed() const {
    return lowest_layer_needing_backward(layers_, false) < static_cast<int>(layers_.size());
  }

 protected:
  RecurrentLayer() = default;
  RecurrentLayer(ParameterStore& store, const std::string& prefix, RecurrentConfig config, int64_t gates, Rng& rng)
      : name_(prefix),
        config_(config),
        layers_(declare_recurrent_layers(store, prefix, config.input_size, config.hidden_size, config.num_layers, gates,
                                         rng)) {}

  std::string name_;
  RecurrentConfig config_;
  std::vector<RecurrentLayerParams> layers_;

 private:
  const Derived& derived() const { return static_cast<const Derived&>(*this); }
  const Tensor& top_hidden(const Cache& cache) const {
    if (cache.layers.size() != layers_.size()) throw std::logic_error(name_ + ": backward without a forward cache");
    return cache.layers.back().hidden;
  }
  mutable int64_t backward_time_steps_ = 0;
};

}  // namespace up
